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

/// Spring j's term of the damping work, added to removed (the reference operations).
inline double damping_one(const std::uint32_t* sa, const std::uint32_t* sb, const double* sc, std::size_t j,
                          const double* x, const double* v, double hs, double removed) {
    const double c = sc[j];
    if (c == 0) return removed;
    const std::size_t a = sa[j], b = sb[j];
    double u[3], dv[3];
    for (int k = 0; k < 3; ++k) {
        u[k] = x[3 * b + k] - x[3 * a + k];
        dv[k] = v[3 * b + k] - v[3 * a + k];
    }
    const double len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    if (len == 0) return removed;
    const double rate = (u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2]) / len;
    return removed + hs * c * rate * rate;
}

double damping_scalar(const std::uint32_t* sa, const std::uint32_t* sb, const double* sc, std::size_t ns,
                      const double* x, const double* v, double hs, double removed) {
    for (std::size_t j = 0; j < ns; ++j) removed = damping_one(sa, sb, sc, j, x, v, hs, removed);
    return removed;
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
HOOKE_AVX2 double damping_avx2(const std::uint32_t* sa, const std::uint32_t* sb, const double* sc, std::size_t ns,
                               const double* x, const double* v, double hs, double removed) {
    const __m256d zero = _mm256_setzero_pd(), h = _mm256_set1_pd(hs);
    std::size_t j = 0;
    for (; j + 4 <= ns; j += 4) {
        const __m256d c = _mm256_loadu_pd(sc + j);
        const int damped = _mm256_movemask_pd(_mm256_cmp_pd(c, zero, _CMP_NEQ_UQ));
        if (damped == 0) continue;
        const std::size_t ia[4] = {3 * std::size_t(sa[j]), 3 * std::size_t(sa[j + 1]), 3 * std::size_t(sa[j + 2]),
                                   3 * std::size_t(sa[j + 3])};
        const std::size_t ib[4] = {3 * std::size_t(sb[j]), 3 * std::size_t(sb[j + 1]), 3 * std::size_t(sb[j + 2]),
                                   3 * std::size_t(sb[j + 3])};
        __m256d ax, ay, az, bx, by, bz, vax, vay, vaz, vbx, vby, vbz;
        load4(x, ia, ax, ay, az);
        load4(x, ib, bx, by, bz);
        load4(v, ia, vax, vay, vaz);
        load4(v, ib, vbx, vby, vbz);
        const __m256d u0 = _mm256_sub_pd(bx, ax), u1 = _mm256_sub_pd(by, ay), u2 = _mm256_sub_pd(bz, az);
        const __m256d d0 = _mm256_sub_pd(vbx, vax), d1 = _mm256_sub_pd(vby, vay), d2 = _mm256_sub_pd(vbz, vaz);
        const __m256d len = _mm256_sqrt_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(u0, u0), _mm256_mul_pd(u1, u1)), _mm256_mul_pd(u2, u2)));
        const int live = damped & _mm256_movemask_pd(_mm256_cmp_pd(len, zero, _CMP_NEQ_UQ));
        const __m256d rate = _mm256_div_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(u0, d0), _mm256_mul_pd(u1, d1)), _mm256_mul_pd(u2, d2)), len);
        alignas(32) double t[4];
        _mm256_store_pd(t, _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(h, c), rate), rate));
        for (int l = 0; l < 4; ++l)
            if (live >> l & 1) removed = removed + t[l];
    }
    for (; j < ns; ++j) removed = damping_one(sa, sb, sc, j, x, v, hs, removed);
    return removed;
}
#undef HOOKE_AVX2
#endif

#if defined(__wasm_simd128__)
/// The (x, y, z) of particles i0, i1 (3-strided p) as component vectors.
inline void load2(const double* p, const std::size_t* i, v128_t& px, v128_t& py, v128_t& pz) {
    const v128_t p0 = wasm_v128_load(p + i[0]), p1 = wasm_v128_load(p + i[1]);
    px = wasm_i64x2_shuffle(p0, p1, 0, 2);
    py = wasm_i64x2_shuffle(p0, p1, 1, 3);
    pz = wasm_f64x2_make(p[i[0] + 2], p[i[1] + 2]);
}

/// Stores the component vectors back to particles i0, i1 where mask bit l is set.
inline void store2(double* p, const std::size_t* i, v128_t px, v128_t py, v128_t pz, int mask) {
    if (mask & 1) {
        wasm_v128_store(p + i[0], wasm_i64x2_shuffle(px, py, 0, 2));
        p[i[0] + 2] = wasm_f64x2_extract_lane(pz, 0);
    }
    if (mask & 2) {
        wasm_v128_store(p + i[1], wasm_i64x2_shuffle(px, py, 1, 3));
        p[i[1] + 2] = wasm_f64x2_extract_lane(pz, 1);
    }
}

double sweep_simd128(const XpbdSprings& S, std::size_t q0, std::size_t q1, double* x, const double* xp, double worst) {
    const v128_t one = wasm_f64x2_splat(1.0), zero = wasm_f64x2_splat(0.0);
    v128_t worst2 = wasm_f64x2_splat(worst);
    std::size_t q = q0;
    for (; q + 2 <= q1; q += 2) {
        const std::size_t ia[2] = {3 * std::size_t(S.a[q]), 3 * std::size_t(S.a[q + 1])};
        const std::size_t ib[2] = {3 * std::size_t(S.b[q]), 3 * std::size_t(S.b[q + 1])};
        const v128_t wa = wasm_v128_load(S.wa + q), wb = wasm_v128_load(S.wb + q);
        const v128_t w = wasm_f64x2_add(wa, wb);
        v128_t ax, ay, az, bx, by, bz;
        load2(x, ia, ax, ay, az);
        load2(x, ib, bx, by, bz);
        const v128_t u0 = wasm_f64x2_sub(bx, ax), u1 = wasm_f64x2_sub(by, ay), u2 = wasm_f64x2_sub(bz, az);
        const v128_t len = wasm_f64x2_sqrt(
            wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(u0, u0), wasm_f64x2_mul(u1, u1)), wasm_f64x2_mul(u2, u2)));
        // Lanes that update: w != 0 and len != 0 (the scalar sweep's two skips).
        const v128_t live_mask = wasm_v128_and(wasm_f64x2_ne(w, zero), wasm_f64x2_ne(len, zero));
        const int live = wasm_i64x2_bitmask(live_mask);
        if (live == 0) continue;
        const v128_t inv_len = wasm_f64x2_div(one, len);
        const v128_t n0 = wasm_f64x2_mul(u0, inv_len), n1 = wasm_f64x2_mul(u1, inv_len), n2 = wasm_f64x2_mul(u2, inv_len);
        const v128_t c_val = wasm_f64x2_sub(len, wasm_v128_load(S.rest + q));
        const v128_t alpha = wasm_v128_load(S.alpha + q), gamma = wasm_v128_load(S.gamma + q);
        v128_t rate = zero;
        const v128_t damped = wasm_f64x2_ne(gamma, zero);
        if (wasm_i64x2_bitmask(damped)) {
            v128_t pax, pay, paz, pbx, pby, pbz;
            load2(xp, ia, pax, pay, paz);
            load2(xp, ib, pbx, pby, pbz);
            const v128_t r = wasm_f64x2_add(
                wasm_f64x2_add(wasm_f64x2_mul(n0, wasm_f64x2_sub(wasm_f64x2_sub(bx, pbx), wasm_f64x2_sub(ax, pax))),
                               wasm_f64x2_mul(n1, wasm_f64x2_sub(wasm_f64x2_sub(by, pby), wasm_f64x2_sub(ay, pay)))),
                wasm_f64x2_mul(n2, wasm_f64x2_sub(wasm_f64x2_sub(bz, pbz), wasm_f64x2_sub(az, paz))));
            rate = wasm_v128_bitselect(r, zero, damped);  // exactly +0 where gamma = 0, as the scalar sweep
        }
        const v128_t lam = wasm_v128_load(S.lambda + q);
        const v128_t num = wasm_f64x2_sub(wasm_f64x2_sub(wasm_f64x2_neg(c_val), wasm_f64x2_mul(alpha, lam)),
                                          wasm_f64x2_mul(gamma, rate));
        const v128_t dl = wasm_f64x2_div(num, wasm_v128_load(S.denom + q));
        wasm_v128_store(S.lambda + q, wasm_v128_bitselect(wasm_f64x2_add(lam, dl), lam, live_mask));
        const v128_t sa = wasm_f64x2_mul(wa, dl), sb = wasm_f64x2_mul(wb, dl);
        store2(x, ia, wasm_f64x2_sub(ax, wasm_f64x2_mul(sa, n0)), wasm_f64x2_sub(ay, wasm_f64x2_mul(sa, n1)),
               wasm_f64x2_sub(az, wasm_f64x2_mul(sa, n2)), live);
        store2(x, ib, wasm_f64x2_add(bx, wasm_f64x2_mul(sb, n0)), wasm_f64x2_add(by, wasm_f64x2_mul(sb, n1)),
               wasm_f64x2_add(bz, wasm_f64x2_mul(sb, n2)), live);
        // max(worst, v) as std::max(worst, v): v where worst < v, else worst (a NaN v leaves worst).
        const v128_t v = wasm_f64x2_mul(wasm_f64x2_abs(dl), w);
        worst2 = wasm_v128_bitselect(v, worst2, wasm_v128_and(wasm_f64x2_lt(worst2, v), live_mask));
    }
    worst = std::max(worst, wasm_f64x2_extract_lane(worst2, 0));
    worst = std::max(worst, wasm_f64x2_extract_lane(worst2, 1));
    for (; q < q1; ++q) worst = sweep_one(S, q, x, xp, worst);
    return worst;
}

double damping_simd128(const std::uint32_t* sa, const std::uint32_t* sb, const double* sc, std::size_t ns,
                       const double* x, const double* v, double hs, double removed) {
    const v128_t zero = wasm_f64x2_splat(0.0), h = wasm_f64x2_splat(hs);
    std::size_t j = 0;
    for (; j + 2 <= ns; j += 2) {
        const v128_t c = wasm_v128_load(sc + j);
        const int damped = wasm_i64x2_bitmask(wasm_f64x2_ne(c, zero));
        if (damped == 0) continue;
        const std::size_t ia[2] = {3 * std::size_t(sa[j]), 3 * std::size_t(sa[j + 1])};
        const std::size_t ib[2] = {3 * std::size_t(sb[j]), 3 * std::size_t(sb[j + 1])};
        v128_t ax, ay, az, bx, by, bz, vax, vay, vaz, vbx, vby, vbz;
        load2(x, ia, ax, ay, az);
        load2(x, ib, bx, by, bz);
        load2(v, ia, vax, vay, vaz);
        load2(v, ib, vbx, vby, vbz);
        const v128_t u0 = wasm_f64x2_sub(bx, ax), u1 = wasm_f64x2_sub(by, ay), u2 = wasm_f64x2_sub(bz, az);
        const v128_t d0 = wasm_f64x2_sub(vbx, vax), d1 = wasm_f64x2_sub(vby, vay), d2 = wasm_f64x2_sub(vbz, vaz);
        const v128_t len = wasm_f64x2_sqrt(
            wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(u0, u0), wasm_f64x2_mul(u1, u1)), wasm_f64x2_mul(u2, u2)));
        const int live = damped & wasm_i64x2_bitmask(wasm_f64x2_ne(len, zero));
        const v128_t rate = wasm_f64x2_div(
            wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(u0, d0), wasm_f64x2_mul(u1, d1)), wasm_f64x2_mul(u2, d2)), len);
        const v128_t t = wasm_f64x2_mul(wasm_f64x2_mul(wasm_f64x2_mul(h, c), rate), rate);
        if (live & 1) removed = removed + wasm_f64x2_extract_lane(t, 0);
        if (live & 2) removed = removed + wasm_f64x2_extract_lane(t, 1);
    }
    for (; j < ns; ++j) removed = damping_one(sa, sb, sc, j, x, v, hs, removed);
    return removed;
}
#endif

}  // namespace

double xpbd_sweep_scalar(const XpbdSprings& S, std::size_t q0, std::size_t q1, double* x, const double* x_prev,
                         double worst) {
    for (std::size_t q = q0; q < q1; ++q) worst = sweep_one(S, q, x, x_prev, worst);
    return worst;
}

XpbdDampingWork xpbd_damping_work_for_path() {
#if defined(__x86_64__) || defined(_M_X64)
    if (force_path() == "avx2") return &damping_avx2;
#elif defined(__wasm_simd128__)
    if (force_path() == "simd128") return &damping_simd128;
#endif
    return &damping_scalar;
}

XpbdSweep xpbd_sweep_for_path() {
    const std::string path = force_path();
#if defined(__x86_64__) || defined(_M_X64)
    if (path == "avx2") return &sweep_avx2;
#elif defined(__wasm_simd128__)
    if (path == "simd128") return &sweep_simd128;
#endif
    return &xpbd_sweep_scalar;
}

}  // namespace hooke::detail
