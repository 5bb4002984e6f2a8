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
}  // namespace
SpringKernel simd128_kernel(bool damping) { return damping ? &springs_simd128<true> : &springs_simd128<false>; }
#else
SpringKernel simd128_kernel(bool) { return nullptr; }
#endif

SpringKernel sse2_kernel(bool) { return nullptr; }
SpringKernel avx2_kernel(bool) { return nullptr; }
RowsKernel avx2_rows_kernel(bool) { return nullptr; }
RowsPwKernel avx2_rows_pw_kernel() { return nullptr; }
bool cpu_has_avx2() { return false; }

}  // namespace hooke::detail

#endif
