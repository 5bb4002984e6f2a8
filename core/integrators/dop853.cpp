// dop853: Hairer's 8(5,3) adaptive method, the reference integrator (default rtol = atol = 1e-12).
#include "integrators/adaptive.hpp"
#include "integrators/methods.hpp"

namespace hooke {

std::unique_ptr<Integrator> make_dop853(const IntegratorSpec& spec) {
    return std::make_unique<detail::AdaptiveModelIntegrator>(ode::Method::dop853, spec, "dop853", "DOP853", 1e-12);
}

}  // namespace hooke
