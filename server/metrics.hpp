#pragma once
/// Counters and gauges for GET /metrics (Prometheus text exposition format 0.0.4).
#include <atomic>
#include <cstdint>
#include <string>

namespace hooke::server {

struct Metrics {
    std::atomic<std::int64_t> sessions{0};          ///< live simulation sessions (private + class)
    std::atomic<std::int64_t> connections{0};       ///< open WebSocket connections
    std::atomic<std::int64_t> viewers{0};           ///< students connected to classes
    std::atomic<std::uint64_t> frames_sent{0};      ///< binary frames written
    std::atomic<std::uint64_t> frames_dropped{0};   ///< frames replaced by a newer one (slow client)
    std::atomic<std::uint64_t> ws_messages{0};      ///< text messages received
    std::atomic<std::uint64_t> ws_errors{0};        ///< error events sent
    std::atomic<std::uint64_t> http_requests{0};
    std::atomic<std::uint64_t> steps{0};            ///< simulation steps taken by sessions
    std::atomic<std::uint64_t> step_ns{0};          ///< wall time spent stepping [ns]
    std::atomic<std::uint64_t> scenes_saved{0};
    std::atomic<std::uint64_t> runs{0};             ///< POST /api/runs served
    std::atomic<std::uint64_t> work_ns{0};          ///< wall time of WebSocket messages on workers [ns]
    std::atomic<std::uint64_t> refused{0};          ///< requests and connections refused by a limit

    /// The Prometheus text; `classes` is read from the registry by the caller.
    std::string render(std::size_t classes) const;
};

}  // namespace hooke::server
