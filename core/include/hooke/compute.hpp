#pragma once
/// How the force function runs on this machine: which per-spring kernel (scalar reference, SSE2,
/// AVX2, wasm SIMD128) and on how many threads. Every choice gives bit-identical forces, so these
/// are process-wide speed settings that never change a result (the state hashes are the judge).
///
/// The environment variable HOOKE_FORCE_PATH (scalar | sse2 | avx2 | simd128 | auto) sets the
/// initial path; HOOKE_THREADS (a count, or 0 / auto) the initial thread count; HOOKE_FUSED=0
/// starts with the unfused reference updates (set_fused_updates).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace hooke {

struct Model;

/// Paths this build and CPU can run, the reference "scalar" first, e.g. {"scalar", "sse2", "avx2"}.
std::vector<std::string> force_paths();
/// The best available path (what "auto" resolves to).
std::string best_force_path();
/// Select a path by name ("auto" = best). Returns false (and changes nothing) for an unknown or
/// unavailable name.
bool set_force_path(std::string_view name);
/// The path in use now.
std::string force_path();

/// Threads for models with at least parallel_threshold() springs: 0 = automatic (the hardware's
/// cores, at most 8), n >= 1 = n. Smaller models always run on the calling thread.
void set_threads(unsigned n);
unsigned threads_setting();
/// Spring count from which the force evaluation is split over threads (default 20,000).
void set_parallel_threshold(std::size_t springs);
std::size_t parallel_threshold();
/// Threads one force evaluation of `model` uses now (1 where threads are unavailable, e.g. wasm).
unsigned threads_for(const Model& model);
/// Whether this build can run threads at all (false in the single-threaded wasm build).
bool threads_available();

/// Fused updates (the default): the explicit integrators fold their stage updates into the pass
/// that turns forces into accelerations, and the SIMD paths' scatter skips pinned ends and keeps
/// the scene's hub particle in registers (forces/accel.hpp). Off: the reference sequence of
/// separate passes. Both give the same bits; the switch exists for the tests and benchmarks
/// that compare them.
void set_fused_updates(bool on);
bool fused_updates();

}  // namespace hooke
