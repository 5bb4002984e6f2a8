#pragma once
/// Shared pieces of the fixed-step explicit methods: the scratch layout and copying the pinned tail.
#include <algorithm>

#include "hooke/integrator.hpp"

namespace hooke::detail {

/// Pinned particles are not unknowns: stage buffers get their (constant) positions and zero
/// velocities once per step, and the integrator loops only over the first 3 n_free entries.
inline void copy_pinned(const Model& m, const State& s, double* xs, double* vs) {
    const std::size_t f = 3 * m.n_free, n = 3 * m.n;
    std::copy(s.x.begin() + long(f), s.x.begin() + long(n), xs + f);
    std::fill(vs + f, vs + n, 0.0);
}

}  // namespace hooke::detail
