#pragma once
// The threaded rows evaluation: the one-thread AVX2 rows kernel (forces/kernels.hpp) run by every
// thread over its own springs, bit-identical to one thread. Thread t owns the particles
// [p_t, p_{t+1}) (cut so that the threads have about as many incidences) and runs the rows kernel,
// in spring order, over every spring with an end it owns, into rows of its own: each owned
// particle's row receives the additions of the one-thread rows in their order, and goes to f. A
// spring between particles of two threads is computed by both (its row at the other end is
// scratch). The dashpot power of a spring is written by the owner of its end a; a power block
// (kPowerBlock springs) that one thread computes as one contiguous segment is summed by that
// thread, the others (at most one per cut, in a compiled lattice) by thread 0 once every thread is
// done, then the block sums in block order: the sum of the one-thread path.
// The plan (runs of springs per thread, ownership, buffers) is built once per spring topology
// (Model::incidence) and thread count; an evaluation allocates nothing and takes no lock.
#include <cstddef>

#include "forces/kernels.hpp"
#include "hooke/model.hpp"

namespace hooke::detail {

/// Springs per block of the dashpot power sum (forces.cpp): summed in spring order within a block
/// from +0, then the block sums in block order.
inline constexpr std::size_t kPowerBlock = 16384;

class WorkerPool;

/// Spring forces into f (3 n entries, all written) with `threads` threads of `pool`; returns the
/// dashpot power (summed as above; 0 undamped). The caller holds the pool (one evaluation at a
/// time: the plan and the rows are shared state).
double rows_parallel(WorkerPool& pool, const Model& m, unsigned threads, RowsKernel rows, RowsPwKernel rows_pw,
                     bool damping, const double* x, const double* v, double* f);

}  // namespace hooke::detail
