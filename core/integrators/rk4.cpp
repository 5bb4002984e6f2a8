// Classical Runge-Kutta 4 on (x, v, W): four force evaluations per step, fourth order,
// stable for h omega < 2.83 on the undamped oscillator (slowly dissipative near the limit).
//   k1 = f(x, v), k2 = f(x + h/2 v, v + h/2 a1), k3 = f(x + h/2 v2, v + h/2 a2), k4 = f(x + h v3, v + h a3)
//   x' = x + h/6 (v + 2 v2 + 2 v3 + v4),  v' = v + h/6 (a1 + 2 a2 + 2 a3 + a4),  W' = W + h/6 (P1 + 2P2 + 2P3 + P4)
#include "forces/accel.hpp"
#include "forces/forces.hpp"
#include "hooke/compute.hpp"
#include "integrators/fixed_step.hpp"
#include "integrators/methods.hpp"

namespace hooke {

namespace {
// The stage updates, element-wise over the 3 n_free unknowns. The buffers are distinct (restrict),
// so the compiler runs these loops in SIMD lanes: exact IEEE operations, the scalar loops' bits.
void first_stage(std::size_t e, const double* __restrict x, const double* __restrict v, const double* __restrict a,
                 double hh, double* __restrict sx, double* __restrict sv, double* __restrict xs, double* __restrict vs) {
    for (std::size_t i = 0; i < e; ++i) {
        sx[i] = v[i];
        sv[i] = a[i];
        xs[i] = x[i] + hh * v[i];
        vs[i] = v[i] + hh * a[i];
    }
}
void next_stage(std::size_t e, const double* __restrict x, const double* __restrict v, const double* __restrict a,
                double c, double* __restrict sx, double* __restrict sv, double* __restrict xs, double* __restrict vs) {
    for (std::size_t i = 0; i < e; ++i) {
        sx[i] += 2 * vs[i];
        sv[i] += 2 * a[i];
        xs[i] = x[i] + c * vs[i];
        vs[i] = v[i] + c * a[i];
    }
}
void final_update(std::size_t e, double h6, const double* __restrict sx, const double* __restrict sv,
                  const double* __restrict vs, const double* __restrict a, double* __restrict xo, double* __restrict vo) {
    for (std::size_t i = 0; i < e; ++i) {
        xo[i] += h6 * (sx[i] + vs[i]);
        vo[i] += h6 * (sv[i] + a[i]);
    }
}

// The same step with each stage update done in the loop that turns the stage's forces into
// accelerations, a_i = f_i * im3_i (+ g3_i) (forces/accel.hpp): per element the operations of
// eval_accel, first_stage, next_stage and final_update above, in their order, so the same bits
// with four passes over the arrays instead of eight, and the evaluations' dispatch decided once
// per step (detail::ForcePlan). The loops stay out of line so that their restrict parameters hold
// (inlined, the compiler adds run-time overlap checks), and on x86-64 get an AVX2 clone (4 lanes,
// chosen when the program loads; no FMA: the same IEEE operations as the baseline's 2 lanes).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define HOOKE_STAGE_LOOP __attribute__((noinline, target_clones("avx2", "default")))
#else
#define HOOKE_STAGE_LOOP __attribute__((noinline))
#endif
template <bool Gravity>
inline double accel_of(const double* __restrict f, const double* __restrict im3, const double* __restrict g3,
                       std::size_t i) {
    if constexpr (Gravity) return f[i] * im3[i] + g3[i];
    return f[i] * im3[i];
}
template <bool Gravity>
HOOKE_STAGE_LOOP void fused_first(std::size_t e, const double* __restrict f, const double* __restrict im3, const double* __restrict g3,
                 const double* __restrict x, const double* __restrict v, double hh, double* __restrict sx,
                 double* __restrict sv, double* __restrict xs, double* __restrict vs) {
    for (std::size_t i = 0; i < e; ++i) {
        const double ai = accel_of<Gravity>(f, im3, g3, i);
        sx[i] = v[i];
        sv[i] = ai;
        xs[i] = x[i] + hh * v[i];
        vs[i] = v[i] + hh * ai;
    }
}
template <bool Gravity>
HOOKE_STAGE_LOOP void fused_next(std::size_t e, const double* __restrict f, const double* __restrict im3, const double* __restrict g3,
                const double* __restrict x, const double* __restrict v, double c, double* __restrict sx,
                double* __restrict sv, double* __restrict xs, double* __restrict vs) {
    for (std::size_t i = 0; i < e; ++i) {
        const double ai = accel_of<Gravity>(f, im3, g3, i);
        sx[i] += 2 * vs[i];
        sv[i] += 2 * ai;
        xs[i] = x[i] + c * vs[i];
        vs[i] = v[i] + c * ai;
    }
}
template <bool Gravity>
HOOKE_STAGE_LOOP void fused_final(std::size_t e, const double* __restrict f, const double* __restrict im3, const double* __restrict g3,
                 double h6, const double* __restrict sx, const double* __restrict sv, const double* __restrict vs,
                 double* __restrict xo, double* __restrict vo) {
    for (std::size_t i = 0; i < e; ++i) {
        const double ai = accel_of<Gravity>(f, im3, g3, i);
        xo[i] += h6 * (sx[i] + vs[i]);
        vo[i] += h6 * (sv[i] + ai);
    }
}

template <bool Gravity>
double fused_step(const Model& m, State& s, double h, double* const* w) {
    double* xs = w[0];
    double* vs = w[1];
    double* f = w[2];
    double* sx = w[3];
    double* sv = w[4];
    double* im3 = w[5];
    double* g3 = w[6];
    const double* x = s.x.data();
    const double* v = s.v.data();
    const std::size_t e = 3 * m.n_free;
    const double hh = 0.5 * h;
    const detail::ForcePlan plan = detail::force_plan(m);
    detail::accel_factors(m, im3, g3);
    double psum = detail::accel_forces(plan, x, v, h, f);
    fused_first<Gravity>(e, f, im3, g3, x, v, hh, sx, sv, xs, vs);
    psum += 2 * detail::accel_forces(plan, xs, vs, h, f);
    fused_next<Gravity>(e, f, im3, g3, x, v, hh, sx, sv, xs, vs);
    psum += 2 * detail::accel_forces(plan, xs, vs, h, f);
    fused_next<Gravity>(e, f, im3, g3, x, v, h, sx, sv, xs, vs);
    psum += detail::accel_forces(plan, xs, vs, h, f);
    fused_final<Gravity>(e, f, im3, g3, h / 6, sx, sv, vs, s.x.data(), s.v.data());
    return psum;
}

class RK4 final : public Integrator {
public:
    std::string_view name() const override { return "rk4"; }
    std::string_view label() const override { return "RK4"; }
    int evals_per_step() const override { return 4; }
    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        ws.reserve(m, 7);
        double* xs = ws[0];    // stage position
        double* vs = ws[1];    // stage velocity
        double* a = ws[2];     // stage acceleration
        double* sx = ws[3];    // running sum of position slopes
        double* sv = ws[4];    // running sum of velocity slopes
        const double* x = s.x.data();
        const double* v = s.v.data();
        const std::size_t e = 3 * m.n_free;
        const double hh = 0.5 * h;
        detail::copy_pinned(m, s, xs, vs);
        if (fused_updates()) {
            double* w[7] = {xs, vs, a, sx, sv, ws[5], ws[6]};
            const double psum = m.terms.gravity ? fused_step<true>(m, s, h, w) : fused_step<false>(m, s, h, w);
            s.dissipated += h / 6 * psum;
            s.t += h;
            return {4, 1, 0, 0, h, 0};
        }
        double p = eval_accel(m, x, v, h, a);
        double psum = p;
        first_stage(e, x, v, a, hh, sx, sv, xs, vs);
        p = eval_accel(m, xs, vs, h, a);
        psum += 2 * p;
        next_stage(e, x, v, a, hh, sx, sv, xs, vs);
        p = eval_accel(m, xs, vs, h, a);
        psum += 2 * p;
        next_stage(e, x, v, a, h, sx, sv, xs, vs);
        p = eval_accel(m, xs, vs, h, a);
        psum += p;
        const double h6 = h / 6;
        final_update(e, h6, sx, sv, vs, a, s.x.data(), s.v.data());
        s.dissipated += h6 * psum;
        s.t += h;
        return {4, 1, 0, 0, h, 0};
    }
};
}  // namespace

std::unique_ptr<Integrator> make_rk4(const IntegratorSpec&) { return std::make_unique<RK4>(); }

}  // namespace hooke
