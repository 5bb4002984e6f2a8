#include "options.hpp"

#include <cmath>
#include <stdexcept>
#include <string_view>

namespace hooke::server {

namespace {
double to_number(std::string_view opt, const std::string& v, double lo, double hi) {
    std::size_t used = 0;
    double x = 0;
    try {
        x = std::stod(v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != v.size() || v.empty() || !std::isfinite(x) || x < lo || x > hi)
        throw std::invalid_argument(std::string(opt) + ": expected a number in [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "], got \"" + v + "\"");
    return x;
}
std::size_t to_count(std::string_view opt, const std::string& v, double hi) {
    const double x = to_number(opt, v, 0, hi);
    if (x != std::floor(x)) throw std::invalid_argument(std::string(opt) + ": expected an integer, got \"" + v + "\"");
    return static_cast<std::size_t>(x);
}
}  // namespace

std::string usage() {
    return "usage: hooke-server [options]\n"
           "  --host ADDR              bind address (default 127.0.0.1; 0.0.0.0 for a class on the LAN)\n"
           "  --port N                 HTTP port (default 8080; 0 = any free port)\n"
           "  --ws-port N              WebSocket port (default 8081; 0 = any free port)\n"
           "  --data-dir DIR           SQLite folder for saved scenes (default ./data)\n"
           "  --web-root DIR           static files of the web build (default: BIN/../share/hooke/site,\n"
           "                           BIN being this binary's folder, else the build tree's\n"
           "                           build-wasm/site, else none: the API only)\n"
           "  --lessons-dir DIR        lessons folder (default: BIN/../share/hooke/lessons, else the\n"
           "                           build tree's lessons/)\n"
           "  --public-ws-url URL      WebSocket URL given to pages (e.g. /ws behind a reverse proxy)\n"
           "  --allow-origin ORIGIN    extra allowed Origin, repeatable ('*' allows any)\n"
           "  --quiet                  no per-request log lines\n"
           "limits:\n"
           "  --max-sessions N (64)  --max-viewers N (300)  --max-classes N (32)  --class-hours H (12)\n"
           "  --max-particles N (20000)  --max-springs N (200000)  --max-message-bytes N (1048576)\n"
           "  --max-messages-per-s R (100)  --max-run-duration S (60)  --max-run-steps N (2000000)\n"
           "  --max-run-rows N (100000)  --max-frame-hz F (120)  --max-steps-per-tick N (200000)\n"
           "  --http-threads N (8)\n"
           "security (docs/server.md \"Security\"):\n"
           "  --teacher-key KEY        key needed to create a class (default: generated into DATA_DIR/teacher-key)\n"
           "  --server-name NAME       extra host name clients may use (Host header), repeatable\n"
           "  --class-idle-minutes M (30)  --max-join-attempts-per-min N (30)  --work-threads N (2)\n"
           "  --max-inbox-bytes N (4194304)  --max-outbox-bytes N (16777216)\n"
           "  --max-connections-per-address N (64)  --max-concurrent-runs N (2)  --max-queued-runs N (4)  --max-run-work W (4e9)\n"
           "  --header-timeout S (10)  --request-timeout S (30)\n";
}

Options parse_options(int argc, char** argv, bool& help) {
    Options o;
    help = false;
    for (int i = 1; i < argc; ++i) {
        const std::string opt = argv[i];
        if (opt == "--help" || opt == "-h") {
            help = true;
            continue;
        }
        if (opt == "--quiet") {
            o.quiet = true;
            continue;
        }
        if (opt.rfind("--", 0) != 0) throw std::invalid_argument("unexpected argument \"" + opt + "\"");
        if (i + 1 >= argc) throw std::invalid_argument(opt + ": missing value");
        const std::string v = argv[++i];
        if (opt == "--host") o.host = v;
        else if (opt == "--port") o.port = static_cast<int>(to_count(opt, v, 65535));
        else if (opt == "--ws-port") o.ws_port = static_cast<int>(to_count(opt, v, 65535));
        else if (opt == "--data-dir") o.data_dir = v;
        else if (opt == "--web-root") o.web_root = v;
        else if (opt == "--lessons-dir") o.lessons_dir = v;
        else if (opt == "--public-ws-url") o.public_ws_url = v;
        else if (opt == "--allow-origin") o.allow_origins.push_back(v);
        else if (opt == "--max-sessions") o.max_sessions = to_count(opt, v, 1e6);
        else if (opt == "--max-viewers") o.max_viewers = to_count(opt, v, 1e6);
        else if (opt == "--max-classes") o.max_classes = to_count(opt, v, 1e6);
        else if (opt == "--class-hours") o.class_hours = to_number(opt, v, 0.001, 1e4);
        else if (opt == "--max-particles") o.max_particles = to_count(opt, v, 1e8);
        else if (opt == "--max-springs") o.max_springs = to_count(opt, v, 1e9);
        else if (opt == "--max-message-bytes") o.max_message_bytes = to_count(opt, v, 1 << 30);
        else if (opt == "--max-messages-per-s") o.max_messages_per_s = to_number(opt, v, 0.1, 1e6);
        else if (opt == "--max-run-duration") o.max_run_duration = to_number(opt, v, 0, 1e7);
        else if (opt == "--max-run-steps") o.max_run_steps = to_count(opt, v, 1e12);
        else if (opt == "--max-run-rows") o.max_run_rows = to_count(opt, v, 1e9);
        else if (opt == "--max-frame-hz") o.max_frame_hz = to_number(opt, v, 1, 1000);
        else if (opt == "--max-steps-per-tick") o.max_steps_per_tick = to_count(opt, v, 1e9);
        else if (opt == "--http-threads") o.http_threads = static_cast<int>(to_count(opt, v, 256));
        else if (opt == "--teacher-key") o.teacher_key = v;
        else if (opt == "--server-name") o.server_names.push_back(v);
        else if (opt == "--class-idle-minutes") o.class_idle_minutes = to_number(opt, v, 0.001, 1e6);
        else if (opt == "--max-join-attempts-per-min") o.max_join_attempts_per_min = to_number(opt, v, 1, 1e6);
        else if (opt == "--work-threads") o.work_threads = to_count(opt, v, 64);
        else if (opt == "--max-inbox-bytes") o.max_inbox_bytes = to_count(opt, v, 1 << 30);
        else if (opt == "--max-outbox-bytes") o.max_outbox_bytes = to_count(opt, v, 1 << 30);
        else if (opt == "--max-connections-per-address") o.max_connections_per_address = to_count(opt, v, 1e6);
        else if (opt == "--max-concurrent-runs") o.max_concurrent_runs = to_count(opt, v, 256);
        else if (opt == "--max-queued-runs") o.max_queued_runs = to_count(opt, v, 1e4);
        else if (opt == "--max-run-work") o.max_run_work = to_number(opt, v, 1, 1e15);
        else if (opt == "--header-timeout") o.header_timeout_s = to_number(opt, v, 0.1, 3600);
        else if (opt == "--request-timeout") o.request_timeout_s = to_number(opt, v, 0.1, 3600);
        else throw std::invalid_argument("unknown option \"" + opt + "\" (see --help)");
    }
    if (o.max_sessions == 0) throw std::invalid_argument("--max-sessions: must be at least 1");
    if (o.http_threads == 0) throw std::invalid_argument("--http-threads: must be at least 1");
    if (o.work_threads == 0) throw std::invalid_argument("--work-threads: must be at least 1");
    if (o.max_concurrent_runs == 0) throw std::invalid_argument("--max-concurrent-runs: must be at least 1");
    if (o.max_connections_per_address == 0)
        throw std::invalid_argument("--max-connections-per-address: must be at least 1");
    if (!o.teacher_key.empty() && o.teacher_key.size() < 8)
        throw std::invalid_argument("--teacher-key: must be at least 8 characters");
    return o;
}

}  // namespace hooke::server
