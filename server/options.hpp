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
    int http_threads = 8;                     ///< cpp-httplib worker threads

    // hardening (docs/server.md "Security")
    std::string teacher_key;                  ///< needed to create a class; empty: DATA_DIR/teacher-key
    std::vector<std::string> server_names;    ///< extra host names the server answers to (Host header)
    double class_idle_minutes = 30;           ///< a class nobody is connected to expires after this [min]
    double max_join_attempts_per_min = 30;    ///< class join/host attempts per address [1/min]
    std::size_t work_threads = 2;             ///< worker threads for WebSocket load/edit/advise/...
    std::size_t sim_threads = 0;              ///< threads stepping the sessions each tick; 0: the number of cores
    std::size_t max_inbox_bytes = 4 << 20;    ///< queued message bytes per session [bytes]
    std::size_t max_outbox_bytes = 16 << 20;  ///< queued event bytes per WebSocket connection [bytes]
    std::size_t max_connections_per_address = 64;  ///< open connections per client address, each port
    std::size_t max_concurrent_runs = 2;      ///< POST /api/runs computed at once
    std::size_t max_queued_runs = 4;          ///< POST /api/runs waiting; beyond: 429
    double max_run_work = 4e9;                ///< steps x (particles + springs) of one run
    double header_timeout_s = 10;             ///< HTTP request head (and WS handshake) deadline [s]
    double request_timeout_s = 30;            ///< whole HTTP request (head and body) deadline [s]

    // classes' records (server/handins.hpp)
    double retention_days = 7;                ///< hand-ins and activity logs kept after the class ends [days]
    std::size_t max_handins = 1000;           ///< hand-ins per class
    // reconnect and persistence (docs/server.md "Reconnect and persistence")
    double resume_minutes = 10;               ///< a closed private session waits this long for its resume token [min]
    std::size_t resume_max_sessions = 16;     ///< closed private sessions kept at once (oldest dropped)
    std::size_t resume_max_elements = 1000000;  ///< their particles + springs together (oldest dropped)
    double class_save_seconds = 5;            ///< a running class's state is saved this often (edits within 1 s) [s]
    std::size_t max_class_state_bytes = 16 << 20;  ///< largest saved class state (larger: not saved) [bytes]
};

/// Parse argv. Throws std::invalid_argument with a one-line message naming the bad option.
/// Sets `help` when --help was given.
Options parse_options(int argc, char** argv, bool& help);
/// The --help text.
std::string usage();

}  // namespace hooke::server
