#pragma once
/// hooke-server command-line options and limits (docs/server.md lists them with defaults).
#include <cstddef>
#include <string>
#include <vector>

namespace hooke::server {

struct Options {
    std::string host = "127.0.0.1";   ///< address both listeners bind
    int port = 8080;                  ///< HTTP port (0: any free port, printed at start)
    int ws_port = 8081;               ///< WebSocket port (0: any free port)
    std::string data_dir = "data";    ///< SQLite database folder (scenes.db)
    std::string web_root;             ///< static files (the web build); empty: found next to the binary, else none
    std::string lessons_dir;          ///< lessons/NN-name folders; empty: found next to the binary
    std::string public_ws_url;        ///< given to pages in /api/config (e.g. "/ws" behind nginx)
    std::vector<std::string> allow_origins;  ///< extra allowed Origins ("*": any)
    bool quiet = false;               ///< no per-request log lines (load benchmark)

    // limits
    std::size_t max_sessions = 64;            ///< concurrent private sessions + class sessions
    std::size_t max_viewers = 300;            ///< students per class
    std::size_t max_classes = 32;             ///< classes alive at once
    double class_hours = 12;                  ///< a class expires this long after creation [h]
    std::size_t max_particles = 20000;        ///< per scene
    std::size_t max_springs = 200000;         ///< per scene
    std::size_t max_message_bytes = 1 << 20;  ///< WebSocket message and HTTP body [bytes]
    double max_messages_per_s = 100;          ///< per WebSocket connection [1/s]
    double max_run_duration = 60;             ///< simulated time of one POST /api/runs [s]
    std::size_t max_run_steps = 2000000;      ///< steps of one POST /api/runs
    std::size_t max_run_rows = 100000;        ///< CSV rows of one POST /api/runs
    double max_frame_hz = 120;                ///< subscription rate cap [1/s]
    std::size_t max_steps_per_tick = 200000;  ///< catch-up cap per session per tick [steps]
    int http_threads = 4;                     ///< cpp-httplib worker threads
};

/// Parse argv. Throws std::invalid_argument with a one-line message naming the bad option.
/// Sets `help` when --help was given.
Options parse_options(int argc, char** argv, bool& help);
/// The --help text.
std::string usage();

}  // namespace hooke::server
