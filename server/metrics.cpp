#include "metrics.hpp"

#include <cstdio>

namespace hooke::server {

namespace {
void metric(std::string& out, const char* name, const char* type, const char* help, double value) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", value);
    out += std::string("# HELP ") + name + " " + help + "\n# TYPE " + name + " " + type + "\n" + name + " " + buf + "\n";
}
}  // namespace

std::string Metrics::render(std::size_t classes) const {
    std::string out;
    metric(out, "hooke_sessions", "gauge", "Live simulation sessions (private and class).", static_cast<double>(sessions.load()));
    metric(out, "hooke_connections", "gauge", "Open WebSocket connections.", static_cast<double>(connections.load()));
    metric(out, "hooke_viewers", "gauge", "Students watching classes.", static_cast<double>(viewers.load()));
    metric(out, "hooke_classes", "gauge", "Classes alive.", static_cast<double>(classes));
    metric(out, "hooke_frames_sent_total", "counter", "Binary frames sent.", static_cast<double>(frames_sent.load()));
    metric(out, "hooke_frames_dropped_total", "counter", "Frames replaced by a newer one for a slow client.",
           static_cast<double>(frames_dropped.load()));
    metric(out, "hooke_ws_messages_total", "counter", "WebSocket text messages received.", static_cast<double>(ws_messages.load()));
    metric(out, "hooke_ws_errors_total", "counter", "Error events sent.", static_cast<double>(ws_errors.load()));
    metric(out, "hooke_http_requests_total", "counter", "HTTP requests served.", static_cast<double>(http_requests.load()));
    metric(out, "hooke_steps_total", "counter", "Simulation steps taken by sessions.", static_cast<double>(steps.load()));
    metric(out, "hooke_step_seconds_total", "counter", "Wall time spent stepping sessions.", static_cast<double>(step_ns.load()) * 1e-9);
    metric(out, "hooke_scenes_saved_total", "counter", "Scenes saved.", static_cast<double>(scenes_saved.load()));
    metric(out, "hooke_runs_total", "counter", "Headless runs served by POST /api/runs.", static_cast<double>(runs.load()));
    metric(out, "hooke_work_seconds_total", "counter", "Wall time of WebSocket messages run on worker threads.",
           static_cast<double>(work_ns.load()) * 1e-9);
    metric(out, "hooke_refused_total", "counter", "Requests and connections refused by a limit.",
           static_cast<double>(refused.load()));
    return out;
}

}  // namespace hooke::server
