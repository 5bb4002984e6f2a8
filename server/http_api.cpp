// HTTP routes: /api/config, /healthz, /metrics, lessons, scene validation and storage, headless
// runs, classes, and the static web root. Requests arrive complete from the HttpFront (which owns
// the public port, timeouts and framing checks); here: Origin/Host checks on POST, JSON bodies
// through parse_json_guarded, runs behind a bounded gate, JSON errors for every failure.
#include "http_api.hpp"

#include <optional>

#include <httplib.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hooke/json_guard.hpp"
#include "hooke/simulation.hpp"
#include "http_front.hpp"
#include "log.hpp"
#include "hooke/run_csv.hpp"
#include "origin.hpp"
#include "secure_random.hpp"
#include "static_files.hpp"

namespace hooke::server {

using nlohmann::json;

namespace {
void send_json(httplib::Response& res, int status, const json& body) {
    res.status = status;
    // Client text echoed in a message may be invalid UTF-8: replaced, never an exception.
    res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}
void send_error(httplib::Response& res, int status, const std::string& code, const std::string& message,
                const std::string& pointer = "") {
    send_json(res, status, {{"error", {{"code", code}, {"message", message}, {"pointer", pointer}}}});
}
/// validate_scene, plus a guard: a JSON number too large for a double must be an error, not a crash.
std::vector<Issue> checked_validate(const std::string& text, const Limits& limits) {
    try {
        return validate_scene(text, limits);
    } catch (const std::exception& e) {
        return {Issue{"", e.what()}};
    }
}
/// The client's address: the front passes it in X-Hooke-Peer (httplib only sees the loopback).
std::string peer_of(const httplib::Request& req) {
    const std::string p = req.get_header_value(peer_header);
    return p.empty() ? req.remote_addr : p;
}
bool valid_utf8(const std::string& s) {
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
        if (n == 0 || i + n > s.size()) return false;
        std::uint32_t cp = n == 1 ? c : n == 2 ? (c & 0x1Fu) : n == 3 ? (c & 0x0Fu) : (c & 0x07u);
        for (std::size_t k = 1; k < n; ++k) {
            const unsigned char d = static_cast<unsigned char>(s[i + k]);
            if ((d >> 6) != 0x2) return false;
            cp = (cp << 6) | (d & 0x3Fu);
        }
        if ((n == 2 && cp < 0x80) || (n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
            (cp >= 0xD800 && cp <= 0xDFFF))
            return false;
        i += n;
    }
    return true;
}
const char* status_code_name(int status) {
    switch (status) {
        case 400: return "bad_request";
        case 401: return "unauthorized";
        case 403: return "forbidden";
        case 404: return "not_found";
        case 405: return "method_not_allowed";
        case 408: return "timeout";
        case 413: return "too_large";
        case 414: return "too_large";
        case 415: return "unsupported";
        case 416: return "range";
        case 429: return "limit";
        default: return status >= 500 ? "internal" : "error";
    }
}
/// A body too deep or too large gets its own code (400/413), before any scene reading.
bool refuse_over_limits(const std::string& body, httplib::Response& res) {
    try {
        parse_json_guarded(body, json_no_size_limit);
    } catch (const JsonInputError& e) {
        if (e.code == "bad_json") return false;  // reported by the scene reader with its pointer
        send_error(res, 400, e.code, e.what());
        return true;
    }
    return false;
}
Limits scene_limits(const Options& o) {
    Limits l;
    l.max_particles = o.max_particles;
    l.max_springs = o.max_springs;
    return l;
}

/// The teacher token of a request whose JSON body is {"token": ...}; none after answering 400 (bad
/// JSON, or no token), so the caller just returns.
std::optional<std::string> teacher_token(const httplib::Request& req, httplib::Response& res) {
    json body;
    try {
        body = parse_json_guarded(req.body, 4096);
    } catch (const JsonInputError& e) {
        send_error(res, 400, e.code, e.what());
        return std::nullopt;
    }
    if (!body.is_object() || !body.contains("token") || !body["token"].is_string()) {
        send_error(res, 400, "invalid", "/token: required, the teacher token of the class", "/token");
        return std::nullopt;
    }
    return body["token"].get<std::string>();
}
}  // namespace

/// At most `active` runs computed at once and `waiting` more queued; the rest are refused (429).
class RunGate {
public:
    RunGate(std::size_t active, std::size_t waiting) : max_active_(active), max_waiting_(waiting) {}
    bool enter() {
        std::unique_lock<std::mutex> lock(mutex_);
        if (active_ < max_active_) {
            ++active_;
            return true;
        }
        if (waiting_ >= max_waiting_) return false;
        ++waiting_;
        cv_.wait(lock, [this] { return active_ < max_active_; });
        --waiting_;
        ++active_;
        return true;
    }
    void leave() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            --active_;
        }
        cv_.notify_one();
    }

private:
    std::mutex mutex_;
    std::condition_variable cv_;
    std::size_t active_ = 0, waiting_ = 0;
    const std::size_t max_active_, max_waiting_;
};

HttpApi::HttpApi(const Options& options, LessonLibrary& lessons, SceneStore& store, ClassRegistry& classes,
                 Metrics& metrics)
    : opt_(options), lessons_(lessons), store_(store), classes_(classes), metrics_(metrics),
      http_(std::make_unique<httplib::Server>()),
      runs_(std::make_unique<RunGate>(opt_.max_concurrent_runs, opt_.max_queued_runs)) {
    const int threads = opt_.http_threads;
    http_->new_task_queue = [threads] { return new httplib::ThreadPool(static_cast<size_t>(threads)); };
    http_->set_payload_max_length(opt_.max_message_bytes);
    http_->set_read_timeout(10, 0);
    http_->set_write_timeout(10, 0);
    http_->set_keep_alive_max_count(1);  // the front opens one upstream connection per request
    http_->set_logger([this](const httplib::Request& req, const httplib::Response& res) {
        ++metrics_.http_requests;
        if (!opt_.quiet)
            log_line("http", peer_of(req) + " " + req.method + " " + req.path + " " + std::to_string(res.status) +
                                 " " + std::to_string(res.body.size()) + "B");
    });
    // Every error has a JSON body, and no exception text leaves the server.
    http_->set_error_handler(httplib::Server::HandlerWithResponse([](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        send_json(res, res.status,
                  {{"error", {{"code", status_code_name(res.status)},
                              {"message", "the request was refused with HTTP status " + std::to_string(res.status)}}}});
        return httplib::Server::HandlerResponse::Handled;
    }));
    http_->set_exception_handler([this](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "unknown exception";
        try {
            if (ep) std::rethrow_exception(ep);
        } catch (const std::exception& e) {
            what = e.what();
        } catch (...) {
        }
        log_line("http", peer_of(req) + " " + req.method + " " + req.path + " internal error: " + what.substr(0, 200));
        res.headers.clear();
        send_json(res, 500, {{"error", {{"code", "internal"}, {"message", "internal error"}}}});
    });
    http_->set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        if (!valid_utf8(req.path)) {
            send_error(res, 400, "bad_request", "the path is not valid UTF-8");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (req.method == "GET" || req.method == "HEAD" || req.method == "OPTIONS")
            return httplib::Server::HandlerResponse::Unhandled;
        // State-changing requests: the Host must be ours (DNS rebinding), a browser's Origin must
        // match it, and the body must be declared JSON (a form or text/plain post is refused
        // before any work, and a cross-site page cannot send application/json without a preflight
        // that this server never grants).
        const std::string host = req.get_header_value("Host");
        if (!host_allowed(host, opt_.server_names, opt_.allow_origins)) {
            ++metrics_.refused;
            send_error(res, 403, "forbidden", "host \"" + host.substr(0, 80) + "\" is not served here (see --server-name)");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (!origin_allowed(req.get_header_value("Origin"), host, opt_.allow_origins)) {
            ++metrics_.refused;
            send_error(res, 403, "forbidden", "origin not allowed");
            return httplib::Server::HandlerResponse::Handled;
        }
        const std::string type = req.get_header_value("Content-Type");
        if (type.rfind("application/json", 0) != 0) {
            ++metrics_.refused;
            send_error(res, 415, "unsupported", "POST bodies must be Content-Type: application/json");
            return httplib::Server::HandlerResponse::Handled;
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    routes();
}

HttpApi::~HttpApi() = default;

int HttpApi::bind() {
    // Loopback only: the public port is the HttpFront, which forwards here.
    const int port = http_->bind_to_any_port("127.0.0.1");
    if (port <= 0) throw std::runtime_error("cannot listen for the internal HTTP API on 127.0.0.1");
    return port;
}

void HttpApi::serve() { http_->listen_after_bind(); }
void HttpApi::stop() { http_->stop(); }

void HttpApi::routes() {
    auto& s = *http_;

    s.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
        send_json(res, 200, {{"status", "ok"}});
    });

    s.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
        res.set_content(metrics_.render(classes_.size()), "text/plain; version=0.0.4");
    });

    s.Get("/api/config", [this](const httplib::Request&, httplib::Response& res) {
        json limits = {{"max_sessions", opt_.max_sessions}, {"max_viewers", opt_.max_viewers},
                       {"max_classes", opt_.max_classes}, {"max_particles", opt_.max_particles},
                       {"max_springs", opt_.max_springs}, {"max_message_bytes", opt_.max_message_bytes},
                       {"max_messages_per_s", opt_.max_messages_per_s},
                       {"max_run_duration", opt_.max_run_duration}, {"max_run_steps", opt_.max_run_steps},
                       {"max_run_rows", opt_.max_run_rows}, {"max_frame_hz", opt_.max_frame_hz}};
        send_json(res, 200,
                  {{"version", HOOKE_VERSION}, {"protocol", 1}, {"ws_port", ws_port_}, {"ws_path", "/ws"},
                   {"ws_url", opt_.public_ws_url.empty() ? json(nullptr) : json(opt_.public_ws_url)},
                   {"limits", limits}});
    });

    s.Get("/api/lessons", [this](const httplib::Request&, httplib::Response& res) {
        json out = json::array();
        // each lesson's lesson.json, in course order (the page groups them by "topic")
        for (const LessonMeta& l : lessons_.list()) out.push_back(l.raw);
        send_json(res, 200, out);
    });

    s.Get(R"(/api/lessons/([^/]+))", [this](const httplib::Request& req, httplib::Response& res) {
        const std::string id = req.matches[1];
        auto files = lessons_.get(id);
        if (!files) return send_error(res, 404, "not_found", "no lesson \"" + id + "\"");
        json scene = json::parse(files->scene_json, nullptr, false);
        json expected = files->expected_json.empty() ? json(nullptr) : json::parse(files->expected_json, nullptr, false);
        if (scene.is_discarded()) return send_error(res, 500, "invalid", "lesson scene.json is not valid JSON");
        if (expected.is_discarded()) expected = nullptr;
        const LessonMeta meta = parse_lesson(files->lesson_json, id);  // get() checked it
        send_json(res, 200,
                  {{"id", id}, {"title", meta.title}, {"scene", scene}, {"lesson", files->lesson_md},
                   {"teacher", lessons_.teacher_md(id)}, {"meta", meta.raw}, {"expected", expected}});
    });

    s.Post("/api/scenes/validate", [this](const httplib::Request& req, httplib::Response& res) {
        if (!valid_utf8(req.body)) return send_error(res, 400, "bad_utf8", "the body is not valid UTF-8");
        if (refuse_over_limits(req.body, res)) return;
        const std::vector<Issue> issues = checked_validate(req.body, scene_limits(opt_));
        send_json(res, 200, {{"valid", issues.empty()}, {"errors", issues_to_json(issues)}});
    });

    s.Post("/api/scenes", [this](const httplib::Request& req, httplib::Response& res) {
        if (!valid_utf8(req.body)) return send_error(res, 400, "bad_utf8", "the body is not valid UTF-8");
        if (refuse_over_limits(req.body, res)) return;
        const std::vector<Issue> issues = checked_validate(req.body, scene_limits(opt_));
        if (!issues.empty())
            return send_json(res, 422, {{"error", {{"code", "invalid"}, {"message", issues.front().to_string()},
                                                   {"pointer", issues.front().pointer}}},
                                        {"errors", issues_to_json(issues)}});
        std::string id;
        try {
            id = store_.save(req.body);
        } catch (const std::exception& e) {
            log_line("store", std::string("save failed: ") + e.what());
            return send_error(res, 500, "store", "could not save the scene");
        }
        ++metrics_.scenes_saved;
        log_line("store", "saved scene " + id + " (" + std::to_string(req.body.size()) + " bytes)");
        send_json(res, 201, {{"id", id}, {"url", "/api/scenes/" + id}});
    });

    s.Get(R"(/api/scenes/([A-Za-z0-9]{1,32}))", [this](const httplib::Request& req, httplib::Response& res) {
        auto text = store_.load(req.matches[1]);
        if (!text) return send_error(res, 404, "not_found", "no scene \"" + std::string(req.matches[1]) + "\"");
        res.set_content(*text, "application/json");
    });

    s.Post("/api/runs", [this](const httplib::Request& req, httplib::Response& res) {
        if (!valid_utf8(req.body)) return send_error(res, 400, "bad_utf8", "the body is not valid UTF-8");
        json body;
        try {
            body = parse_json_guarded(req.body, opt_.max_message_bytes);
        } catch (const JsonInputError& e) {
            if (e.code == "bad_json") return send_error(res, 400, "bad_json", "the body must be a JSON object");
            return send_error(res, e.code == "too_large" ? 413 : 400, e.code, e.what());
        }
        if (!body.is_object()) return send_error(res, 400, "bad_json", "the body must be a JSON object");
        static const char* allowed[] = {"scene", "lesson", "scene_id", "duration", "every", "track",
                                        "integrator", "dt", "format"};
        for (auto it = body.begin(); it != body.end(); ++it) {
            bool ok = false;
            for (const char* a : allowed) ok = ok || it.key() == a;
            if (!ok) return send_error(res, 400, "invalid", "/" + it.key() + ": unknown field", "/" + it.key());
        }
        const int sources = int(body.contains("scene")) + int(body.contains("lesson")) + int(body.contains("scene_id"));
        if (sources != 1)
            return send_error(res, 400, "invalid", "give exactly one of \"scene\", \"lesson\" or \"scene_id\"");
        std::string scene_text, where;
        if (body.contains("scene")) {
            scene_text = body["scene"].is_string() ? body["scene"].get<std::string>() : body["scene"].dump();
            where = "/scene";
        } else if (body.contains("lesson")) {
            if (!body["lesson"].is_string()) return send_error(res, 400, "invalid", "/lesson: must be a string", "/lesson");
            auto files = lessons_.get(body["lesson"].get<std::string>());
            if (!files) return send_error(res, 404, "not_found", "/lesson: no such lesson", "/lesson");
            scene_text = files->scene_json;
            where = "/lesson";
        } else {
            if (!body["scene_id"].is_string()) return send_error(res, 400, "invalid", "/scene_id: must be a string", "/scene_id");
            auto text = store_.load(body["scene_id"].get<std::string>());
            if (!text) return send_error(res, 404, "not_found", "/scene_id: no such scene", "/scene_id");
            scene_text = *text;
            where = "/scene_id";
        }
        auto number = [&](const char* key, double fallback, double lo, double hi, double& out) -> bool {
            if (!body.contains(key)) {
                out = fallback;
                return true;
            }
            const json& v = body[key];
            if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo || v.get<double>() > hi) {
                std::ostringstream m;
                m << "/" << key << ": must be a number in [" << lo << ", " << hi << "], got " << v.dump().substr(0, 40);
                send_error(res, 400, v.is_number() && key == std::string("duration") && v.get<double>() > hi ? "limit" : "invalid",
                           m.str(), std::string("/") + key);
                return false;
            }
            out = v.get<double>();
            return true;
        };
        double duration = 0, every = 0;
        if (!number("duration", 1.0, 0.0, opt_.max_run_duration, duration)) return;
        if (!number("every", 0.0, 0.0, 1e6, every)) return;
        RunCsvOptions ro;
        ro.duration = duration;
        ro.every = every;
        ro.max_steps = opt_.max_run_steps;
        if (body.contains("track")) {
            if (!body["track"].is_array()) return send_error(res, 400, "invalid", "/track: must be an array of ids", "/track");
            for (std::size_t i = 0; i < body["track"].size(); ++i) {
                if (!body["track"][i].is_string() || i >= 64)
                    return send_error(res, 400, "invalid", "/track/" + std::to_string(i) + ": must be a particle id (at most 64)",
                                      "/track/" + std::to_string(i));
                ro.track.push_back(body["track"][i].get<std::string>());
            }
        }
        const std::string format = body.value("format", std::string("csv"));
        if (format != "csv" && format != "json") return send_error(res, 400, "invalid", "/format: \"csv\" or \"json\"", "/format");
        // Parsing the scene and running it are the expensive part: behind the gate.
        if (!runs_->enter()) {
            ++metrics_.refused;
            res.set_header("Retry-After", "1");
            return send_error(res, 429, "busy",
                              std::to_string(opt_.max_concurrent_runs) + " runs are being computed and " +
                                  std::to_string(opt_.max_queued_runs) + " are waiting; try again shortly");
        }
        struct Leave {
            RunGate& g;
            ~Leave() { g.leave(); }
        } leave{*runs_};
        lower_thread_priority();  // this HTTP thread now computes: the network threads go first
        try {
            Simulation sim = Simulation::from_json_text(scene_text, scene_limits(opt_));
            if (body.contains("integrator")) {
                if (!body["integrator"].is_string()) return send_error(res, 400, "invalid", "/integrator: must be a string", "/integrator");
                sim.apply_edit({{"op", "set_integrator"}, {"name", body["integrator"]}});
            }
            if (body.contains("dt")) sim.apply_edit({{"op", "set_dt"}, {"dt", body["dt"]}});
            // Rows: one per step (every = 0) or per sample; refuse a run whose CSV would exceed the cap.
            const double per_row = std::max(every, sim.dt());
            const double rows = std::floor(duration / per_row) + 2;
            if (rows > static_cast<double>(opt_.max_run_rows))
                return send_error(res, 400, "limit",
                                  "the run would write " + std::to_string(static_cast<long long>(rows)) + " rows, more than " +
                                      std::to_string(opt_.max_run_rows) + ": raise \"every\" or shorten \"duration\"",
                                  "/every");
            // Work budget: steps times model size (a step costs about that), so a big scene gets
            // fewer steps rather than holding a run slot for hours.
            const double steps = std::min(static_cast<double>(opt_.max_run_steps), std::ceil(duration / sim.dt()) + 1);
            const double work = steps * static_cast<double>(sim.model().n + sim.model().n_springs());
            if (work > opt_.max_run_work)
                return send_error(res, 400, "limit",
                                  "the run would take about " + std::to_string(static_cast<long long>(steps)) +
                                      " steps of " + std::to_string(sim.model().n + sim.model().n_springs()) +
                                      " particles and springs, more than the budget of " +
                                      std::to_string(static_cast<long long>(opt_.max_run_work)) +
                                      ": shorten \"duration\" or raise \"dt\"",
                                  "/duration");
            const auto t0 = std::chrono::steady_clock::now();
            RunCsvResult r = run_csv(sim, ro);
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            ++metrics_.runs;
            if (!opt_.quiet)
                log_line("run", std::to_string(r.steps) + " steps, " + std::to_string(r.rows) + " rows, " + r.status + ", " +
                                    std::to_string(ms) + " ms");
            res.set_header("X-Hooke-Status", r.status);
            res.set_header("X-Hooke-Steps", std::to_string(r.steps));
            if (format == "csv") {
                if (!r.message.empty()) res.set_header("X-Hooke-Message", r.message);
                res.set_content(r.csv, "text/csv; charset=utf-8");
            } else {
                json rows_json = json::array();
                std::istringstream in(r.csv);
                std::string line;
                std::getline(in, line);
                json columns = json::array();
                for (std::size_t p = 0, e; p <= line.size(); p = e + 1) {
                    e = line.find(',', p);
                    if (e == std::string::npos) e = line.size();
                    columns.push_back(line.substr(p, e - p));
                }
                while (std::getline(in, line)) {
                    json row = json::array();
                    for (std::size_t p = 0, e; p <= line.size(); p = e + 1) {
                        e = line.find(',', p);
                        if (e == std::string::npos) e = line.size();
                        row.push_back(std::strtod(line.c_str() + p, nullptr));
                    }
                    rows_json.push_back(std::move(row));
                }
                send_json(res, 200, {{"status", r.status}, {"message", r.message}, {"steps", r.steps},
                                     {"columns", columns}, {"rows", rows_json}});
            }
        } catch (const SceneError& e) {
            json errs = issues_to_json(e.issues());
            for (auto& i : errs) i["pointer"] = where + i["pointer"].get<std::string>();
            send_json(res, 422, {{"error", {{"code", "invalid"}, {"message", errs.empty() ? std::string(e.what()) :
                                                                   errs[0]["pointer"].get<std::string>() + ": " +
                                                                   errs[0]["message"].get<std::string>()},
                                            {"pointer", errs.empty() ? where : errs[0]["pointer"].get<std::string>()}}},
                                 {"errors", errs}});
        } catch (const std::exception& e) {
            send_error(res, 400, "invalid", e.what());  // the core's messages name the field, never internals
        }
    });

    s.Post("/api/classes", [this](const httplib::Request& req, httplib::Response& res) {
        json body;
        try {
            body = parse_json_guarded(req.body, 4096);
        } catch (const JsonInputError&) {
            body = nullptr;
        }
        const bool keyed = body.is_object() && body.contains("teacher_key") && body["teacher_key"].is_string() &&
                           constant_time_equal(body["teacher_key"].get<std::string>(), opt_.teacher_key);
        if (!keyed || opt_.teacher_key.empty()) {
            ++metrics_.refused;
            if (!opt_.quiet) log_line("class", "refused class creation for " + peer_of(req) + ": no or wrong teacher key");
            return send_error(res, 401, "unauthorized",
                              "creating a class needs the server's teacher key: {\"teacher_key\": KEY} "
                              "(printed at the server's first start, kept in DATA_DIR/teacher-key)",
                              "/teacher_key");
        }
        auto rec = classes_.create();
        if (!rec)
            return send_error(res, 429, "limit", "at most " + std::to_string(opt_.max_classes) + " classes at once");
        // The token goes to the teacher only, in this response; it is never logged.
        if (records_) records_->open(rec->code, rec->token);
        log_line("class", "created class " + rec->code + " for " + peer_of(req));
        send_json(res, 201, {{"code", rec->code}, {"token", rec->token}, {"ws_port", ws_port_}, {"ws_path", "/ws"}});
    });

    s.Post(R"(/api/classes/([A-Za-z0-9]{1,16})/end)", [this](const httplib::Request& req, httplib::Response& res) {
        const std::optional<std::string> token = teacher_token(req, res);
        if (!token) return;
        const std::string code = ClassRegistry::normalise(req.matches[1]);
        switch (classes_.end(code, *token)) {
            case ClassRegistry::Check::unknown: return send_error(res, 404, "not_found", "no class " + code);
            case ClassRegistry::Check::forbidden:
                ++metrics_.refused;
                return send_error(res, 403, "forbidden", "/token: not the teacher token of class " + code, "/token");
            case ClassRegistry::Check::ok: break;
        }
        log_line("class", "class " + code + " ended by its teacher from " + peer_of(req));
        send_json(res, 200, {{"ended", code}});
    });

    // A class's hand-ins and activity log as CSV, for its teacher (the token in the body, never in the URL).
    s.Post(R"(/api/classes/([A-Za-z0-9]{1,16})/(handins|activity))", [this](const httplib::Request& req, httplib::Response& res) {
        const std::optional<std::string> token = teacher_token(req, res);
        if (!token) return;
        const std::string code = ClassRegistry::normalise(req.matches[1]), what = req.matches[2];
        std::string csv;
        const auto check = !records_ ? ClassRecords::Check::unknown
                           : what == "handins" ? records_->handins_csv(code, *token, csv)
                                               : records_->activity_csv(code, *token, csv);
        switch (check) {
            case ClassRecords::Check::unknown: return send_error(res, 404, "not_found", "no records of class " + code);
            case ClassRecords::Check::forbidden:
                ++metrics_.refused;
                return send_error(res, 403, "forbidden", "/token: not the teacher token of class " + code, "/token");
            case ClassRecords::Check::ok: break;
        }
        res.set_header("Content-Disposition", "attachment; filename=\"hooke-" + code + "-" + what + ".csv\"");
        res.set_header("Cache-Control", "no-store");
        res.set_content(csv, "text/csv; charset=utf-8");
    });

    // Static web root for every other GET.
    s.Get(R"(/.*)", [this](const httplib::Request& req, httplib::Response& res) {
        if (req.path.rfind("/api/", 0) == 0) return send_error(res, 404, "not_found", "no such endpoint " + req.path);
        if (suspicious_target(req.target)) return send_error(res, 400, "refused", "encoded path separators or dots are refused");
        if (opt_.web_root.empty()) return send_error(res, 404, "not_found", "no web root configured (--web-root)");
        std::filesystem::path file;
        switch (resolve_static(opt_.web_root, req.path, file)) {
            case StaticResult::refused: return send_error(res, 403, "refused", "path outside the web root");
            case StaticResult::not_found: return send_error(res, 404, "not_found", "no file " + req.path);
            case StaticResult::ok: break;
        }
        std::ifstream in(file, std::ios::binary);
        std::ostringstream ss;
        ss << in.rdbuf();
        res.set_content(ss.str(), mime_type(file.string()));
    });
}

}  // namespace hooke::server
