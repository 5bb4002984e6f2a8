// implicit_midpoint: x' = x + h (v + v')/2, v' = v + h M^-1 f((x + x')/2, (v + v')/2), solved for
// dv = v' - v by Newton's method on R(dv) = M dv - h f(x + h v/2 + h dv/4, v + dv/2) with the
// Jacobian dR/ddv = M - h C/2 - h^2 K/4 (analytic K, C at the current midpoint), until the
// correction is below newton_tol of the velocity scale (or stalls at the round-off floor).
// Second order, symplectic, unconditionally stable; conserves quadratic invariants (angular
// momentum of central forces) up to the Newton tolerance. W' = W + h P(midpoint).
// Energy guard (integrators/newton.hpp): a step whose Newton iteration does not converge, or
// whose converged root raises E + W above its reference (a spurious root, or the midpoint rule's
// own endpoint stretch ~ L (h omega)^2 / 8 on a rotating stiff body), is retaken as 2, 4, ...
// sub-steps; each sub-step is again the midpoint rule, so the order and the conservation of
// L_z are kept. solver_iterations reports the Newton iterations (one force evaluation and one
// solve each).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "forces/forces.hpp"
#include "integrators/methods.hpp"
#include "integrators/newton.hpp"

namespace hooke {

namespace {
class ImplicitMidpoint final : public Integrator {
public:
    explicit ImplicitMidpoint(const IntegratorSpec& spec) : core_(spec, "implicit_midpoint") {}
    std::string_view name() const override { return "implicit_midpoint"; }
    std::string_view label() const override { return "implicit midpoint"; }
    int evals_per_step() const override { return 0; }  // one per Newton iteration
    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        auto& c = core_;
        const bool rebuilt = c.prepare(m, s);
        c.arm_guard(m, h);
        const bool continued = !rebuilt && ws.cache_valid && s.t == t_end_ && &m == model_;
        if (!continued) c.reset_guard(m, s);
        // Predictor: the previous (sub-)step's velocity change (zero on the first step).
        if (!(continued && h == last_h_)) std::fill(c.dv.begin(), c.dv.end(), 0.0);
        StepStats st;
        st.h = h;
        double last_dmax = 0;
        c.take_substeps(
            s, h, [&](double hs) { return substep(m, s, hs, st, last_dmax); },
            [&] { std::fill(c.dv.begin(), c.dv.end(), 0.0); },
            [&](double t0, long n) {
                char buf[240];
                std::snprintf(buf, sizeof buf,
                              "implicit_midpoint: Newton did not converge to an energy-safe root at t = %.6g with "
                              "dt = %.3g even in %ld sub-steps (last correction %.3g m/s); use a smaller dt",
                              t0, h, n, last_dmax);
                return std::string(buf);
            });
        ws.cache_valid = true;
        last_h_ = h;
        t_end_ = s.t;
        model_ = &m;
        return st;
    }

private:
    // One midpoint step of hs from s; false when Newton fails or the energy guard rejects it.
    bool substep(const Model& m, State& s, double hs, StepStats& st, double& dmax) {
        auto& c = core_;
        const std::size_t f3 = 3 * m.n_free;
        const double* x = s.x.data();
        const double* v = s.v.data();
        double vscale = 0;
        for (std::size_t i = 0; i < f3; ++i) vscale = std::max(vscale, std::fabs(v[i]));
        double power = 0, dprev = 0, scale = 0;
        dmax = 0;
        int it = 0;
        for (it = 1; it <= c.newton_max_iter; ++it) {
            for (std::size_t i = 0; i < f3; ++i) {
                c.xs[i] = x[i] + 0.5 * hs * v[i] + 0.25 * hs * c.dv[i];  // (x + x')/2
                c.vs[i] = v[i] + 0.5 * c.dv[i];                         // (v + v')/2
            }
            power = eval_force(m, c.xs.data(), c.vs.data(), hs, c.f.data());
            c.jac->assemble(m, c.xs.data(), c.vs.data(), hs);
            // -R = h f - M dv
            for (std::size_t i = 0; i < f3; ++i) c.b[i] = hs * c.f[i] - m.mass[i / 3] * c.dv[i];
            c.solver.solve(*c.jac, 1, -0.5 * hs, -0.25 * hs * hs, c.b.data(), c.delta.data());
            ++st.force_evals;
            ++st.solver_iterations;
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
        if (!std::isfinite(dmax) || (it > c.newton_max_iter && !(dmax <= 1e-9 * scale))) return false;
        double* xo = s.x.data();
        double* vo = s.v.data();
        for (std::size_t i = 0; i < f3; ++i) {
            xo[i] += hs * vo[i] + 0.5 * hs * c.dv[i];  // x' = x + h (v + v')/2
            vo[i] += c.dv[i];
        }
        s.dissipated += hs * power;
        s.t += hs;
        return c.energy_ok(m, s);
    }

    detail::ImplicitCore core_;
    double last_h_ = 0, t_end_ = 0;
    const Model* model_ = nullptr;
};
}  // namespace

std::unique_ptr<Integrator> make_implicit_midpoint(const IntegratorSpec& spec) {
    return std::make_unique<ImplicitMidpoint>(spec);
}

}  // namespace hooke
