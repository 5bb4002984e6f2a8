// The two first-order Euler methods, one force evaluation per step:
//   explicit Euler:   x' = x + h v,   v' = v + h a(x, v)   -- on an undamped oscillator its
//                     amplification |1 + i h omega| > 1 for every h: it always grows;
//   symplectic Euler: v' = v + h a(x, v),   x' = x + h v'  -- symplectic for conservative forces:
//                     bounded energy error, angular momentum kept to round-off; stable for h omega < 2.
#include "forces/forces.hpp"
#include "integrators/fixed_step.hpp"
#include "integrators/methods.hpp"

namespace hooke {

namespace {
template <bool Symplectic>
class Euler final : public Integrator {
public:
    std::string_view name() const override { return Symplectic ? "symplectic_euler" : "explicit_euler"; }
    std::string_view label() const override { return Symplectic ? "symplectic Euler" : "explicit Euler"; }
    int evals_per_step() const override { return 1; }
    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        ws.reserve(m, 1);
        double* a = ws[0];
        const double power = eval_accel(m, s.x.data(), s.v.data(), h, a);
        double* x = s.x.data();
        double* v = s.v.data();
        for (std::size_t i = 0, e = 3 * m.n_free; i < e; ++i) {
            if constexpr (Symplectic) {
                v[i] += h * a[i];
                x[i] += h * v[i];
            } else {
                x[i] += h * v[i];
                v[i] += h * a[i];
            }
        }
        s.dissipated += h * power;
        s.t += h;
        return {1, 1, 0, 0, h, 0};
    }
};
}  // namespace

std::unique_ptr<Integrator> make_explicit_euler(const IntegratorSpec&) { return std::make_unique<Euler<false>>(); }
std::unique_ptr<Integrator> make_symplectic_euler(const IntegratorSpec&) { return std::make_unique<Euler<true>>(); }

}  // namespace hooke
