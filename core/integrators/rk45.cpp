// rk45: Dormand-Prince 5(4), adaptive (rtol, atol, PI control, rejection, min/max step).
// Real-axis stability about h lambda = -3.3, weak on the imaginary axis (PHYSICS.md 3):
// on undamped springs the controller, not stability, limits the step.
#include "integrators/adaptive.hpp"
#include "integrators/methods.hpp"

namespace hooke {

std::unique_ptr<Integrator> make_rk45(const IntegratorSpec& spec) {
    return std::make_unique<detail::AdaptiveModelIntegrator>(ode::Method::dopri5, spec, "rk45",
                                                             "Dormand-Prince 5(4)", 1e-6);
}

}  // namespace hooke
