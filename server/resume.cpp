// Resumable private sessions: each private session has a resume token (sent in a "resumable"
// event); when its connection closes, the session is parked with its clock stopped for
// --resume-minutes, and a new connection that sends {"type":"resume","token":...} takes it over,
// exactly as it was (the same Controller, so the same state hash), playing if it was playing.
// Tokens are single-use: every resume hands out a new one. The hub keeps only SHA-256 of a token.
// Parked sessions are bounded in count and in particles + springs (the oldest are dropped first),
// and are dropped before a live connection is refused a session for --max-sessions.
#include <algorithm>
#include <chrono>

#include <nlohmann/json.hpp>

#include "digest.hpp"
#include "log.hpp"
#include "secure_random.hpp"
#include "session_hub.hpp"

namespace hooke::server {

using nlohmann::json;

namespace {
double steady_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::size_t elements_of(const Session& s) {
    const Simulation* sim = s.controller ? s.controller->simulation() : nullptr;
    return sim ? sim->model().n + sim->model().n_springs() : 0;
}
}  // namespace

void SessionHub::offer_resume(Client& c, Session& s) {
    if (opt_.resume_minutes <= 0 || opt_.resume_max_sessions == 0) return;
    forget_resume(&s);
    const std::string token = random_hex(32);
    s.resume_key = sha256_hex(token);
    resumable_[s.resume_key] = &s;
    c.send_text(event_text(json{{"type", "resumable"}, {"token", token}, {"grace_s", opt_.resume_minutes * 60}}));
}

void SessionHub::forget_resume(Session* s) {
    if (s->resume_key.empty()) return;
    auto it = resumable_.find(s->resume_key);
    if (it != resumable_.end() && it->second == s) resumable_.erase(it);
    s->resume_key.clear();
}

bool SessionHub::park(Session* s) {
    if (s->resume_key.empty() || !s->controller->loaded() || opt_.resume_minutes <= 0) return false;
    const std::size_t elements = elements_of(*s);
    if (elements > opt_.resume_max_elements) return false;
    s->parked_since_s = steady_s();
    // Bounds: count and particles + springs of all parked sessions, the oldest dropped first.
    for (;;) {
        std::size_t count = 0, total = 0;
        for (auto& p : sessions_)
            if (p->parked_since_s >= 0) ++count, total += elements_of(*p);
        if (count <= opt_.resume_max_sessions && total <= opt_.resume_max_elements) break;
        if (!evict_parked(s)) break;
    }
    return true;
}

bool SessionHub::evict_parked(const Session* keep) {
    Session* oldest = nullptr;
    for (auto& p : sessions_)
        if (p.get() != keep && p->parked_since_s >= 0 && (!oldest || p->parked_since_s < oldest->parked_since_s))
            oldest = p.get();
    if (!oldest) return false;
    forget_resume(oldest);
    drop_session(oldest);
    return true;
}

void SessionHub::expire_parked(double) {
    const double now = steady_s(), grace = opt_.resume_minutes * 60;
    std::vector<Session*> gone;
    for (auto& p : sessions_)
        if (p->parked_since_s >= 0 && now - p->parked_since_s >= grace) gone.push_back(p.get());
    for (Session* s : gone) {
        forget_resume(s);
        drop_session(s);
    }
}

void SessionHub::handle_resume(Client& c, const Message& m, double now_s) {
    const json& msg = m.msg;
    const json* req = m.req();
    if (!msg.contains("token") || !msg["token"].is_string() || msg["token"].get<std::string>().size() > 128)
        return error(c, "invalid", "/token", "/token: required, the resume token of a \"resumable\" event", req);
    if (!join_allowed(c, now_s))
        return error(c, "rate_limited", "/token",
                     "more than " + std::to_string(static_cast<int>(opt_.max_join_attempts_per_min)) +
                         " class join, host or resume attempts per minute from this address; wait and try again",
                     req);
    auto it = resumable_.find(sha256_hex(msg["token"].get<std::string>()));
    if (it == resumable_.end())
        return error(c, "not_found", "/token",
                     "/token: no session to resume for this token (a token works once; a closed session is kept " +
                         std::to_string(static_cast<int>(opt_.resume_minutes * 60)) +
                         " s, and not across a server restart)",
                     req);
    Session* s = it->second;
    json e = {{"type", "resumed"}, {"role", "solo"}};
    if (req) e["req"] = *req;
    if (c.session == s) {
        offer_resume(c, *s);
        return c.send_text(event_text(e));
    }
    // The token proves ownership: a connection still holding the session (one the network lost
    // without a close) lets go of it and is closed.
    const std::vector<Client*> holders = s->clients;
    s->clients.clear();
    for (Client* h : holders) {
        h->session = nullptr;
        h->close_after_send("session resumed by another connection");
    }
    detach(c);
    c.role = Role::solo;
    s->parked_since_s = -1;
    s->last_tick_s = now_s;  // the clock stood still while it was parked
    attach(c, s, Role::solo, now_s);
    offer_resume(c, *s);
    c.send_text(event_text(e));
    if (!opt_.quiet) log_line("ws", c.peer + " #" + std::to_string(c.id) + " resumed a private session");
    describe_when_idle(*s, c);
}

}  // namespace hooke::server
