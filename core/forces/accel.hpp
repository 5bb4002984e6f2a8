#pragma once
// The acceleration pipeline of the explicit integrators, in two parts that a step can fuse with
// its own vector updates:
//   accel_forces(plan, x, v, h, f): every force term into f (the free entries exactly eval_force's
//     bits; the pinned entries are scratch, so the scatter skips the pinned ends of springs);
//   accel_pass(model, f, op): a_i = f_i / m_p + g_i for each free entry i, handed to op(i, a_i),
//     which stores it and/or applies the integrator's update of element i in the same pass.
//   accel_factors(model, im3, g3): the pass's factors per element (1/m_p and g_c of entry
//     i = 3 p + c), for integrators that run the pass as one loop over contiguous arrays.
// A ForcePlan holds what eval_accel() otherwise decides on every call (kernel path, threads,
// dashpots): a step builds one and uses it for all its evaluations. eval_accel(model, ...) equals
// accel_forces + accel_pass storing a_i, bit for bit.
#include <cstddef>
#include <cstdint>

#include "forces/kernels.hpp"
#include "hooke/model.hpp"

namespace hooke::detail {

struct ForcePlan {
    const Model* model = nullptr;
    SpringKernel kernel = nullptr;  ///< the SIMD kernel; nullptr: the scalar reference loop
    RowsKernel rows = nullptr;      ///< the kernel fused with its scatter where the path has one (AVX2)
    unsigned threads = 1;
    int path = 0;
    bool damping = false;
};

/// The plan for `model` under the current compute settings (kernel path, threads).
ForcePlan force_plan(const Model& model);

/// Forces into f (3n entries): every free entry bit-identical to eval_force's without gravity.
/// Returns the dissipation power (eval_accel's return).
double accel_forces(const ForcePlan& plan, const double* x, const double* v, double h, double* f);

/// For each free entry i (particle p = i / 3, component c): op(i, f_i * (1/m_p) + g_c), or
/// op(i, f_i * (1/m_p)) without gravity: eval_accel's operations, in its order per element.
template <class Op>
inline void accel_pass(const Model& m, const double* f, Op&& op) {
    const double* im = m.inv_mass.data();
    const std::size_t nf = m.n_free;
    if (m.terms.gravity) {
        const double gx = m.gravity[0], gy = m.gravity[1], gz = m.gravity[2];
        for (std::size_t p = 0; p < nf; ++p) {
            const std::size_t i = 3 * p;
            op(i, f[i] * im[p] + gx);
            op(i + 1, f[i + 1] * im[p] + gy);
            op(i + 2, f[i + 2] * im[p] + gz);
        }
    } else {
        for (std::size_t p = 0; p < nf; ++p) {
            const std::size_t i = 3 * p;
            op(i, f[i] * im[p]);
            op(i + 1, f[i + 1] * im[p]);
            op(i + 2, f[i + 2] * im[p]);
        }
    }
}

/// im3[i] = 1/m_p and g3[i] = g_c for each free entry i = 3 p + c, so that a_i = f_i * im3[i] + g3[i]
/// (or f_i * im3[i] without gravity: adding +0 would turn a -0 into +0) is accel_pass's a_i.
inline void accel_factors(const Model& m, double* im3, double* g3) {
    for (std::size_t p = 0; p < m.n_free; ++p)
        for (std::size_t c = 0; c < 3; ++c) {
            im3[3 * p + c] = m.inv_mass[p];
            g3[3 * p + c] = m.gravity[c];
        }
}

}  // namespace hooke::detail
