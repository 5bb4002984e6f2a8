#pragma once
/// One line per event on stderr: "2026-12-13T01:02:03.456Z http GET /api/lessons 200 1234B 0.8ms".
/// Secrets (teacher tokens) are never passed here.
#include <string_view>

namespace hooke::server {

/// Write one log line (thread-safe; at most 100 lines per second, the excess counted and reported). `kind` is a short tag: http, ws, class, store, server.
void log_line(std::string_view kind, std::string_view text);
/// Silence logging (benchmarks with hundreds of clients).
void set_log_enabled(bool enabled);
/// Lower the calling thread's scheduling priority (nice 10), once: worker and run threads call it so
/// that on a small machine the network threads always get the CPU first.
void lower_thread_priority();

}  // namespace hooke::server
