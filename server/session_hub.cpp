// Session hub: routes client messages to Controllers, runs class mode, schedules frames.
#include "session_hub.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>

#include <nlohmann/json.hpp>

#include "hooke/json_guard.hpp"
#include "log.hpp"
#include "roster.hpp"

namespace hooke::server {

using nlohmann::json;

namespace {
double epoch_ms() {
    using namespace std::chrono;
    return duration<double, std::milli>(system_clock::now().time_since_epoch()).count();
}
/// CPU time of the calling thread [ns].
std::int64_t thread_cpu_ns() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}
bool is_error_event(const json& e) { return e.is_object() && e.value("type", std::string()) == "error"; }
/// Messages above this size from a connection that has a session are parsed on its worker.
constexpr std::size_t large_message_bytes = 64 * 1024;
}  // namespace

SessionHub::SessionHub(const Options& options, LessonLibrary& lessons, ClassRegistry& classes, Metrics& metrics)
    : opt_(options), lessons_(lessons), classes_(classes), metrics_(metrics),
      idle_(std::make_unique<Controller>(controller_limits(), LessonResolver{}, "server")),
      pool_(std::make_unique<WorkPool>(options.work_threads)),
      sim_pool_(std::make_unique<SimPool>(options.sim_threads ? options.sim_threads
                                                               : std::max(1u, std::thread::hardware_concurrency()))) {}

SessionHub::~SessionHub() { stop_workers(); }

void SessionHub::stop_workers() {
    if (pool_) pool_->stop();
}

WorkPool::WorkPool(std::size_t threads) {
    for (std::size_t i = 0; i < threads; ++i)
        threads_.emplace_back([this] {
            lower_thread_priority();
            for (;;) {
                std::function<void()> job;
                {
                    std::unique_lock<std::mutex> lock(mutex_);
                    cv_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
                    if (stopping_) return;
                    job = std::move(jobs_.front());
                    jobs_.pop_front();
                }
                job();
            }
        });
}

WorkPool::~WorkPool() { stop(); }

void WorkPool::submit(std::function<void()> job) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stopping_) return;
        jobs_.push_back(std::move(job));
    }
    cv_.notify_one();
}

void WorkPool::stop() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stopping_ && threads_.empty()) return;
        stopping_ = true;
        jobs_.clear();
    }
    cv_.notify_all();
    for (auto& t : threads_)
        if (t.joinable()) t.join();
    threads_.clear();
}

ControllerLimits SessionHub::controller_limits() const {
    ControllerLimits l;
    l.scene.max_particles = opt_.max_particles;
    l.scene.max_springs = opt_.max_springs;
    l.max_message_bytes = opt_.max_message_bytes;
    l.max_messages_per_s = opt_.max_messages_per_s;
    l.max_frame_hz = opt_.max_frame_hz;
    l.max_steps_per_advance = opt_.max_steps_per_tick;
    l.defer_steps = true;  // "step" n is taken by tick() within its budget, never inside a message
    l.max_history_bytes = 16u << 20;  // the history ring buffer: at most 16 MiB a session (1 GiB at 64 sessions)
    return l;
}

Session* SessionHub::new_session(const std::string& class_code, double now_s) {
    auto s = std::make_unique<Session>();
    s->controller = std::make_unique<Controller>(
        controller_limits(), [this](const std::string& id) { return lessons_.get(id); }, "server");
    s->class_code = class_code;
    s->last_tick_s = now_s;
    Session* raw = s.get();
    sessions_.push_back(std::move(s));
    ++metrics_.sessions;
    if (!class_code.empty()) class_sessions_[class_code] = raw;
    return raw;
}

void SessionHub::attach(Client& c, Session* s, Role role, double now_s) {
    c.session = s;
    c.role = role;
    c.next_frame_s = now_s;
    s->clients.push_back(&c);
    if (role == Role::viewer) ++metrics_.viewers;
}

void SessionHub::detach(Client& c) {
    Session* s = c.session;
    if (!s) return;
    s->clients.erase(std::remove(s->clients.begin(), s->clients.end(), &c), s->clients.end());
    if (c.role == Role::viewer) --metrics_.viewers;
    c.session = nullptr;
    // A student's explore session belongs to the class (server/explore.cpp), not to the connection.
    const bool drop = (s->class_code.empty() && s->explore_of.empty()) ||
                      (!s->class_code.empty() && s->clients.empty() && !classes_.exists(s->class_code));
    if (s->class_code.empty() && s->explore_of.empty() && s->clients.empty() && park(s)) return;  // kept for its resume token
    if (!s->class_code.empty() && !drop) notify_viewer_count(*s);
    if (drop) drop_session(s);
}

void SessionHub::drop_session(Session* s) {
    forget_resume(s);
    if (!s->class_code.empty()) {
        auto it = class_sessions_.find(s->class_code);
        if (it != class_sessions_.end() && it->second == s) class_sessions_.erase(it);
    }
    if (!s->explore_of.empty())
        if (auto r = rooms_.find(s->explore_of); r != rooms_.end()) {
            auto e = r->second.explore.find(s->explorer);
            if (e != r->second.explore.end() && e->second == s) r->second.explore.erase(e);
        }
    auto it = std::find_if(sessions_.begin(), sessions_.end(), [s](const std::unique_ptr<Session>& p) { return p.get() == s; });
    if (it == sessions_.end()) return;
    // A worker may still run this session's controller: keep it alive until its job reports back.
    if (s->busy) zombies_.push_back(std::move(*it));
    sessions_.erase(it);
    --metrics_.sessions;
}

std::size_t SessionHub::viewers_of(const Session& s) const {
    return static_cast<std::size_t>(
        std::count_if(s.clients.begin(), s.clients.end(), [](const Client* c) { return c->role == Role::viewer; }));
}

void SessionHub::notify_viewer_count(Session& s) {
    const std::string e = event_text(json{{"type", "class"}, {"code", s.class_code}, {"role", "teacher"},
                                          {"viewers", viewers_of(s)}});
    for (Client* c : s.clients)
        if (c->role == Role::teacher) c->send_text(e);
}

void SessionHub::error(Client& c, const std::string& code, const std::string& pointer, const std::string& message,
                       const json* req) {
    send_error(c, Controller::error_event(code, pointer, message, req));
}

void SessionHub::send_error(Client& c, const json& event) {
    ++metrics_.ws_errors;
    c.send_text(event_text(event));
}

bool SessionHub::on_open(Client& c, double now_s) {
    ++metrics_.connections;
    clients_[c.id] = &c;
    c.tokens = std::max(1.0, opt_.max_messages_per_s);
    c.bucket_time_s = now_s;
    c.send_text(event_text(idle_->hello(Role::solo)));
    // No session yet: a private one is created by the first message that needs it, so students who
    // only join a class never count against --max-sessions.
    if (!opt_.quiet) log_line("ws", c.peer + " #" + std::to_string(c.id) + " open");
    return true;
}

void SessionHub::on_close(Client& c) {
    room_left(c, true);
    clients_.erase(c.id);
    detach(c);
    --metrics_.connections;
    if (!opt_.quiet) log_line("ws", c.peer + " #" + std::to_string(c.id) + " closed");
}

void SessionHub::on_rejected(Client& c, std::size_t bytes, bool binary, double) {
    ++metrics_.ws_messages;
    if (binary) error(c, "invalid", "", "binary messages are not accepted from clients; send JSON text");
    else
        error(c, "too_large", "", "message of " + std::to_string(bytes) + " bytes exceeds the limit of " +
                                      std::to_string(opt_.max_message_bytes) + " bytes");
}

void SessionHub::on_message(Client& c, std::string_view text, double now_s) {
    ++metrics_.ws_messages;
    // Token bucket: refills at max_messages_per_s, holds one second's worth.
    const double cap = std::max(1.0, opt_.max_messages_per_s);
    c.tokens = std::min(cap, c.tokens + (now_s - c.bucket_time_s) * opt_.max_messages_per_s);
    c.bucket_time_s = now_s;
    if (c.tokens < 1.0) {
        if (now_s - c.last_limit_error_s >= 1.0) {
            c.last_limit_error_s = now_s;
            error(c, "rate_limited", "", "more than " + std::to_string(opt_.max_messages_per_s) +
                                             " messages per second; messages are being dropped");
        }
        return;
    }
    c.tokens -= 1.0;
    if (c.session && text.size() > large_message_bytes) {
        // A large message of a session (a scene load): read on the session's worker, inside
        // Controller::handle with the same guard, so the io thread never spends milliseconds on it.
        Pending p;
        p.text = std::string(text);
        p.bytes = text.size();
        return enqueue(*c.session, c, std::move(p), nullptr);
    }
    // The one JSON entry point of the WebSocket: size and nesting depth checked before any use,
    // then the message table's checks (req, type, fields, role); read once, handed on parsed.
    Message m = Controller::read_message(text, c.role, opt_.max_message_bytes);
    if (!m.ok()) return send_error(c, m.error);
    if (m.kind->transport) return handle_class_message(c, m, now_s);
    if (!c.session) {
        // Messages that need no simulation are answered by the idle controller (never loaded).
        if (!m.kind->needs_session) {
            Reply r = idle_->handle(std::move(m));
            for (auto& e : r.reply) {
                if (is_error_event(e)) ++metrics_.ws_errors;
                c.send_text(event_text(e));
            }
            if (r.subscribe) c.sub = *r.subscribe;
            return;
        }
        while (sessions_.size() >= opt_.max_sessions && evict_parked()) {
        }
        if (sessions_.size() >= opt_.max_sessions)
            return error(c, "limit", "", "the server runs its limit of " + std::to_string(opt_.max_sessions) +
                                             " sessions; try again later",
                         m.req());
        attach(c, new_session("", now_s), Role::solo, now_s);
        offer_resume(c, *c.session);
        if (!opt_.quiet)
            log_line("ws", c.peer + " #" + std::to_string(c.id) + " private session (" + std::to_string(sessions_.size()) +
                               " sessions)");
    }
    Session& s = *c.session;
    // Cheap messages are answered at once when nothing of this session is in flight (order kept).
    if (m.kind->cheap && !s.busy && s.inbox.empty()) return deliver(s, s.controller->handle(std::move(m)), &c);
    Pending p;
    p.bytes = text.size();
    const json* req = m.req();
    const json req_copy = req ? *req : json();
    p.msg = std::move(m);
    enqueue(s, c, std::move(p), req ? &req_copy : nullptr);
}

void SessionHub::enqueue(Session& s, Client& c, Pending p, const json* req) {
    if (s.inbox_bytes + p.bytes > opt_.max_inbox_bytes)
        return error(c, "busy", "", "the session is still working on " + std::to_string(s.inbox.size()) +
                                        " earlier messages; wait for their replies",
                     req);
    p.client = c.id;
    p.role = c.role;
    s.inbox_bytes += p.bytes;
    s.inbox.push_back(std::move(p));
    pump(s);
}

void SessionHub::pump(Session& s) {
    while (!s.busy && !s.inbox.empty()) {
        Pending p = std::move(s.inbox.front());
        s.inbox.pop_front();
        s.inbox_bytes -= p.bytes;
        auto it = clients_.find(p.client);
        Client* c = (it != clients_.end() && it->second->session == &s) ? it->second : nullptr;
        if (p.kind == Pending::Kind::describe) {
            if (c) send_describe(s, *c);
            continue;
        }
        if (p.kind == Pending::Kind::hook) {
            p.hook();
            continue;
        }
        if (!post_io_) {  // no transport thread to report back to: run here
            deliver(s, p.text.empty() ? s.controller->handle(std::move(p.msg)) : s.controller->handle(p.text, p.role), c);
            continue;
        }
        s.busy = true;
        Session* sp = &s;
        pool_->submit([this, sp, p = std::move(p)]() mutable {
            const auto t0 = std::chrono::steady_clock::now();
            Reply r = p.text.empty() ? sp->controller->handle(std::move(p.msg)) : sp->controller->handle(p.text, p.role);
            const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
            post_io_([this, sp, id = p.client, r = std::move(r), ns]() mutable { finish(sp, id, std::move(r), ns); });
        });
    }
}

void SessionHub::finish(Session* s, std::uint64_t client, Reply&& r, double ns) {
    s->busy = false;
    metrics_.work_ns += static_cast<std::uint64_t>(ns);
    auto z = std::find_if(zombies_.begin(), zombies_.end(), [s](const std::unique_ptr<Session>& p) { return p.get() == s; });
    if (z != zombies_.end()) {
        zombies_.erase(z);
        return;
    }
    auto it = clients_.find(client);
    Client* c = (it != clients_.end() && it->second->session == s) ? it->second : nullptr;
    deliver(*s, std::move(r), c);
    pump(*s);
}

void SessionHub::describe_when_idle(Session& s, Client& c) {
    if (!s.busy && s.inbox.empty()) return send_describe(s, c);
    Pending p;
    p.kind = Pending::Kind::describe;
    p.client = c.id;
    s.inbox.push_back(std::move(p));
    pump(s);
}

void SessionHub::send_describe(Session& s, Client& c) {
    for (const auto& e : s.controller->describe()) c.send_text(event_text(e));
    if (s.controller->loaded()) send_frame_now(s, &c);
}

bool SessionHub::join_allowed(Client& c, double now_s) {
    // Token bucket per client address (not per connection: reconnecting does not refill it).
    const std::string addr = c.peer.substr(0, c.peer.rfind(':'));
    const double rate = opt_.max_join_attempts_per_min / 60.0, cap = std::max(1.0, opt_.max_join_attempts_per_min / 3.0);
    auto [it, fresh] = join_buckets_.try_emplace(addr, Bucket{cap, now_s});
    Bucket& b = it->second;
    b.tokens = std::min(cap, b.tokens + (now_s - b.time_s) * rate);
    b.time_s = now_s;
    if (b.tokens < 1.0) return false;
    b.tokens -= 1.0;
    return true;
}

void SessionHub::deliver(Session& s, Reply&& r, Client* sender) {
    room_observe(s, r);
    if (sender) {
        for (const auto& e : r.reply) {
            if (is_error_event(e)) ++metrics_.ws_errors;
            sender->send_text(event_text(e));
        }
        if (r.subscribe) {
            sender->sub = *r.subscribe;
            sender->next_frame_s = 0;
        }
    }
    for (const auto& e : r.broadcast) {
        const std::string text = event_text(e);  // serialised once for every client of the session
        for (Client* c : s.clients) c->send_text(text);
    }
    if (r.frame) send_frame_now(s);
}

std::shared_ptr<const std::vector<std::uint8_t>> SessionHub::encode(Session& s, bool strains) {
    auto buf = std::make_shared<std::vector<std::uint8_t>>();
    s.controller->encode_frame(*buf, epoch_ms(), strains);
    return buf;
}

void SessionHub::send_frame_now(Session& s, Client* only) {
    bool strains = false;
    for (Client* c : s.clients) strains = strains || (c->sub.strains && (!only || c == only));
    auto frame = encode(s, strains);
    for (Client* c : s.clients)
        if ((!only || c == only) && c->sub.rate_hz > 0) c->send_frame(frame);
}

void SessionHub::handle_class_message(Client& c, const Message& m, double now_s) {
    // The message table already checked "req", the fields and the role (Controller::read_message).
    const json& msg = m.msg;
    const std::string_view type = m.kind->type;
    const json* req = m.req();
    auto reply_class = [&](const std::string& code, const char* role, std::size_t viewers) {
        json e = {{"type", "class"}, {"code", code.empty() ? json(nullptr) : json(code)}, {"role", role},
                  {"viewers", viewers}};
        if (req) e["req"] = *req;
        c.send_text(event_text(e));
    };
    if (type == "resume") return handle_resume(c, m, now_s);
    const std::size_t freed = (c.session && c.session->class_code.empty() && c.session->explore_of.empty()) ? 1 : 0;
    if (type != "host" && type != "join" && type != "leave") return handle_room_message(c, m, now_s);
    if (type == "leave") {
        room_left(c, false);
        if (!c.session || c.session->class_code.empty()) return reply_class("", "solo", 0);
        const std::string code = c.session->class_code;
        detach(c);  // a private session is created by the next message that needs one
        c.role = Role::solo;
        if (!opt_.quiet) log_line("class", code + " #" + std::to_string(c.id) + " left");
        return reply_class("", "solo", 0);
    }
    if (!msg.contains("class") || !msg["class"].is_string() || msg["class"].get<std::string>().size() > 16)
        return error(c, "invalid", "/class", "/class: required, the class join code", req);
    if (!join_allowed(c, now_s)) {
        if (!opt_.quiet) log_line("class", c.peer + " #" + std::to_string(c.id) + " join attempts rate-limited");
        return error(c, "rate_limited", "/class",
                     "more than " + std::to_string(static_cast<int>(opt_.max_join_attempts_per_min)) +
                         " class join attempts per minute from this address; wait and try again",
                     req);
    }
    const std::string code = ClassRegistry::normalise(msg["class"].get<std::string>());
    Role role = Role::viewer;
    if (type == "host") {
        if (!msg.contains("token") || !msg["token"].is_string())
            return error(c, "invalid", "/token", "/token: required, the teacher token", req);
        switch (classes_.check_teacher(code, msg["token"].get<std::string>())) {
            case ClassRegistry::Check::unknown: return error(c, "not_found", "/class", "/class: no class " + code, req);
            case ClassRegistry::Check::forbidden:
                if (!opt_.quiet) log_line("class", code + " #" + std::to_string(c.id) + " wrong teacher token");
                return error(c, "forbidden", "/token", "/token: not the teacher token of class " + code, req);
            case ClassRegistry::Check::ok: break;
        }
        role = Role::teacher;
    } else if (!classes_.exists(code)) {
        return error(c, "not_found", "/class", "/class: no class " + code, req);
    }
    std::string name;  // a student's display name (the roster); none: an anonymous viewer
    if (type == "join" && msg.contains("name")) {
        if (!msg["name"].is_string()) return error(c, "invalid", "/name", "/name: must be a string, the display name", req);
        name = msg["name"].get<std::string>();
        if (auto bad = validate_display_name(name)) return error(c, "invalid", "/name", *bad, req);
        if (auto r = rooms_.find(code); r != rooms_.end())
            if (auto o = r->second.online.find(name); o != r->second.online.end() && o->second != c.id)
                return error(c, "name_taken", "/name", "/name: \"" + name + "\" is connected to class " + code +
                                                           " already; choose another name", req);
    }
    Session* s = nullptr;
    if (auto it = class_sessions_.find(code); it != class_sessions_.end()) s = it->second;
    if (s && s == c.session && c.role == role) return reply_class(code, role == Role::teacher ? "teacher" : "viewer", viewers_of(*s));
    if (role == Role::viewer && s && viewers_of(*s) >= opt_.max_viewers)
        return error(c, "limit", "/class", "class " + code + " has its limit of " + std::to_string(opt_.max_viewers) + " viewers", req);
    while (!s && sessions_.size() - freed >= opt_.max_sessions && evict_parked()) {
    }
    if (!s && sessions_.size() - freed >= opt_.max_sessions)
        return error(c, "limit", "", "the server runs its limit of " + std::to_string(opt_.max_sessions) + " sessions", req);
    room_left(c, false);
    detach(c);
    if (!s) s = new_session(code, now_s);
    attach(c, s, role, now_s);
    if (!opt_.quiet)
        log_line("class", code + " #" + std::to_string(c.id) + " " + (role == Role::teacher ? "teacher" : "viewer") +
                              " joined (" + std::to_string(viewers_of(*s)) + " viewers)");
    reply_class(code, role == Role::teacher ? "teacher" : "viewer", viewers_of(*s));
    describe_when_idle(*s, c);
    if (role == Role::viewer) notify_viewer_count(*s);
    if (role == Role::teacher) room_hosted(c, code);
    if (!name.empty()) room_joined(c, code, name, now_s);
}

void SessionHub::tick(double now_s, double budget_s) {
    if (now_s - last_expiry_check_s_ > 1.0) {
        last_expiry_check_s_ = now_s;
        end_gone_classes();
        expire_parked(now_s);
        persist_classes(now_s);
        // Full buckets carry no information: forget them, so the map stays as small as the crowd.
        const double rate = opt_.max_join_attempts_per_min / 60.0, cap = std::max(1.0, opt_.max_join_attempts_per_min / 3.0);
        for (auto it = join_buckets_.begin(); it != join_buckets_.end();)
            it = it->second.tokens + (now_s - it->second.time_s) * rate >= cap ? join_buckets_.erase(it) : std::next(it);
    }
    room_tick(now_s);
    std::size_t playing = 0;
    for (auto& s : sessions_)
        playing += !s->busy && s->parked_since_s < 0 && (s->controller->status() == SessionStatus::playing || s->controller->pending_steps() > 0);
    // The budget is wall time of the tick on each stepping thread: with T threads, T sessions step
    // at once, and one session never gets more than one thread's budget.
    const double threads = static_cast<double>(sim_pool_->threads());
    const double busy_sessions = static_cast<double>(std::max<std::size_t>(playing, 1));
    const double share_ns = budget_s * 1e9 * std::min(threads, busy_sessions) / busy_sessions;
    struct Stepping {
        Session* s;
        double wall;
        std::size_t cap;
        Reply r;
        std::int64_t ns = 0;      ///< wall time of the advance [ns]
        std::int64_t cpu_ns = 0;  ///< CPU time of its sim thread during the advance [ns]
    };
    std::vector<Stepping> stepping;
    stepping.reserve(sessions_.size());
    for (std::size_t i = 0; i < sessions_.size(); ++i) {
        Session& s = *sessions_[i];
        if (s.busy) continue;  // its worker owns the controller; it catches up (bounded) next tick
        if (s.parked_since_s >= 0) continue;  // waiting for its resume token: its clock stands still
        const double wall = now_s - s.last_tick_s;
        s.last_tick_s = now_s;
        if (const Simulation* sim = s.controller->simulation()) {
            // A new or resized model: start from a pessimistic guess of its step cost, so the first
            // tick after loading a large scene cannot take hundreds of its steps at once.
            const std::size_t elements = sim->model().n + sim->model().n_springs();
            if (sim != s.cost_sim || elements != s.cost_elements) {
                s.cost_sim = sim;
                s.cost_elements = elements;
                s.ns_per_step = std::max(1000.0, 100.0 * static_cast<double>(elements));
            }
        }
        const double cap = std::clamp(share_ns / s.ns_per_step, 1.0, static_cast<double>(opt_.max_steps_per_tick));
        stepping.push_back({&s, wall, static_cast<std::size_t>(cap), Reply{}});
    }
    // Step on the sim threads: each session on exactly one of them (its controller is touched by
    // nothing else meanwhile: the io thread waits here and no worker owns it).
    sim_pool_->run(stepping.size(), [&](std::size_t i) {
        Stepping& st = stepping[i];
        const auto t0 = std::chrono::steady_clock::now();
        const std::int64_t c0 = thread_cpu_ns();
        st.r = st.s->controller->advance(st.wall, st.cap);
        st.cpu_ns = thread_cpu_ns() - c0;
        st.ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
    });
    // Events and frames, in order, from the io thread.
    for (Stepping& st : stepping) {
        Session& s = *st.s;
        Reply& r = st.r;
        const auto ns = st.ns;
        if (const Simulation* sim = s.controller->simulation()) {
            const std::uint64_t steps = sim->steps_taken();
            if (steps > s.steps_seen) {
                const std::uint64_t n = steps - s.steps_seen;
                metrics_.steps += n;
                metrics_.step_ns += static_cast<std::uint64_t>(ns);
                // Moving average of the cost per step, for the next tick's share: the sim thread's
                // CPU time, which a preemption of that thread (another process, the io thread) does
                // not inflate. Rises at once when steps get dearer, decays slowly when they get cheaper.
                const double measured = std::max(1.0, static_cast<double>(st.cpu_ns) / static_cast<double>(n));
                s.ns_per_step = measured > s.ns_per_step ? measured : 0.8 * s.ns_per_step + 0.2 * measured;
            }
            s.steps_seen = steps;
        }
        deliver(s, std::move(r), nullptr);
        if (s.controller->status() != SessionStatus::playing) continue;
        // Frames due at each client's own rate; one encoding shared by all of them.
        std::vector<Client*> due;
        bool strains = false;
        for (Client* c : s.clients) {
            if (c->sub.rate_hz <= 0 || now_s < c->next_frame_s) continue;
            due.push_back(c);
            strains = strains || c->sub.strains;
            const double period = 1.0 / c->sub.rate_hz;
            c->next_frame_s += period;
            if (c->next_frame_s <= now_s) c->next_frame_s = now_s + period;
        }
        if (due.empty()) continue;
        auto frame = encode(s, strains);
        for (Client* c : due) c->send_frame(frame);
    }
}

void SessionHub::shutdown(std::string_view reason) {
    for (auto& s : sessions_)
        for (Client* c : s->clients) c->close_after_send(reason);
}

}  // namespace hooke::server

namespace hooke::server {

void SessionHub::end_gone_classes() {
    std::vector<Session*> gone;
    for (auto& s : sessions_) {
        if (s->class_code.empty()) continue;
        if (!s->clients.empty()) classes_.touch(s->class_code);  // someone is connected: not idle
        if (!classes_.exists(s->class_code)) gone.push_back(s.get());
    }
    // Ended by the teacher (or expired): every client is told and goes back to having no session.
    for (Session* s : gone) {
        const std::string code = s->class_code;
        const std::string e = event_text(json{{"type", "class"}, {"code", nullptr}, {"role", "solo"},
                                              {"viewers", 0}, {"ended", code}});
        room_ended(code);
        const std::vector<Client*> clients = s->clients;
        for (Client* c : clients) {
            c->send_text(e);
            detach(*c);
            c->role = Role::solo;
        }
        if (std::find_if(sessions_.begin(), sessions_.end(), [s](const auto& p) { return p.get() == s; }) != sessions_.end())
            drop_session(s);
        if (!opt_.quiet) log_line("class", code + " ended; " + std::to_string(clients.size()) + " clients released");
    }
}

}  // namespace hooke::server
