// WebAssembly SIMD128 spring kernel (2 f64 lanes; the browser build compiles with -msimd128).
// Lane arithmetic is the scalar reference's, operation for operation (see kernels.hpp).
#include "forces/kernels.hpp"

#if !(defined(__x86_64__) || defined(_M_X64))

#if defined(__wasm_simd128__)
#include <wasm_simd128.h>
#endif

namespace hooke::detail {

#if defined(__wasm_simd128__)
namespace {
template <bool Damping>
void springs_simd128(const SpringArrays& S, const double* x, const double* v, std::size_t s0, std::size_t s1,
                     const SpringOut& o) {
    std::size_t s = s0;
    const v128_t one = wasm_f64x2_splat(1.0);
    for (; s + 2 <= s1; s += 2) {
        const std::size_t i0 = 3 * std::size_t(S.a[s]), i1 = 3 * std::size_t(S.a[s + 1]);
        const std::size_t j0 = 3 * std::size_t(S.b[s]), j1 = 3 * std::size_t(S.b[s + 1]);
        const v128_t ux = wasm_f64x2_sub(wasm_f64x2_make(x[j0], x[j1]), wasm_f64x2_make(x[i0], x[i1]));
        const v128_t uy = wasm_f64x2_sub(wasm_f64x2_make(x[j0 + 1], x[j1 + 1]), wasm_f64x2_make(x[i0 + 1], x[i1 + 1]));
        const v128_t uz = wasm_f64x2_sub(wasm_f64x2_make(x[j0 + 2], x[j1 + 2]), wasm_f64x2_make(x[i0 + 2], x[i1 + 2]));
        const v128_t len = wasm_f64x2_sqrt(
            wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(ux, ux), wasm_f64x2_mul(uy, uy)), wasm_f64x2_mul(uz, uz)));
        const v128_t inv = wasm_f64x2_div(one, len);
        v128_t mag = wasm_f64x2_mul(wasm_v128_load(S.k + s), wasm_f64x2_sub(len, wasm_v128_load(S.rest + s)));
        if constexpr (Damping) {
            const v128_t wx = wasm_f64x2_sub(wasm_f64x2_make(v[j0], v[j1]), wasm_f64x2_make(v[i0], v[i1]));
            const v128_t wy = wasm_f64x2_sub(wasm_f64x2_make(v[j0 + 1], v[j1 + 1]), wasm_f64x2_make(v[i0 + 1], v[i1 + 1]));
            const v128_t wz = wasm_f64x2_sub(wasm_f64x2_make(v[j0 + 2], v[j1 + 2]), wasm_f64x2_make(v[i0 + 2], v[i1 + 2]));
            const v128_t rv = wasm_f64x2_mul(
                wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(wx, ux), wasm_f64x2_mul(wy, uy)), wasm_f64x2_mul(wz, uz)),
                inv);
            const v128_t cr = wasm_f64x2_mul(wasm_v128_load(S.c + s), rv);
            mag = wasm_f64x2_add(mag, cr);
            wasm_v128_store(o.pw + (s - s0), wasm_f64x2_mul(cr, rv));
        }
        const v128_t si = wasm_f64x2_mul(mag, inv);
        const v128_t fx = wasm_f64x2_mul(si, ux), fy = wasm_f64x2_mul(si, uy);
        if (o.fxy) {
            wasm_v128_store(o.fxy + 2 * (s - s0), wasm_i64x2_shuffle(fx, fy, 0, 2));
            wasm_v128_store(o.fxy + 2 * (s - s0) + 2, wasm_i64x2_shuffle(fx, fy, 1, 3));
        } else {
            wasm_v128_store(o.fx + (s - s0), fx);
            wasm_v128_store(o.fy + (s - s0), fy);
        }
        wasm_v128_store(o.fz + (s - s0), wasm_f64x2_mul(si, uz));
    }
    springs_scalar_tail<Damping>(S, x, v, s0, s, s1, o);
}

/// Adds the row (xy, z0) at row i (end a) and subtracts it at row j (end b) of the rows f4; the
/// accumulators hold the row `cur` (an offset into f4) while consecutive springs share end a.
inline void add_row(double* __restrict f4, std::size_t i, std::size_t j, v128_t xy, v128_t z0, std::size_t& cur,
                    v128_t& acc_xy, v128_t& acc_z0) {
    if (i != cur) {
        if (cur != std::size_t(-1)) {
            wasm_v128_store(f4 + cur, acc_xy);
            wasm_v128_store(f4 + cur + 2, acc_z0);
        }
        cur = i;
        acc_xy = wasm_v128_load(f4 + i);
        acc_z0 = wasm_v128_load(f4 + i + 2);
    }
    acc_xy = wasm_f64x2_add(acc_xy, xy);
    acc_z0 = wasm_f64x2_add(acc_z0, z0);
    if (j == cur) {
        acc_xy = wasm_f64x2_sub(acc_xy, xy);
        acc_z0 = wasm_f64x2_sub(acc_z0, z0);
    } else {
        wasm_v128_store(f4 + j, wasm_f64x2_sub(wasm_v128_load(f4 + j), xy));
        wasm_v128_store(f4 + j + 2, wasm_f64x2_sub(wasm_v128_load(f4 + j + 2), z0));
    }
}

/// p4[b_l] - p4[a_l] (row offsets) of 2 springs l: each end's (x, y) and (z, 0) in one 128-bit load,
/// then the lanes regrouped into component vectors by shuffles (no lane inserts).
inline void diff2_rows(const double* p4, std::size_t a0, std::size_t a1, std::size_t b0, std::size_t b1, v128_t& dx,
                       v128_t& dy, v128_t& dz) {
    const v128_t xy0 = wasm_f64x2_sub(wasm_v128_load(p4 + b0), wasm_v128_load(p4 + a0));
    const v128_t xy1 = wasm_f64x2_sub(wasm_v128_load(p4 + b1), wasm_v128_load(p4 + a1));
    const v128_t z0 = wasm_f64x2_sub(wasm_v128_load(p4 + b0 + 2), wasm_v128_load(p4 + a0 + 2));
    const v128_t z1 = wasm_f64x2_sub(wasm_v128_load(p4 + b1 + 2), wasm_v128_load(p4 + a1 + 2));
    dx = wasm_i64x2_shuffle(xy0, xy1, 0, 2);
    dy = wasm_i64x2_shuffle(xy0, xy1, 1, 3);
    dz = wasm_i64x2_shuffle(z0, z1, 0, 2);
}

/// The rows kernel of SIMD128 (kernels.hpp RowsKernel): 2 springs in lanes from the position and
/// velocity rows, then each spring's row added into f4 in spring order, as the AVX2 rows kernel does.
template <bool Damping, bool StorePw>
double rows_simd128_impl(const SpringArrays& S, std::size_t ns, const double* x4, const double* v4,
                         double* __restrict f4, double* pw_out) {
    const v128_t one = wasm_f64x2_splat(1.0), zero = wasm_f64x2_splat(0.0);
    const std::uint32_t* __restrict sa = S.a;
    const std::uint32_t* __restrict sb = S.b;
    const double* __restrict sk = S.k;
    const double* __restrict sc = S.c;
    const double* __restrict sr = S.rest;
    std::size_t cur = std::size_t(-1);
    v128_t acc_xy = zero, acc_z0 = zero;
    double power = 0;
    std::size_t s = 0;
    for (; s + 2 <= ns; s += 2) {
        const std::size_t a0 = 4 * std::size_t(sa[s]), a1 = 4 * std::size_t(sa[s + 1]);
        const std::size_t b0 = 4 * std::size_t(sb[s]), b1 = 4 * std::size_t(sb[s + 1]);
        v128_t ux, uy, uz;
        diff2_rows(x4, a0, a1, b0, b1, ux, uy, uz);
        const v128_t len = wasm_f64x2_sqrt(
            wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(ux, ux), wasm_f64x2_mul(uy, uy)), wasm_f64x2_mul(uz, uz)));
        const v128_t inv = wasm_f64x2_div(one, len);
        v128_t mag = wasm_f64x2_mul(wasm_v128_load(sk + s), wasm_f64x2_sub(len, wasm_v128_load(sr + s)));
        if constexpr (Damping) {
            v128_t wx, wy, wz;
            diff2_rows(v4, a0, a1, b0, b1, wx, wy, wz);
            const v128_t rv = wasm_f64x2_mul(
                wasm_f64x2_add(wasm_f64x2_add(wasm_f64x2_mul(wx, ux), wasm_f64x2_mul(wy, uy)), wasm_f64x2_mul(wz, uz)),
                inv);
            const v128_t cr = wasm_f64x2_mul(wasm_v128_load(sc + s), rv);
            mag = wasm_f64x2_add(mag, cr);
            const v128_t pw = wasm_f64x2_mul(cr, rv);
            if constexpr (StorePw) {
                wasm_v128_store(pw_out + s, pw);
            } else {
                power += wasm_f64x2_extract_lane(pw, 0);
                power += wasm_f64x2_extract_lane(pw, 1);
            }
        }
        const v128_t si = wasm_f64x2_mul(mag, inv);
        const v128_t fx = wasm_f64x2_mul(si, ux), fy = wasm_f64x2_mul(si, uy), fz = wasm_f64x2_mul(si, uz);
        add_row(f4, a0, b0, wasm_i64x2_shuffle(fx, fy, 0, 2), wasm_i64x2_shuffle(fz, zero, 0, 2), cur, acc_xy, acc_z0);
        add_row(f4, a1, b1, wasm_i64x2_shuffle(fx, fy, 1, 3), wasm_i64x2_shuffle(fz, zero, 1, 3), cur, acc_xy, acc_z0);
    }
    for (; s < ns; ++s) {  // the last spring: the scalar reference, then the same scatter
        const std::size_t i = 4 * std::size_t(sa[s]), j = 4 * std::size_t(sb[s]);
        double F[3], pw = 0;
        spring_scalar<Damping>(S, s, x4, v4, i, j, F, pw);
        if constexpr (Damping && StorePw) pw_out[s] = pw;
        else if constexpr (Damping) power += pw;
        add_row(f4, i, j, wasm_f64x2_make(F[0], F[1]), wasm_f64x2_make(F[2], 0.0), cur, acc_xy, acc_z0);
    }
    if (cur != std::size_t(-1)) {
        wasm_v128_store(f4 + cur, acc_xy);
        wasm_v128_store(f4 + cur + 2, acc_z0);
    }
    (void)v4, (void)pw_out, (void)sc;
    return power;
}

template <bool Damping>
double rows_simd128(const SpringArrays& S, std::size_t ns, const double* x4, const double* v4, double* f4) {
    return rows_simd128_impl<Damping, false>(S, ns, x4, v4, f4, nullptr);
}

void rows_simd128_pw(const SpringArrays& S, std::size_t ns, const double* x4, const double* v4, double* f4,
                     double* pw) {
    rows_simd128_impl<true, true>(S, ns, x4, v4, f4, pw);
}
}  // namespace
SpringKernel simd128_kernel(bool damping) { return damping ? &springs_simd128<true> : &springs_simd128<false>; }
RowsKernel simd128_rows_kernel(bool damping) { return damping ? &rows_simd128<true> : &rows_simd128<false>; }
RowsPwKernel simd128_rows_pw_kernel() { return &rows_simd128_pw; }
#else
SpringKernel simd128_kernel(bool) { return nullptr; }
RowsKernel simd128_rows_kernel(bool) { return nullptr; }
RowsPwKernel simd128_rows_pw_kernel() { return nullptr; }
#endif

SpringKernel sse2_kernel(bool) { return nullptr; }
SpringKernel avx2_kernel(bool) { return nullptr; }
RowsKernel avx2_rows_kernel(bool) { return nullptr; }
RowsPwKernel avx2_rows_pw_kernel() { return nullptr; }
bool cpu_has_avx2() { return false; }

}  // namespace hooke::detail

#endif
