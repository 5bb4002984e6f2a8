#include "options.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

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
           "  --header-timeout S (10)  --request-timeout S (30)\n"
           "classes:\n"
           "  --retention-days D (7)   hand-ins and activity logs are deleted this long after their class ends\n"
           "  --max-handins N (1000)   hand-ins per class\n"
           "  --sim-threads N (cores)  threads that step the sessions each clock tick\n"
           "reconnect and persistence (docs/server.md \"Reconnect and persistence\"):\n"
           "  --resume-minutes M (10)  --resume-max-sessions N (16)  --resume-max-elements N (1000000)\n"
           "  --class-save-seconds S (5)  --max-class-state-bytes N (16777216)\n";
}

Options parse_options(int argc, char** argv, bool& help) {
    Options o;
    help = false;
    CLI::App app;
    app.set_help_flag();
    app.allow_extras();  // unknown options and stray arguments are named below
    app.add_flag("-h,--help", help);
    app.add_flag("--quiet", o.quiet);
    // Each value option is read as text and converted here, so that its error names the option
    // and the accepted range. Repeatable: --allow-origin, --server-name.
    std::vector<std::pair<std::string, std::function<void(const std::string&)>>> values = {
        {"--host", [&](const std::string& v) { o.host = v; }},
        {"--port", [&](const std::string& v) { o.port = static_cast<int>(to_count("--port", v, 65535)); }},
        {"--ws-port", [&](const std::string& v) { o.ws_port = static_cast<int>(to_count("--ws-port", v, 65535)); }},
        {"--data-dir", [&](const std::string& v) { o.data_dir = v; }},
        {"--web-root", [&](const std::string& v) { o.web_root = v; }},
        {"--lessons-dir", [&](const std::string& v) { o.lessons_dir = v; }},
        {"--public-ws-url", [&](const std::string& v) { o.public_ws_url = v; }},
        {"--max-sessions", [&](const std::string& v) { o.max_sessions = to_count("--max-sessions", v, 1e6); }},
        {"--max-viewers", [&](const std::string& v) { o.max_viewers = to_count("--max-viewers", v, 1e6); }},
        {"--max-classes", [&](const std::string& v) { o.max_classes = to_count("--max-classes", v, 1e6); }},
        {"--class-hours", [&](const std::string& v) { o.class_hours = to_number("--class-hours", v, 0.001, 1e4); }},
        {"--max-particles", [&](const std::string& v) { o.max_particles = to_count("--max-particles", v, 1e8); }},
        {"--max-springs", [&](const std::string& v) { o.max_springs = to_count("--max-springs", v, 1e9); }},
        {"--max-message-bytes", [&](const std::string& v) { o.max_message_bytes = to_count("--max-message-bytes", v, 1 << 30); }},
        {"--max-messages-per-s", [&](const std::string& v) { o.max_messages_per_s = to_number("--max-messages-per-s", v, 0.1, 1e6); }},
        {"--max-run-duration", [&](const std::string& v) { o.max_run_duration = to_number("--max-run-duration", v, 0, 1e7); }},
        {"--max-run-steps", [&](const std::string& v) { o.max_run_steps = to_count("--max-run-steps", v, 1e12); }},
        {"--max-run-rows", [&](const std::string& v) { o.max_run_rows = to_count("--max-run-rows", v, 1e9); }},
        {"--max-frame-hz", [&](const std::string& v) { o.max_frame_hz = to_number("--max-frame-hz", v, 1, 1000); }},
        {"--max-steps-per-tick", [&](const std::string& v) { o.max_steps_per_tick = to_count("--max-steps-per-tick", v, 1e9); }},
        {"--http-threads", [&](const std::string& v) { o.http_threads = static_cast<int>(to_count("--http-threads", v, 256)); }},
        {"--teacher-key", [&](const std::string& v) { o.teacher_key = v; }},
        {"--class-idle-minutes", [&](const std::string& v) { o.class_idle_minutes = to_number("--class-idle-minutes", v, 0.001, 1e6); }},
        {"--max-join-attempts-per-min", [&](const std::string& v) { o.max_join_attempts_per_min = to_number("--max-join-attempts-per-min", v, 1, 1e6); }},
        {"--work-threads", [&](const std::string& v) { o.work_threads = to_count("--work-threads", v, 64); }},
        {"--max-inbox-bytes", [&](const std::string& v) { o.max_inbox_bytes = to_count("--max-inbox-bytes", v, 1 << 30); }},
        {"--max-outbox-bytes", [&](const std::string& v) { o.max_outbox_bytes = to_count("--max-outbox-bytes", v, 1 << 30); }},
        {"--max-connections-per-address", [&](const std::string& v) { o.max_connections_per_address = to_count("--max-connections-per-address", v, 1e6); }},
        {"--max-concurrent-runs", [&](const std::string& v) { o.max_concurrent_runs = to_count("--max-concurrent-runs", v, 256); }},
        {"--max-queued-runs", [&](const std::string& v) { o.max_queued_runs = to_count("--max-queued-runs", v, 1e4); }},
        {"--max-run-work", [&](const std::string& v) { o.max_run_work = to_number("--max-run-work", v, 1, 1e15); }},
        {"--header-timeout", [&](const std::string& v) { o.header_timeout_s = to_number("--header-timeout", v, 0.1, 3600); }},
        {"--request-timeout", [&](const std::string& v) { o.request_timeout_s = to_number("--request-timeout", v, 0.1, 3600); }},
        {"--retention-days", [&](const std::string& v) { o.retention_days = to_number("--retention-days", v, 0, 3650); }},
        {"--max-handins", [&](const std::string& v) { o.max_handins = to_count("--max-handins", v, 1e6); }},
        {"--sim-threads", [&](const std::string& v) { o.sim_threads = to_count("--sim-threads", v, 256); }},
        {"--resume-minutes", [&](const std::string& v) { o.resume_minutes = to_number("--resume-minutes", v, 0, 1440); }},
        {"--resume-max-sessions", [&](const std::string& v) { o.resume_max_sessions = to_count("--resume-max-sessions", v, 1e5); }},
        {"--resume-max-elements", [&](const std::string& v) { o.resume_max_elements = to_count("--resume-max-elements", v, 1e10); }},
        {"--class-save-seconds", [&](const std::string& v) { o.class_save_seconds = to_number("--class-save-seconds", v, 0.1, 3600); }},
        {"--max-class-state-bytes", [&](const std::string& v) { o.max_class_state_bytes = to_count("--max-class-state-bytes", v, 1 << 30); }},
    };
    std::vector<std::string> text(values.size());
    std::vector<CLI::Option*> given(values.size());
    // A value given twice: the last one counts (scripts/run.sh puts the caller's options last).
    for (std::size_t i = 0; i < values.size(); ++i)
        given[i] = app.add_option(values[i].first, text[i])->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    app.add_option("--allow-origin", o.allow_origins)->expected(1)->take_all();
    app.add_option("--server-name", o.server_names)->expected(1)->take_all();
    std::vector<std::string> args(argv + 1, argv + argc);
    std::reverse(args.begin(), args.end());  // CLI11 takes its arguments from the back
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        const std::string what = e.what();  // e.g. "--port: 1 required TEXT missing"
        const std::string opt = what.substr(0, what.find(':'));
        if (what.find("missing") != std::string::npos) throw std::invalid_argument(opt + ": missing value");
        throw std::invalid_argument(what);
    }
    for (const std::string& extra : app.remaining()) {
        if (extra.rfind("--", 0) == 0 || extra.rfind("-", 0) == 0)
            throw std::invalid_argument("unknown option \"" + extra.substr(0, extra.find('=')) + "\" (see --help)");
        throw std::invalid_argument("unexpected argument \"" + extra + "\"");
    }
    for (std::size_t i = 0; i < values.size(); ++i)
        if (given[i]->count() > 0) values[i].second(text[i]);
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
