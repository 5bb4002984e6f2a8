#pragma once
// Timing helpers of the benchmarks: the machine is shared, so a figure is the fastest batch of
// calls seen in a time slice (most batches are interrupted by other processes; the fastest one ran
// undisturbed), printed beside the load average.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <fstream>
#include <functional>
#include <string>

namespace hooke::bench {

inline double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Seconds per call of fn: the fastest batch of calls (each batch about `batch_s` seconds, or one
/// call) seen during `slice` seconds, and at least `min_calls` calls' time (large models: enough
/// calls for one to run undisturbed).
inline double time_per_call(const std::function<void()>& fn, double slice, double batch_s, double min_calls) {
    fn();
    double t0 = now_s();
    fn();
    const double one = std::max(1e-9, now_s() - t0);
    const std::size_t batch = std::max<std::size_t>(1, std::size_t(batch_s / one));
    double best = 1e30;
    const double start = now_s();
    slice = std::max(slice, min_calls * one);
    do {
        t0 = now_s();
        for (std::size_t i = 0; i < batch; ++i) fn();
        best = std::min(best, (now_s() - t0) / double(batch));
    } while (now_s() - start < slice);
    return best;
}

/// The 1, 5 and 15 minute load averages, or "unknown".
inline std::string loadavg() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a.empty() ? "unknown" : a + " " + b + " " + c;
}

}  // namespace hooke::bench
