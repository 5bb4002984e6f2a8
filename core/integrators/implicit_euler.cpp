// implicit_euler: Baraff & Witkin's linearly implicit Euler (one Newton step per time step),
//   M dv = h f(x + h (v + dv), v + dv)  linearised at (x, v):
//   (M - h C - h^2 K) dv = h (f0 + h K v),   v' = v + dv,   x' = x + h v',   W' = W + h P(x', v').
// First order, unconditionally stable, and dissipative: a spin omega loses about (omega h)^2 per
// step, (L0/L)^2 = 1 + 2 h omega^2 t (PHYSICS.md 4). One force evaluation per step (the force
// at the new point is the next step's f0); solver_iterations reports the CG iterations (1 for LDLT).
#include "forces/forces.hpp"
#include "integrators/accuracy_methods.hpp"
#include "integrators/newton.hpp"

namespace hooke {

namespace {
class ImplicitEuler final : public Integrator {
public:
    explicit ImplicitEuler(const IntegratorSpec& spec) : core_(spec, "implicit_euler") {}
    std::string_view name() const override { return "implicit_euler"; }
    std::string_view label() const override { return "implicit Euler"; }
    int evals_per_step() const override { return 1; }
    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        auto& c = core_;
        const bool rebuilt = c.prepare(m, s);
        const std::size_t f3 = 3 * m.n_free;
        int evals = 0;
        if (rebuilt || !ws.cache_valid || h != cached_h_ || s.t != t_end_ || &m != model_) {
            power_ = eval_force(m, s.x.data(), s.v.data(), h, c.f.data());
            ++evals;
        }
        c.jac->assemble(m, s.x.data(), s.v.data(), h);
        // b = h (f0 + h K v)
        c.jac->apply(0, 0, 1, s.v.data(), c.b.data());
        for (std::size_t i = 0; i < f3; ++i) c.b[i] = h * (c.f[i] + h * c.b[i]);
        const int iters = c.solver.solve(*c.jac, 1, -h, -h * h, c.b.data(), c.dv.data());
        double* x = s.x.data();
        double* v = s.v.data();
        for (std::size_t i = 0; i < f3; ++i) {
            v[i] += c.dv[i];
            x[i] += h * v[i];
        }
        power_ = eval_force(m, x, v, h, c.f.data());  // cached as the next step's f0
        ++evals;
        s.dissipated += h * power_;
        s.t += h;
        ws.cache_valid = true;
        cached_h_ = h;
        t_end_ = s.t;
        model_ = &m;
        StepStats st;
        st.force_evals = evals;
        st.solver_iterations = iters;
        st.h = h;
        return st;
    }

private:
    detail::ImplicitCore core_;
    double power_ = 0, cached_h_ = 0, t_end_ = 0;
    const Model* model_ = nullptr;
};
}  // namespace

std::unique_ptr<Integrator> make_implicit_euler(const IntegratorSpec& spec) {
    return std::make_unique<ImplicitEuler>(spec);
}

}  // namespace hooke
