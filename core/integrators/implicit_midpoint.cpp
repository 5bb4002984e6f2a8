// implicit_midpoint: x' = x + h (v + v')/2, v' = v + h M^-1 f((x + x')/2, (v + v')/2), solved for
// dv = v' - v by Newton's method on R(dv) = M dv - h f(x + h v/2 + h dv/4, v + dv/2) with the
// Jacobian dR/ddv = M - h C/2 - h^2 K/4 (analytic K, C at the current midpoint).
// Second order, symplectic, unconditionally stable; conserves quadratic invariants (angular
// momentum of central forces) up to the Newton tolerance. W' = W + h P(midpoint).
// solver_iterations reports the Newton iterations (one force evaluation and one solve each).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "forces/forces.hpp"
#include "integrators/accuracy_methods.hpp"
#include "integrators/newton.hpp"

namespace hooke {

namespace {
class ImplicitMidpoint final : public Integrator {
public:
    explicit ImplicitMidpoint(const IntegratorSpec& spec) : core_(spec, "implicit_midpoint") {}
    std::string_view name() const override { return "implicit_midpoint"; }
    std::string_view label() const override { return "implicit midpoint"; }
    int evals_per_step() const override { return 0; }  // one per Newton iteration
    StepStats step(const Model& m, State& s, Workspace&, double h) override {
        auto& c = core_;
        c.prepare(m, s);
        const std::size_t f3 = 3 * m.n_free;
        const double* x = s.x.data();
        const double* v = s.v.data();
        double vscale = 0;
        for (std::size_t i = 0; i < f3; ++i) vscale = std::max(vscale, std::fabs(v[i]));
        // Predictor: the previous step's velocity change scaled to this h (zero on the first step).
        if (!(h == last_h_ && s.t == t_end_ && &m == model_)) std::fill(c.dv.begin(), c.dv.end(), 0.0);
        double power = 0, dmax = 0, dprev = 0, scale = 0;
        int it = 0;
        for (it = 1; it <= c.newton_max_iter; ++it) {
            for (std::size_t i = 0; i < f3; ++i) {
                c.xs[i] = x[i] + 0.5 * h * v[i] + 0.25 * h * c.dv[i];  // (x + x')/2
                c.vs[i] = v[i] + 0.5 * c.dv[i];                        // (v + v')/2
            }
            power = eval_force(m, c.xs.data(), c.vs.data(), h, c.f.data());
            c.jac->assemble(m, c.xs.data(), c.vs.data(), h);
            // -R = h f - M dv
            for (std::size_t i = 0; i < f3; ++i) c.b[i] = h * c.f[i] - m.mass[i / 3] * c.dv[i];
            c.solver.solve(*c.jac, 1, -0.5 * h, -0.25 * h * h, c.b.data(), c.delta.data());
            dprev = dmax;
            dmax = 0;
            scale = vscale;
            for (std::size_t i = 0; i < f3; ++i) {
                c.dv[i] += c.delta[i];
                dmax = std::max(dmax, std::fabs(c.delta[i]));
                scale = std::max(scale, std::fabs(c.dv[i]));
            }
            if (!std::isfinite(dmax)) break;
            if (dmax <= c.newton_tol * scale || scale == 0) break;
            // Round-off floor (k (L - L0) cancels to ~ k eps L): corrections stop shrinking.
            if (it >= 3 && dmax >= 0.5 * dprev && dmax <= 1e-9 * scale) break;
        }
        if (!std::isfinite(dmax) || (it > c.newton_max_iter && !(dmax <= 1e-9 * scale))) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "implicit_midpoint: Newton did not converge at t = %.6g with dt = %.3g "
                          "(last correction %.3g m/s); use a smaller dt",
                          s.t, h, dmax);
            throw std::runtime_error(buf);
        }
        double* xo = s.x.data();
        double* vo = s.v.data();
        for (std::size_t i = 0; i < f3; ++i) {
            xo[i] += h * vo[i] + 0.5 * h * c.dv[i];  // x' = x + h (v + v')/2
            vo[i] += c.dv[i];
        }
        s.dissipated += h * power;
        s.t += h;
        last_h_ = h;
        t_end_ = s.t;
        model_ = &m;
        StepStats st;
        st.force_evals = std::min(it, c.newton_max_iter);
        st.solver_iterations = std::min(it, c.newton_max_iter);
        st.h = h;
        return st;
    }

private:
    detail::ImplicitCore core_;
    double last_h_ = 0, t_end_ = 0;
    const Model* model_ = nullptr;
};
}  // namespace

std::unique_ptr<Integrator> make_implicit_midpoint(const IntegratorSpec& spec) {
    return std::make_unique<ImplicitMidpoint>(spec);
}

}  // namespace hooke
