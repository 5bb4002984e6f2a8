// XPBD's constraint sweep (integrators/xpbd_sweep.hpp): the scalar reference, the AVX2 lanes
// (compiled with a target attribute, chosen by the force path in use) and the SIMD128 lanes of
// the browser build.
#include "integrators/xpbd_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hooke/compute.hpp"

#if defined(__x86_64__) || defined(_M_X64)
#include <immintrin.h>
#elif defined(__wasm_simd128__)
#include <wasm_simd128.h>
#endif

namespace hooke::detail {

namespace {

/// Spring q of the sweep: the reference operations, in their order.
inline double sweep_one(const XpbdSprings& S, std::size_t q, double* x, const double* xp, double worst) {
    const std::size_t a = S.a[q], b = S.b[q];
    const double wa = S.wa[q], wb = S.wb[q];
    const double w = wa + wb;
    if (w == 0) return worst;  // both ends pinned: rejected by check_model()
    const double u0 = x[3 * b] - x[3 * a], u1 = x[3 * b + 1] - x[3 * a + 1], u2 = x[3 * b + 2] - x[3 * a + 2];
    const double len = std::sqrt(u0 * u0 + u1 * u1 + u2 * u2);
    if (len == 0) return worst;  // no direction: the next substep moves them apart
    const double inv_len = 1.0 / len;
    const double n0 = u0 * inv_len, n1 = u1 * inv_len, n2 = u2 * inv_len;
    const double c_val = len - S.rest[q];
    const double alpha = S.alpha[q], gamma = S.gamma[q];
    double rate = 0;  // grad C . (x - x_prev)
    if (gamma != 0)
        rate = n0 * ((x[3 * b] - xp[3 * b]) - (x[3 * a] - xp[3 * a])) +
               n1 * ((x[3 * b + 1] - xp[3 * b + 1]) - (x[3 * a + 1] - xp[3 * a + 1])) +
               n2 * ((x[3 * b + 2] - xp[3 * b + 2]) - (x[3 * a + 2] - xp[3 * a + 2]));
    const double dl = (-c_val - alpha * S.lambda[q] - gamma * rate) / S.denom[q];
    S.lambda[q] += dl;
    x[3 * a] -= wa * dl * n0;
    x[3 * a + 1] -= wa * dl * n1;
    x[3 * a + 2] -= wa * dl * n2;
    x[3 * b] += wb * dl * n0;
    x[3 * b + 1] += wb * dl * n1;
    x[3 * b + 2] += wb * dl * n2;
    return std::max(worst, std::fabs(dl) * w);
}

#if defined(__x86_64__) || defined(_M_X64)
#define HOOKE_AVX2 __attribute__((target("avx2")))

/// The (x, y, z) of particles i0..i3 (3-strided p) as component vectors.
HOOKE_AVX2 inline void load4(const double* p, const std::size_t* i, __m256d& px, __m256d& py, __m256d& pz) {
    const __m256d lo = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + i[0])), _mm_loadu_pd(p + i[2]), 1);
    const __m256d hi = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p + i[1])), _mm_loadu_pd(p + i[3]), 1);
    px = _mm256_unpacklo_pd(lo, hi);  // x0 x1 x2 x3
    py = _mm256_unpackhi_pd(lo, hi);
    pz = _mm256_set_pd(p[i[3] + 2], p[i[2] + 2], p[i[1] + 2], p[i[0] + 2]);
}

/// Stores the (x, y, z) component vectors back to particles i0..i3 where mask lane l is set.
HOOKE_AVX2 inline void store4(double* p, const std::size_t* i, __m256d px, __m256d py, __m256d pz, int mask) {
    alignas(32) double X[4], Y[4], Z[4];
    _mm256_store_pd(X, px);
    _mm256_store_pd(Y, py);
    _mm256_store_pd(Z, pz);
    for (int l = 0; l < 4; ++l)
        if (mask >> l & 1) {
            p[i[l]] = X[l];
            p[i[l] + 1] = Y[l];
            p[i[l] + 2] = Z[l];
        }
}

HOOKE_AVX2 double sweep_avx2(const XpbdSprings& S, std::size_t q0, std::size_t q1, double* x, const double* xp,
                             double worst) {
    const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    const __m256d sign = _mm256_set1_pd(-0.0);
    __m256d worst4 = _mm256_set1_pd(worst);
    std::size_t q = q0;
    for (; q + 4 <= q1; q += 4) {
        const std::size_t ia[4] = {3 * std::size_t(S.a[q]), 3 * std::size_t(S.a[q + 1]), 3 * std::size_t(S.a[q + 2]),
                                   3 * std::size_t(S.a[q + 3])};
        const std::size_t ib[4] = {3 * std::size_t(S.b[q]), 3 * std::size_t(S.b[q + 1]), 3 * std::size_t(S.b[q + 2]),
                                   3 * std::size_t(S.b[q + 3])};
        const __m256d wa = _mm256_loadu_pd(S.wa + q), wb = _mm256_loadu_pd(S.wb + q);
        const __m256d w = _mm256_add_pd(wa, wb);
        __m256d ax, ay, az, bx, by, bz;
        load4(x, ia, ax, ay, az);
        load4(x, ib, bx, by, bz);
        const __m256d u0 = _mm256_sub_pd(bx, ax), u1 = _mm256_sub_pd(by, ay), u2 = _mm256_sub_pd(bz, az);
        const __m256d len = _mm256_sqrt_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(u0, u0), _mm256_mul_pd(u1, u1)), _mm256_mul_pd(u2, u2)));
        // Lanes that update: w != 0 and len != 0 (the scalar sweep's two skips).
        const int live = _mm256_movemask_pd(
            _mm256_and_pd(_mm256_cmp_pd(w, zero, _CMP_NEQ_UQ), _mm256_cmp_pd(len, zero, _CMP_NEQ_UQ)));
        if (live == 0) continue;
        const __m256d inv_len = _mm256_div_pd(one, len);
        const __m256d n0 = _mm256_mul_pd(u0, inv_len), n1 = _mm256_mul_pd(u1, inv_len), n2 = _mm256_mul_pd(u2, inv_len);
        const __m256d c_val = _mm256_sub_pd(len, _mm256_loadu_pd(S.rest + q));
        const __m256d alpha = _mm256_loadu_pd(S.alpha + q), gamma = _mm256_loadu_pd(S.gamma + q);
        __m256d rate = zero;
        const __m256d damped = _mm256_cmp_pd(gamma, zero, _CMP_NEQ_UQ);
        if (_mm256_movemask_pd(damped)) {
            __m256d pax, pay, paz, pbx, pby, pbz;
            load4(xp, ia, pax, pay, paz);
            load4(xp, ib, pbx, pby, pbz);
            const __m256d r = _mm256_add_pd(
                _mm256_add_pd(
                    _mm256_mul_pd(n0, _mm256_sub_pd(_mm256_sub_pd(bx, pbx), _mm256_sub_pd(ax, pax))),
                    _mm256_mul_pd(n1, _mm256_sub_pd(_mm256_sub_pd(by, pby), _mm256_sub_pd(ay, pay)))),
                _mm256_mul_pd(n2, _mm256_sub_pd(_mm256_sub_pd(bz, pbz), _mm256_sub_pd(az, paz))));
            rate = _mm256_blendv_pd(zero, r, damped);  // exactly +0 where gamma = 0, as the scalar sweep
        }
        const __m256d lam = _mm256_loadu_pd(S.lambda + q);
        const __m256d num = _mm256_sub_pd(_mm256_sub_pd(_mm256_xor_pd(c_val, sign), _mm256_mul_pd(alpha, lam)),
                                          _mm256_mul_pd(gamma, rate));
        const __m256d dl = _mm256_div_pd(num, _mm256_loadu_pd(S.denom + q));
        const __m256d live_mask = _mm256_castsi256_pd(_mm256_set_epi64x(
            (live >> 3 & 1) ? -1 : 0, (live >> 2 & 1) ? -1 : 0, (live >> 1 & 1) ? -1 : 0, (live & 1) ? -1 : 0));
        _mm256_storeu_pd(S.lambda + q, _mm256_blendv_pd(lam, _mm256_add_pd(lam, dl), live_mask));
        const __m256d sa = _mm256_mul_pd(wa, dl), sb = _mm256_mul_pd(wb, dl);
        store4(x, ia, _mm256_sub_pd(ax, _mm256_mul_pd(sa, n0)), _mm256_sub_pd(ay, _mm256_mul_pd(sa, n1)),
               _mm256_sub_pd(az, _mm256_mul_pd(sa, n2)), live);
        store4(x, ib, _mm256_add_pd(bx, _mm256_mul_pd(sb, n0)), _mm256_add_pd(by, _mm256_mul_pd(sb, n1)),
               _mm256_add_pd(bz, _mm256_mul_pd(sb, n2)), live);
        // max(worst, v) as std::max(worst, v): v where worst < v, else worst (a NaN v leaves worst).
        const __m256d v = _mm256_mul_pd(_mm256_andnot_pd(sign, dl), w);
        worst4 = _mm256_blendv_pd(worst4, v, _mm256_and_pd(_mm256_cmp_pd(worst4, v, _CMP_LT_OQ), live_mask));
    }
    alignas(32) double W[4];
    _mm256_store_pd(W, worst4);
    for (int l = 0; l < 4; ++l) worst = std::max(worst, W[l]);
    for (; q < q1; ++q) worst = sweep_one(S, q, x, xp, worst);
    return worst;
}
#undef HOOKE_AVX2
#endif

}  // namespace

double xpbd_sweep_scalar(const XpbdSprings& S, std::size_t q0, std::size_t q1, double* x, const double* x_prev,
                         double worst) {
    for (std::size_t q = q0; q < q1; ++q) worst = sweep_one(S, q, x, x_prev, worst);
    return worst;
}

XpbdSweep xpbd_sweep_for_path() {
    const std::string path = force_path();
#if defined(__x86_64__) || defined(_M_X64)
    if (path == "avx2") return &sweep_avx2;
#endif
    return &xpbd_sweep_scalar;
}

}  // namespace hooke::detail
