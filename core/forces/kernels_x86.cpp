// x86-64 spring kernels: SSE2 (the x86-64 baseline, 2 lanes) and AVX2 (4 lanes, compiled with a
// target attribute and chosen at run time, so the binary still runs on any x86-64). Lane arithmetic
// is the scalar reference's, operation for operation (see kernels.hpp).
#include "forces/kernels.hpp"

#if defined(__x86_64__) || defined(_M_X64)
#include <immintrin.h>

namespace hooke::detail {

namespace {

template <bool Damping>
void springs_sse2(const SpringArrays& S, const double* x, const double* v, std::size_t s0, std::size_t s1,
                  const SpringOut& o) {
    std::size_t s = s0;
    const __m128d one = _mm_set1_pd(1.0);
    for (; s + 2 <= s1; s += 2) {
        const std::size_t i0 = 3 * std::size_t(S.a[s]), i1 = 3 * std::size_t(S.a[s + 1]);
        const std::size_t j0 = 3 * std::size_t(S.b[s]), j1 = 3 * std::size_t(S.b[s + 1]);
        // (x, y) of u per spring in one register, then transposed: the same subtractions
        const __m128d d0 = _mm_sub_pd(_mm_loadu_pd(x + j0), _mm_loadu_pd(x + i0));
        const __m128d d1 = _mm_sub_pd(_mm_loadu_pd(x + j1), _mm_loadu_pd(x + i1));
        const __m128d ux = _mm_unpacklo_pd(d0, d1), uy = _mm_unpackhi_pd(d0, d1);
        const __m128d uz = _mm_sub_pd(_mm_set_pd(x[j1 + 2], x[j0 + 2]), _mm_set_pd(x[i1 + 2], x[i0 + 2]));
        const __m128d len =
            _mm_sqrt_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(ux, ux), _mm_mul_pd(uy, uy)), _mm_mul_pd(uz, uz)));
        const __m128d inv = _mm_div_pd(one, len);
        __m128d mag = _mm_mul_pd(_mm_loadu_pd(S.k + s), _mm_sub_pd(len, _mm_loadu_pd(S.rest + s)));
        if constexpr (Damping) {
            const __m128d e0 = _mm_sub_pd(_mm_loadu_pd(v + j0), _mm_loadu_pd(v + i0));
            const __m128d e1 = _mm_sub_pd(_mm_loadu_pd(v + j1), _mm_loadu_pd(v + i1));
            const __m128d wx = _mm_unpacklo_pd(e0, e1), wy = _mm_unpackhi_pd(e0, e1);
            const __m128d wz = _mm_sub_pd(_mm_set_pd(v[j1 + 2], v[j0 + 2]), _mm_set_pd(v[i1 + 2], v[i0 + 2]));
            const __m128d rv = _mm_mul_pd(
                _mm_add_pd(_mm_add_pd(_mm_mul_pd(wx, ux), _mm_mul_pd(wy, uy)), _mm_mul_pd(wz, uz)), inv);
            const __m128d cr = _mm_mul_pd(_mm_loadu_pd(S.c + s), rv);
            mag = _mm_add_pd(mag, cr);
            _mm_storeu_pd(o.pw + (s - s0), _mm_mul_pd(cr, rv));
        }
        const __m128d si = _mm_mul_pd(mag, inv);
        const __m128d fx = _mm_mul_pd(si, ux), fy = _mm_mul_pd(si, uy);
        if (o.fxy) {
            _mm_storeu_pd(o.fxy + 2 * (s - s0), _mm_unpacklo_pd(fx, fy));
            _mm_storeu_pd(o.fxy + 2 * (s - s0) + 2, _mm_unpackhi_pd(fx, fy));
        } else {
            _mm_storeu_pd(o.fx + (s - s0), fx);
            _mm_storeu_pd(o.fy + (s - s0), fy);
        }
        _mm_storeu_pd(o.fz + (s - s0), _mm_mul_pd(si, uz));
    }
    springs_scalar_tail<Damping>(S, x, v, s0, s, s1, o);
}

/// p[j_l] - p[i_l] for the 3 components of 4 springs l: the (x, y) pair of each spring in one
/// 128-bit subtraction, z in one 256-bit one, then transposed into component vectors. The same
/// IEEE subtractions as the scalar loop; AVX2 gathers are slower than these loads on the CPUs measured.
__attribute__((target("avx2"))) inline void diff4(const double* p, std::size_t i0, std::size_t i1, std::size_t i2,
                                                  std::size_t i3, std::size_t j0, std::size_t j1, std::size_t j2,
                                                  std::size_t j3, __m256d& dx, __m256d& dy, __m256d& dz) {
    const __m128d d0 = _mm_sub_pd(_mm_loadu_pd(p + j0), _mm_loadu_pd(p + i0));
    const __m128d d1 = _mm_sub_pd(_mm_loadu_pd(p + j1), _mm_loadu_pd(p + i1));
    const __m128d d2 = _mm_sub_pd(_mm_loadu_pd(p + j2), _mm_loadu_pd(p + i2));
    const __m128d d3 = _mm_sub_pd(_mm_loadu_pd(p + j3), _mm_loadu_pd(p + i3));
    const __m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(d0), d2, 1);  // d0 | d2
    const __m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(d1), d3, 1);  // d1 | d3
    dx = _mm256_unpacklo_pd(a, b);  // x0 x1 x2 x3
    dy = _mm256_unpackhi_pd(a, b);
    dz = _mm256_sub_pd(_mm256_set_pd(p[j3 + 2], p[j2 + 2], p[j1 + 2], p[j0 + 2]),
                       _mm256_set_pd(p[i3 + 2], p[i2 + 2], p[i1 + 2], p[i0 + 2]));
}

template <bool Damping>
__attribute__((target("avx2"))) void springs_avx2(const SpringArrays& S, const double* x, const double* v,
                                                  std::size_t s0, std::size_t s1, const SpringOut& o) {
    std::size_t s = s0;
    const __m256d one = _mm256_set1_pd(1.0);
    for (; s + 4 <= s1; s += 4) {
        const std::size_t i0 = 3 * std::size_t(S.a[s]), i1 = 3 * std::size_t(S.a[s + 1]);
        const std::size_t i2 = 3 * std::size_t(S.a[s + 2]), i3 = 3 * std::size_t(S.a[s + 3]);
        const std::size_t j0 = 3 * std::size_t(S.b[s]), j1 = 3 * std::size_t(S.b[s + 1]);
        const std::size_t j2 = 3 * std::size_t(S.b[s + 2]), j3 = 3 * std::size_t(S.b[s + 3]);
        __m256d ux, uy, uz;
        diff4(x, i0, i1, i2, i3, j0, j1, j2, j3, ux, uy, uz);
        const __m256d len = _mm256_sqrt_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ux, ux), _mm256_mul_pd(uy, uy)), _mm256_mul_pd(uz, uz)));
        const __m256d inv = _mm256_div_pd(one, len);
        __m256d mag = _mm256_mul_pd(_mm256_loadu_pd(S.k + s), _mm256_sub_pd(len, _mm256_loadu_pd(S.rest + s)));
        if constexpr (Damping) {
            __m256d wx, wy, wz;
            diff4(v, i0, i1, i2, i3, j0, j1, j2, j3, wx, wy, wz);
            const __m256d rv = _mm256_mul_pd(
                _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(wx, ux), _mm256_mul_pd(wy, uy)), _mm256_mul_pd(wz, uz)),
                inv);
            const __m256d cr = _mm256_mul_pd(_mm256_loadu_pd(S.c + s), rv);
            mag = _mm256_add_pd(mag, cr);
            _mm256_storeu_pd(o.pw + (s - s0), _mm256_mul_pd(cr, rv));
        }
        const __m256d si = _mm256_mul_pd(mag, inv);
        const __m256d fx = _mm256_mul_pd(si, ux), fy = _mm256_mul_pd(si, uy);
        if (o.fxy) {
            const __m256d lo = _mm256_unpacklo_pd(fx, fy), hi = _mm256_unpackhi_pd(fx, fy);  // x0 y0 x2 y2 | x1 y1 x3 y3
            _mm256_storeu_pd(o.fxy + 2 * (s - s0), _mm256_permute2f128_pd(lo, hi, 0x20));
            _mm256_storeu_pd(o.fxy + 2 * (s - s0) + 4, _mm256_permute2f128_pd(lo, hi, 0x31));
        } else {
            _mm256_storeu_pd(o.fx + (s - s0), fx);
            _mm256_storeu_pd(o.fy + (s - s0), fy);
        }
        _mm256_storeu_pd(o.fz + (s - s0), _mm256_mul_pd(si, uz));
    }
    springs_scalar_tail<Damping>(S, x, v, s0, s, s1, o);
}

/// The row of 4 doubles at byte offset `off` of `base` (a particle's row index times 32: one
/// offset serves the loads, the stores and the comparisons of the scatter, so the loop computes no
/// second, element-scaled index).
__attribute__((target("avx2"))) inline __m256d load_row(const char* base, std::size_t off) {
    return _mm256_load_pd(reinterpret_cast<const double*>(base + off));
}
__attribute__((target("avx2"))) inline void store_row(char* base, std::size_t off, __m256d r) {
    _mm256_store_pd(reinterpret_cast<double*>(base + off), r);
}

/// p4 row b_l - p4 row a_l (byte offsets) for the 3 components of 4 springs l, from rows of 4
/// doubles per particle (x, y, z, 0): one 256-bit subtraction per spring (the same IEEE subtractions
/// as the scalar loop, plus one on the zero lane), then a 4 x 3 transpose into component vectors.
__attribute__((target("avx2"))) inline void diff4_rows(const char* p4, const std::size_t* a, const std::size_t* b,
                                                       __m256d& dx, __m256d& dy, __m256d& dz) {
    const __m256d d0 = _mm256_sub_pd(load_row(p4, b[0]), load_row(p4, a[0]));  // x0 y0 z0 0
    const __m256d d1 = _mm256_sub_pd(load_row(p4, b[1]), load_row(p4, a[1]));
    const __m256d d2 = _mm256_sub_pd(load_row(p4, b[2]), load_row(p4, a[2]));
    const __m256d d3 = _mm256_sub_pd(load_row(p4, b[3]), load_row(p4, a[3]));
    const __m256d t0 = _mm256_unpacklo_pd(d0, d1), t1 = _mm256_unpackhi_pd(d0, d1);  // x0 x1 z0 z1 | y0 y1 0 0
    const __m256d t2 = _mm256_unpacklo_pd(d2, d3), t3 = _mm256_unpackhi_pd(d2, d3);  // x2 x3 z2 z3 | y2 y3 0 0
    dx = _mm256_permute2f128_pd(t0, t2, 0x20);
    dy = _mm256_permute2f128_pd(t1, t3, 0x20);
    dz = _mm256_permute2f128_pd(t0, t2, 0x31);
}

/// Adds row r at row i (end a) and subtracts it at row j (end b) of the rows f4 (byte offsets);
/// `acc` holds the row at offset `cur` while consecutive springs share end a.
__attribute__((target("avx2"))) inline void add_row(char* __restrict f4, std::size_t i, std::size_t j, __m256d r,
                                                    std::size_t& cur, __m256d& acc) {
    if (i != cur) {
        store_row(f4, cur, acc);
        cur = i;
        acc = load_row(f4, i);
    }
    acc = _mm256_add_pd(acc, r);
    if (j == cur) acc = _mm256_sub_pd(acc, r);
    else store_row(f4, j, _mm256_sub_pd(load_row(f4, j), r));
}

/// The 4-lane spring arithmetic on rows x4, v4 (4 doubles per particle: x, y, z, 0), then each block
/// of 4 springs transposed into 4 rows (fx, fy, fz, 0) and added at once into the particle rows f4
/// in spring order: a particle's x, y and z travel in one register. While consecutive springs share
/// end a, that particle's row stays in a register (from the first spring's end a on, so the loop
/// has no "nothing held yet" case). With StorePw the dashpot power of spring k goes to pw_out[k]
/// instead of into the returned sum.
template <bool Damping, bool StorePw>
__attribute__((target("avx2"))) double rows_avx2_impl(const SpringArrays& S, std::size_t ns, const double* x4d,
                                                      const double* v4d, double* f4d, double* pw_out) {
    if (ns == 0) return 0.0;
    const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    const std::uint32_t* __restrict sa = S.a;
    const std::uint32_t* __restrict sb = S.b;
    const double* __restrict sk = S.k;
    const double* __restrict sc = S.c;
    const double* __restrict sr = S.rest;
    const char* x4 = reinterpret_cast<const char*>(x4d);
    const char* v4 = reinterpret_cast<const char*>(v4d);
    char* __restrict f4 = reinterpret_cast<char*>(f4d);
    constexpr int kRowShift = 5;  // 4 doubles = 32 bytes per row
    std::size_t cur = std::size_t(sa[0]) << kRowShift;
    __m256d acc = load_row(f4, cur);
    double power = 0;
    std::size_t s = 0;
    for (; s + 4 <= ns; s += 4) {
        const std::size_t a[4] = {std::size_t(sa[s]) << kRowShift, std::size_t(sa[s + 1]) << kRowShift,
                                  std::size_t(sa[s + 2]) << kRowShift, std::size_t(sa[s + 3]) << kRowShift};
        const std::size_t b[4] = {std::size_t(sb[s]) << kRowShift, std::size_t(sb[s + 1]) << kRowShift,
                                  std::size_t(sb[s + 2]) << kRowShift, std::size_t(sb[s + 3]) << kRowShift};
        __m256d ux, uy, uz;
        diff4_rows(x4, a, b, ux, uy, uz);
        const __m256d len = _mm256_sqrt_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ux, ux), _mm256_mul_pd(uy, uy)), _mm256_mul_pd(uz, uz)));
        const __m256d inv = _mm256_div_pd(one, len);
        __m256d mag = _mm256_mul_pd(_mm256_loadu_pd(sk + s), _mm256_sub_pd(len, _mm256_loadu_pd(sr + s)));
        if constexpr (Damping) {
            __m256d wx, wy, wz;
            diff4_rows(v4, a, b, wx, wy, wz);
            const __m256d rv = _mm256_mul_pd(
                _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(wx, ux), _mm256_mul_pd(wy, uy)), _mm256_mul_pd(wz, uz)),
                inv);
            const __m256d cr = _mm256_mul_pd(_mm256_loadu_pd(sc + s), rv);
            mag = _mm256_add_pd(mag, cr);
            if constexpr (StorePw) {
                _mm256_storeu_pd(pw_out + s, _mm256_mul_pd(cr, rv));
            } else {
                const __m256d p = _mm256_mul_pd(cr, rv);
                const __m128d lo = _mm256_castpd256_pd128(p), hi = _mm256_extractf128_pd(p, 1);
                power += _mm_cvtsd_f64(lo);
                power += _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo));
                power += _mm_cvtsd_f64(hi);
                power += _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi));
            }
        }
        const __m256d si = _mm256_mul_pd(mag, inv);
        const __m256d fx = _mm256_mul_pd(si, ux), fy = _mm256_mul_pd(si, uy), fz = _mm256_mul_pd(si, uz);
        const __m256d t0 = _mm256_unpacklo_pd(fx, fy), t1 = _mm256_unpackhi_pd(fx, fy);      // x0 y0 x2 y2 | x1 y1 x3 y3
        const __m256d t2 = _mm256_unpacklo_pd(fz, zero), t3 = _mm256_unpackhi_pd(fz, zero);  // z0 0 z2 0 | z1 0 z3 0
        add_row(f4, a[0], b[0], _mm256_permute2f128_pd(t0, t2, 0x20), cur, acc);
        add_row(f4, a[1], b[1], _mm256_permute2f128_pd(t1, t3, 0x20), cur, acc);
        add_row(f4, a[2], b[2], _mm256_permute2f128_pd(t0, t2, 0x31), cur, acc);
        add_row(f4, a[3], b[3], _mm256_permute2f128_pd(t1, t3, 0x31), cur, acc);
    }
    for (; s < ns; ++s) {  // the last 1 to 3 springs: the scalar reference, then the same scatter
        double F[3], pw = 0;
        spring_scalar<Damping>(S, s, x4d, v4d, 4 * std::size_t(sa[s]), 4 * std::size_t(sb[s]), F, pw);
        if constexpr (Damping && StorePw) pw_out[s] = pw;
        else if constexpr (Damping) power += pw;
        add_row(f4, std::size_t(sa[s]) << kRowShift, std::size_t(sb[s]) << kRowShift,
                _mm256_set_pd(0.0, F[2], F[1], F[0]), cur, acc);
    }
    store_row(f4, cur, acc);
    return power;
}

template <bool Damping>
__attribute__((target("avx2"))) double rows_avx2(const SpringArrays& S, std::size_t ns, const double* x4,
                                                 const double* v4, double* f4) {
    return rows_avx2_impl<Damping, false>(S, ns, x4, v4, f4, nullptr);
}

__attribute__((target("avx2"))) void rows_avx2_pw(const SpringArrays& S, std::size_t ns, const double* x4,
                                                  const double* v4, double* f4, double* pw) {
    rows_avx2_impl<true, true>(S, ns, x4, v4, f4, pw);
}

}  // namespace

RowsKernel avx2_rows_kernel(bool damping) { return damping ? &rows_avx2<true> : &rows_avx2<false>; }
RowsPwKernel avx2_rows_pw_kernel() { return &rows_avx2_pw; }

SpringKernel sse2_kernel(bool damping) { return damping ? &springs_sse2<true> : &springs_sse2<false>; }
SpringKernel avx2_kernel(bool damping) { return damping ? &springs_avx2<true> : &springs_avx2<false>; }
SpringKernel simd128_kernel(bool) { return nullptr; }
RowsKernel simd128_rows_kernel(bool) { return nullptr; }
RowsPwKernel simd128_rows_pw_kernel() { return nullptr; }
bool cpu_has_avx2() {
    static const bool has = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") != 0;
    }();
    return has;
}

}  // namespace hooke::detail

#endif
