#pragma once
// One Gauss-Seidel sweep of XPBD's distance constraints over a group of springs that share no
// particle (a colour of integrators/xpbd.cpp's ordering), per spring, in sweep order q:
//   u = x_b - x_a, len = |u|, n = u / len (as u * (1 / len)), C = len - L0,
//   rate = n . ((x_b - xp_b) - (x_a - xp_a)) where gamma != 0, else 0,
//   dl = (-C - a~ lambda - gamma rate) / denom;  lambda += dl;
//   x_a -= (w_a dl) n;  x_b += (w_b dl) n;  worst = max(worst, |dl| (w_a + w_b)),
// skipping a spring whose ends are both pinned (w_a + w_b = 0) or whose ends coincide (len = 0).
// The lane paths (AVX2, 4 springs; SIMD128, 2 springs) perform the same IEEE operations per
// spring. Springs of one group touch disjoint particles, so the order of their updates within the
// group does not matter: every path gives the scalar sweep's bits.
#include <cstddef>
#include <cstdint>

namespace hooke::detail {

/// Per spring, in sweep order q (the arrays are xpbd's own, permuted from the spring list).
struct XpbdSprings {
    const std::uint32_t* a;  ///< end a (particle index), (ns)
    const std::uint32_t* b;  ///< end b, (ns)
    const double* wa;        ///< 1 / m of end a [1/kg] (0 when pinned), (ns)
    const double* wb;        ///< 1 / m of end b [1/kg], (ns)
    const double* rest;      ///< rest length L0 [m], (ns)
    const double* alpha;     ///< a~ = 1 / (k h_s^2) [1/kg], (ns)
    const double* gamma;     ///< a~ c h_s, (ns)
    const double* denom;     ///< (1 + gamma)(w_a + w_b) + a~ [1/kg], (ns)
    double* lambda;          ///< the substep's multipliers [kg m], (ns)
};

/// Sweeps springs [q0, q1) (one group): updates x (3 n, positions [m]) and lambda, reads x_prev
/// (3 n, the substep's start); returns max(worst, |dl| w) over the springs updated.
using XpbdSweep = double (*)(const XpbdSprings& S, std::size_t q0, std::size_t q1, double* x, const double* x_prev,
                             double worst);

/// The scalar reference sweep.
double xpbd_sweep_scalar(const XpbdSprings& S, std::size_t q0, std::size_t q1, double* x, const double* x_prev,
                         double worst);

/// removed + the dashpots' energy over a substep, added spring by spring in spring order:
/// removed += ((h_s c) rate) rate with rate = (u . (v_b - v_a)) / |u|, u = x_b - x_a, skipping
/// springs with c = 0 or |u| = 0. The lane paths compute the terms in lanes and add them in order.
using XpbdDampingWork = double (*)(const std::uint32_t* a, const std::uint32_t* b, const double* c, std::size_t ns,
                                   const double* x, const double* v, double hs, double removed);

/// The damping work of the force path in use (as xpbd_sweep_for_path).
XpbdDampingWork xpbd_damping_work_for_path();

/// The sweep of the force path in use (compute.hpp set_force_path): AVX2 or SIMD128 where that is
/// the path, else the scalar reference (SSE2 has no sweep of its own).
XpbdSweep xpbd_sweep_for_path();

}  // namespace hooke::detail
