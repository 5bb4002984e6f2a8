#pragma once
// Per-spring force kernels: the arithmetic of one spring, in SIMD lanes or scalar, written into
// per-spring output arrays; the caller scatters (or gathers) them into the particle forces in a
// fixed order. Every path performs exactly the operations of the scalar reference, in the same
// order, on IEEE-754 doubles (sqrt and division are exactly rounded in every lane, no FMA, no
// reciprocal estimates), so every path gives the same bits.
//   u = x_b - x_a,  L = sqrt((ux ux + uy uy) + uz uz),  inv = 1 / L,
//   mag = k (L - L0)                                  (undamped)
//   rv = (((w_x ux + w_y uy) + w_z uz)) inv, w = v_b - v_a;  mag = mag + c rv;  pw = (c rv) rv
//   F_a = (mag inv) u  (the force on end a; end b gets -F_a)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hooke::detail {

struct SpringArrays {
    const std::uint32_t* a;
    const std::uint32_t* b;
    const double* k;
    const double* c;
    const double* rest;
};

/// Outputs for springs [s0, s1): element s - s0 of each array. With fxy set (the blocked
/// single-thread evaluation), x and y go interleaved to fxy[2 (s - s0)], fxy[2 (s - s0) + 1] and fx,
/// fy are unused: the scatter then adds both with one 2-lane operation.
struct SpringOut {
    double* fx;
    double* fy;
    double* fz;
    double* pw;  ///< dashpot power (c rv) rv; written only by the damped kernels
    double* fxy = nullptr;
};

using SpringKernel = void (*)(const SpringArrays&, const double* x, const double* v, std::size_t s0, std::size_t s1,
                              const SpringOut& out);

/// The force on end a of spring s (F[0..2]) and its dashpot power (pw, damped only): the reference
/// operations on the ends' coordinates at offsets i (end a) and j (end b) of x and v, whatever
/// their layout (3-vectors or rows of 4).
template <bool Damping>
inline void spring_scalar(const SpringArrays& S, std::size_t s, const double* x, const double* v, std::size_t i,
                          std::size_t j, double* F, double& pw) {
    const double ux = x[j] - x[i], uy = x[j + 1] - x[i + 1], uz = x[j + 2] - x[i + 2];
    const double len = std::sqrt(ux * ux + uy * uy + uz * uz);
    const double inv = 1.0 / len;
    double mag = S.k[s] * (len - S.rest[s]);
    if constexpr (Damping) {
        const double rv = ((v[j] - v[i]) * ux + (v[j + 1] - v[i + 1]) * uy + (v[j + 2] - v[i + 2]) * uz) * inv;
        const double cr = S.c[s] * rv;
        mag += cr;
        pw = cr * rv;
    }
    (void)v, (void)pw;
    const double s_inv = mag * inv;
    F[0] = s_inv * ux;
    F[1] = s_inv * uy;
    F[2] = s_inv * uz;
}

/// The scalar reference (also the tail of the SIMD kernels).
template <bool Damping>
inline void springs_scalar(const SpringArrays& S, const double* x, const double* v, std::size_t s0, std::size_t s1,
                           const SpringOut& o) {
    for (std::size_t s = s0; s < s1; ++s) {
        double F[3], pw = 0;
        spring_scalar<Damping>(S, s, x, v, 3 * std::size_t(S.a[s]), 3 * std::size_t(S.b[s]), F, pw);
        if constexpr (Damping) o.pw[s - s0] = pw;
        if (o.fxy) {
            o.fxy[2 * (s - s0)] = F[0];
            o.fxy[2 * (s - s0) + 1] = F[1];
        } else {
            o.fx[s - s0] = F[0];
            o.fy[s - s0] = F[1];
        }
        o.fz[s - s0] = F[2];
    }
}

/// The scalar reference for the springs [s, s1) left over after a SIMD kernel's full lanes, written
/// at their place s - s0 in the outputs `o` of [s0, s1).
template <bool Damping>
inline void springs_scalar_tail(const SpringArrays& S, const double* x, const double* v, std::size_t s0, std::size_t s,
                                std::size_t s1, const SpringOut& o) {
    if (s >= s1) return;
    const std::size_t d = s - s0;
    const SpringOut tail{o.fx ? o.fx + d : nullptr, o.fy ? o.fy + d : nullptr, o.fz + d, o.pw ? o.pw + d : nullptr,
                         o.fxy ? o.fxy + 2 * d : nullptr};
    springs_scalar<Damping>(S, x, v, s, s1, tail);
}

/// Rows of 4 doubles per particle (x, y, z and a lane that is 0), 32-byte aligned: the layout the
/// rows kernels read positions and velocities in and write forces to. A buffer grows once per model
/// size and is reused.
class RowBuffer {
public:
    /// n rows, contents unspecified.
    double* get(std::size_t n) {
        if (rows_.size() < n) rows_.resize(n);
        return rows_.data()->c;
    }
    /// n zero rows.
    double* zeroed(std::size_t n) {
        double* r = get(n);
        for (std::size_t i = 0; i < 4 * n; ++i) r[i] = 0.0;
        return r;
    }
    /// The 3-vectors p[3 i .. 3 i + 2] of n particles as rows (p_x, p_y, p_z, 0).
    const double* copy(std::size_t n, const double* p) {
        double* r = get(n);
        copy_rows(r, p, 0, n);
        return r;
    }
    /// Particles [p0, p1) of the 3-vectors p into the rows r.
    static void copy_rows(double* r, const double* p, std::size_t p0, std::size_t p1) {
        for (std::size_t i = p0; i < p1; ++i) {
            r[4 * i] = p[3 * i];
            r[4 * i + 1] = p[3 * i + 1];
            r[4 * i + 2] = p[3 * i + 2];
            r[4 * i + 3] = 0.0;
        }
    }

private:
    struct alignas(32) Row {
        double c[4];
    };
    std::vector<Row> rows_;
};

/// A kernel fused with its scatter: springs [0, ns) computed in lanes from the position rows x4
/// and (damped) velocity rows v4 (RowBuffer::copy), and added at once, in spring order, into rows
/// f4 (zeroed by the caller), the reference's additions per component. Returns the dashpot power
/// (summed in spring order).
using RowsKernel = double (*)(const SpringArrays&, std::size_t ns, const double* x4, const double* v4, double* f4);

/// The damped rows kernel that writes the dashpot power (c rv) rv of spring k to pw[k] instead of
/// summing it (the threaded evaluation sums the springs of all threads in spring order).
using RowsPwKernel = void (*)(const SpringArrays&, std::size_t ns, const double* x4, const double* v4, double* f4,
                              double* pw);

/// Kernels of the SIMD paths (nullptr where the path is not compiled in).
SpringKernel sse2_kernel(bool damping);
SpringKernel avx2_kernel(bool damping);
SpringKernel simd128_kernel(bool damping);
RowsKernel avx2_rows_kernel(bool damping);
RowsPwKernel avx2_rows_pw_kernel();
RowsKernel simd128_rows_kernel(bool damping);
RowsPwKernel simd128_rows_pw_kernel();
/// Whether this CPU executes AVX2 (checked once).
bool cpu_has_avx2();

}  // namespace hooke::detail
