// implicit_euler: Baraff & Witkin's linearly implicit Euler (one Newton step per time step),
//   M dv = h f(x + h (v + dv), v + dv)  linearised at (x, v):
//   (M - h C - h^2 K) dv = h (f0 + h K v),   v' = v + dv,   x' = x + h v',   W' = W + h P(x', v').
// First order, unconditionally stable, and dissipative: a spin omega loses
// (L0/L)^2 - 1 = 2 h omega^2 t (1 + h^2 Omega^2 / 2), Omega the frequency of the springs carrying
// the centripetal load (docs/accuracy.md; PHYSICS.md 4 gives the soft-spring limit). One force
// evaluation per step (the force at the new point is the next step's f0); solver_iterations
// reports the CG iterations (1 for LDLT).
// Energy guard (integrators/newton.hpp): when the linearised step would raise E + W above its
// reference (only at the extremes, e.g. dt = 0.1 on a rotating body with k = 1e9), the sub-step
// is finished by Newton iterations on the full backward Euler residual
//   R(dv) = M dv - h f(x + h (v + dv), v + dv),   dR/ddv = M - h C - h^2 K at the end point,
// (converged backward Euler dissipates: E' + h P' <= E - |dv|_M^2 / 2 for convex potentials),
// and when that does not converge or still gains energy, the step is retaken as sub-steps.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "forces/forces.hpp"
#include "integrators/methods.hpp"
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
        c.arm_guard(m, h);
        const bool continued = !rebuilt && ws.cache_valid && s.t == t_end_ && &m == model_;
        if (!continued) {
            c.reset_guard(m, s);
            f_h_ = 0;  // cached f0 stale
        }
        StepStats st;
        st.h = h;
        c.take_substeps(
            s, h, [&](double hs) { return substep(m, s, hs, st); }, [&] { f_h_ = 0; },
            [&](double t0, long n) {
                char buf[220];
                std::snprintf(buf, sizeof buf,
                              "implicit_euler: energy would rise above its start value at t = %.6g even with %ld "
                              "sub-steps of dt = %.3g; use a smaller dt",
                              t0, n, h);
                return std::string(buf);
            });
        ws.cache_valid = true;
        t_end_ = s.t;
        model_ = &m;
        return st;
    }

private:
    // One step of hs from s; false when the energy guard rejects it (s is then garbage).
    bool substep(const Model& m, State& s, double hs, StepStats& st) {
        auto& c = core_;
        const std::size_t f3 = 3 * m.n_free;
        if (f_h_ != hs) {
            power_ = eval_force(m, s.x.data(), s.v.data(), hs, c.f.data());
            ++st.force_evals;
        }
        double* x = s.x.data();
        double* v = s.v.data();
        c.jac->assemble(m, x, v, hs);
        // b = h (f0 + h K v)
        c.jac->apply(0, 0, 1, v, c.b.data());
        for (std::size_t i = 0; i < f3; ++i) c.b[i] = hs * (c.f[i] + hs * c.b[i]);
        st.solver_iterations += c.solver.solve(*c.jac, 1, -hs, -hs * hs, c.b.data(), c.dv.data());
        // Keep the start (x, v) in xs, vs: the Newton fallback needs them.
        std::copy(s.x.begin(), s.x.end(), c.xs.begin());
        std::copy(s.v.begin(), s.v.end(), c.vs.begin());
        for (std::size_t i = 0; i < f3; ++i) {
            v[i] += c.dv[i];
            x[i] += hs * v[i];
        }
        power_ = eval_force(m, x, v, hs, c.f.data());  // cached as the next step's f0
        ++st.force_evals;
        f_h_ = hs;
        const double w_start = s.dissipated;
        s.dissipated = w_start + hs * power_;
        s.t += hs;
        if (c.energy_ok(m, s)) return true;
        // Newton on the backward Euler residual, from the linearised step's dv.
        double dmax = INFINITY, scale = 0;
        for (int it = 1; it <= c.newton_max_iter; ++it) {
            c.jac->assemble(m, x, v, hs);
            for (std::size_t i = 0; i < f3; ++i) c.b[i] = hs * c.f[i] - m.mass[i / 3] * c.dv[i];  // -R
            st.solver_iterations += c.solver.solve(*c.jac, 1, -hs, -hs * hs, c.b.data(), c.delta.data());
            dmax = 0;
            scale = 0;
            for (std::size_t i = 0; i < f3; ++i) {
                c.dv[i] += c.delta[i];
                dmax = std::max(dmax, std::fabs(c.delta[i]));
                scale = std::max({scale, std::fabs(c.dv[i]), std::fabs(c.vs[i])});
                v[i] = c.vs[i] + c.dv[i];
                x[i] = c.xs[i] + hs * v[i];
            }
            power_ = eval_force(m, x, v, hs, c.f.data());
            ++st.force_evals;
            if (!std::isfinite(dmax)) return false;
            if (dmax <= c.newton_tol * scale || scale == 0) break;
        }
        if (!(dmax <= 1e-9 * scale)) return false;  // not converged
        s.dissipated = w_start + hs * power_;
        return c.energy_ok(m, s);
    }

    detail::ImplicitCore core_;
    double power_ = 0, f_h_ = 0, t_end_ = 0;
    const Model* model_ = nullptr;
};
}  // namespace

std::unique_ptr<Integrator> make_implicit_euler(const IntegratorSpec& spec) {
    return std::make_unique<ImplicitEuler>(spec);
}

}  // namespace hooke
