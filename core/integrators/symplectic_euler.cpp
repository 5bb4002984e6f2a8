// Symplectic (semi-implicit) Euler: v' = v + h a(x, v), x' = x + h v'. First order, symplectic
// for conservative forces: energy error stays bounded and angular momentum is kept to round-off.
// Stable for h omega < 2 on the undamped oscillator.
#include "forces/forces.hpp"
#include "integrators/fixed_step.hpp"
#include "integrators/methods.hpp"

namespace hooke {

namespace {
class SymplecticEuler final : public Integrator {
public:
    std::string_view name() const override { return "symplectic_euler"; }
    std::string_view label() const override { return "symplectic Euler"; }
    int evals_per_step() const override { return 1; }
    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        ws.reserve(m, 1);
        double* a = ws[0];
        const double power = eval_accel(m, s.x.data(), s.v.data(), h, a);
        double* x = s.x.data();
        double* v = s.v.data();
        for (std::size_t i = 0, e = 3 * m.n_free; i < e; ++i) {
            v[i] += h * a[i];
            x[i] += h * v[i];
        }
        s.dissipated += h * power;
        s.t += h;
        return {1, 1, 0, 0, h, 0};
    }
};
}  // namespace

std::unique_ptr<Integrator> make_symplectic_euler(const IntegratorSpec&) { return std::make_unique<SymplecticEuler>(); }

}  // namespace hooke
