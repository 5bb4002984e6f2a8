// Velocity Verlet, one force evaluation per step (the force at the end of a step is reused at the
// start of the next):
//   v+ = v + h/2 a,  x' = x + h v+,  a' = a(x', v~),  v' = v+ + h/2 a'.
// v~ is the velocity the end force is evaluated with. Without velocity-dependent forces it does
// not matter (v~ = v+ is passed, nothing reads it). With dampers or plane friction/damping we use
// the predicted end velocity v~ = v+ + h/2 a (a: the start acceleration), which differs from
// the true v' by h/2 (a' - a) = O(h^2); the damping force and the cached acceleration then carry
// an O(h^2) error, so the local error is O(h^3) and the method is second order with dampers too
// (with v~ = v+ the error would be O(h) and the method first order). Still one evaluation per
// step. Symplectic when undamped; stable for h omega < 2 (core/diagnostics/stability_limits.cpp
// writes out this exact map for the damped mode).
#include "forces/accel.hpp"
#include "forces/forces.hpp"
#include "hooke/compute.hpp"
#include "integrators/fixed_step.hpp"
#include "integrators/methods.hpp"

namespace hooke {

namespace {
class Verlet final : public Integrator {
public:
    std::string_view name() const override { return "verlet"; }
    std::string_view label() const override { return "velocity Verlet"; }
    int evals_per_step() const override { return 1; }
    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        const bool v_dependent = m.terms.spring_damping || m.terms.plane_friction || m.terms.plane_damping;
        ws.reserve(m, v_dependent ? 2 : 1);
        double* a = ws[0];
        int evals = 1;
        // The cache is the force at the start of this step; it is stale after an edit, a restore,
        // a barrier event or a change of h (the friction cap depends on h).
        if (!ws.cache_valid || h != cached_h_) {
            power_ = eval_accel(m, s.x.data(), s.v.data(), h, a);
            ++evals;
        }
        double* x = s.x.data();
        double* v = s.v.data();
        const double hh = 0.5 * h;
        const std::size_t e = 3 * m.n_free;
        const double* v_end = v;  // velocity the end force sees
        if (v_dependent) {
            double* vp = ws[1];
            for (std::size_t i = 0; i < e; ++i) {
                v[i] += hh * a[i];
                x[i] += h * v[i];
                vp[i] = v[i] + hh * a[i];  // v~ = v+ + h/2 a
            }
            for (std::size_t i = e; i < 3 * m.n; ++i) vp[i] = v[i];  // pinned: zero velocity
            v_end = vp;
        } else {
            for (std::size_t i = 0; i < e; ++i) {
                v[i] += hh * a[i];
                x[i] += h * v[i];
            }
        }
        const double p0 = power_;
        if (fused_updates()) {  // the closing kick in the pass that forms a (same operations per element)
            power_ = detail::accel_forces(detail::force_plan(m), x, v_end, h, a);
            detail::accel_pass(m, a, [=](std::size_t i, double ai) {
                a[i] = ai;
                v[i] += hh * ai;
            });
        } else {
            power_ = eval_accel(m, x, v_end, h, a);
            for (std::size_t i = 0; i < e; ++i) v[i] += hh * a[i];
        }
        s.dissipated += hh * (p0 + power_);  // trapezoid on the dissipation power
        s.t += h;
        ws.cache_valid = true;
        cached_h_ = h;
        return {evals, 1, 0, 0, h, 0};
    }

private:
    double power_ = 0;
    double cached_h_ = 0;
};
}  // namespace

std::unique_ptr<Integrator> make_verlet(const IntegratorSpec&) { return std::make_unique<Verlet>(); }

}  // namespace hooke
