// Class rosters, the "follow me" / "explore" / "show" modes and the teacher's table of students
// (docs/protocol.md "Classes"). Every function runs on the io thread; a session's controller is
// read only while no worker owns it (when_idle).
#include <algorithm>

#include <nlohmann/json.hpp>

#include "hooke/model.hpp"
#include "hooke/scene.hpp"
#include "log.hpp"
#include "roster.hpp"
#include "session_hub.hpp"

namespace hooke::server {

using nlohmann::json;

namespace {
/// Rows of one `students` event at most (the roster holds at most twice --max-viewers).
constexpr double table_period_s = 1.0;
}  // namespace

void SessionHub::when_idle(Session& s, std::function<void()> fn) {
    if (!s.busy && s.inbox.empty()) return fn();
    Pending p;
    p.kind = Pending::Kind::hook;
    p.hook = std::move(fn);
    s.inbox.push_back(std::move(p));
    pump(s);
}

Client* SessionHub::room_client(std::uint64_t id) {
    auto it = clients_.find(id);
    return it == clients_.end() ? nullptr : it->second;
}

void SessionHub::send_roster(ClassRoom& room) {
    Client* t = room_client(room.teacher);
    if (!t) return;
    t->send_text(event_text(roster_event(room.code, mode_name(room.mode), room.roster,
                                         [&](const std::string& n) { return room.explore.count(n) > 0; })));
}

void SessionHub::send_class_state(ClassRoom& room, Client& c, const char* role) {
    json e = {{"type", "class"}, {"code", room.code}, {"role", role}, {"mode", mode_name(room.mode)}};
    auto t = class_sessions_.find(room.code);
    e["viewers"] = t != class_sessions_.end() ? viewers_of(*t->second) : 0;
    if (room.mode == ClassRoom::Mode::show) e["shown"] = room.shown;
    if (!c.name.empty()) e["name"] = c.name;
    c.send_text(event_text(e));
}

void SessionHub::room_hosted(Client& c, const std::string& code) {
    ClassRoom& room = rooms_[code];
    room.code = code;
    room.teacher = c.id;
    if (records_) records_->log(code, "host", "", "teacher connected");
    send_roster(room);
}

bool SessionHub::room_joined(Client& c, const std::string& code, const std::string& name, double) {
    ClassRoom& room = rooms_[code];
    room.code = code;
    const bool known = room.roster.find(name) != nullptr;
    room.roster.connect(name, now_ms(), 2 * std::max<std::size_t>(1, opt_.max_viewers));
    room.online[name] = c.id;
    c.room = code;
    c.name = name;
    if (records_) records_->log(code, known ? "rejoin" : "join", name, "");
    if (!opt_.quiet) log_line("class", code + " #" + std::to_string(c.id) + " joined as a named student");
    if (room.mode == ClassRoom::Mode::explore) {
        // Late joiner of an exploring class: back to their own session, or a new copy.
        auto e = room.explore.find(name);
        if (e != room.explore.end()) {
            follow_student(room, c, *e->second, Role::solo);
        } else if (auto t = class_sessions_.find(code); t != class_sessions_.end()) {
            Session* ts = t->second;
            const std::uint64_t id = c.id;
            when_idle(*ts, [this, code, id, ts] {
                auto r = rooms_.find(code);
                Client* cl = room_client(id);
                if (r == rooms_.end() || !cl || cl->session != ts || !ts->controller->loaded()) return;
                explore_student(r->second, *cl, json{{"type", "load"}, {"scene", scene_to_json(ts->controller->simulation()->spec())},
                                                     {"play", ts->controller->status() == SessionStatus::playing}});
            });
        }
    } else if (room.mode == ClassRoom::Mode::show) {
        auto e = room.explore.find(room.shown);
        if (e != room.explore.end() && name != room.shown) follow_student(room, c, *e->second, Role::viewer);
        else if (e != room.explore.end()) follow_student(room, c, *e->second, Role::solo);
    }
    if (room.mode != ClassRoom::Mode::follow) send_class_state(room, c, c.role == Role::solo ? "solo" : "viewer");
    send_roster(room);
    return true;
}

void SessionHub::room_left(Client& c, bool closed) {
    if (c.room.empty()) {
        // The teacher's connection: the class keeps running without it.
        for (auto& [code, room] : rooms_)
            if (room.teacher == c.id) {
                room.teacher = 0;
                if (records_) records_->log(code, "teacher_left", "", closed ? "connection closed" : "left");
            }
        return;
    }
    auto it = rooms_.find(c.room);
    const std::string name = c.name;
    c.room.clear();
    c.name.clear();
    if (it == rooms_.end()) return;
    ClassRoom& room = it->second;
    if (auto o = room.online.find(name); o != room.online.end() && o->second == c.id) room.online.erase(o);
    room.roster.disconnect(name, now_ms());
    room.handin_clients.erase(c.id);
    if (records_) records_->log(room.code, closed ? "disconnect" : "leave", name, "");
    if (auto e = room.explore.find(name); e != room.explore.end()) {
        Session* es = e->second;
        if (c.session == es) detach(c);  // kept: the student may come back to it
        if (!closed) {
            release_explore(room, *es);  // left the class for good
        } else {
            post_message(*es, 0, json{{"type", "pause"}}, Role::solo);  // nobody steps an empty room's copy
        }
    }
    send_roster(room);
}

void SessionHub::release_explore(ClassRoom& room, Session& es) {
    // Whoever watches this copy (one student's session shown to the class) goes back to the
    // class session first, so no connection keeps a dropped session.
    auto t = class_sessions_.find(room.code);
    const std::vector<Client*> watching = es.clients;
    for (Client* c : watching) {
        detach(*c);
        if (t == class_sessions_.end()) continue;
        attach(*c, t->second, c->id == room.teacher ? Role::teacher : Role::viewer, 0);
        send_describe(*t->second, *c);
    }
    if (std::find_if(sessions_.begin(), sessions_.end(), [&](const auto& p) { return p.get() == &es; }) != sessions_.end())
        drop_session(&es);
}

void SessionHub::room_ended(const std::string& code) {
    auto it = rooms_.find(code);
    if (it == rooms_.end()) {
        if (records_) records_->close(code);
        return;
    }
    ClassRoom& room = it->second;
    auto t = class_sessions_.find(code);
    // Everyone back on the class session first, so the "ended" event reaches every student.
    if (Client* tc = room_client(room.teacher); tc && t != class_sessions_.end() && tc->session != t->second) {
        detach(*tc);
        attach(*tc, t->second, Role::teacher, 0);
    }
    for (auto [name, id] : room.online)
        if (Client* c = room_client(id)) {
            c->room.clear();
            c->name.clear();
            if (t != class_sessions_.end() && c->session != t->second) {
                detach(*c);
                attach(*c, t->second, Role::viewer, 0);
            }
        }
    std::vector<Session*> gone;
    for (auto& [name, s] : room.explore) gone.push_back(s);
    for (Session* s : gone) release_explore(room, *s);
    if (t != class_sessions_.end())
        for (Client* c : t->second->clients) c->room.clear();
    rooms_.erase(it);
    if (records_) {
        records_->log(code, "ended", "", "");
        records_->close(code);
    }
}

void SessionHub::post_message(Session& s, std::uint64_t client, const json& msg, Role role) {
    if (s.inbox.size() >= 64) return;  // a teacher repeating "pause all": the session has enough queued
    Pending p;
    p.msg = Controller::check_message(msg, role);
    p.client = client;
    p.role = role;
    p.bytes = 0;
    s.inbox.push_back(std::move(p));
    pump(s);
}

void SessionHub::follow_student(ClassRoom& room, Client& c, Session& target, Role role) {
    if (c.session != &target || c.role != role) {
        if (c.session == &target) {
            c.role = role;
        } else {
            detach(c);
            attach(c, &target, role, 0);
        }
    }
    describe_when_idle(target, c);
    (void)room;
}

void SessionHub::explore_student(ClassRoom& room, Client& c, const json& load) {
    Session* es = nullptr;
    if (auto e = room.explore.find(c.name); e != room.explore.end()) {
        es = e->second;
    } else {
        if (sessions_.size() >= opt_.max_sessions) {
            error(c, "limit", "", "the server runs its limit of " + std::to_string(opt_.max_sessions) +
                                      " sessions; you keep following the teacher's session");
            if (Client* t = room_client(room.teacher))
                error(*t, "limit", "", c.name + " cannot explore: the server runs its limit of " +
                                           std::to_string(opt_.max_sessions) + " sessions (--max-sessions)");
            return;
        }
        es = new_session("", 0);
        es->last_tick_s = last_expiry_check_s_;
        es->explore_of = room.code;
        es->explorer = c.name;
        room.explore[c.name] = es;
    }
    detach(c);
    attach(c, es, Role::solo, 0);
    send_class_state(room, c, "solo");
    post_message(*es, c.id, load, Role::solo);
}

void SessionHub::set_mode(ClassRoom& room, ClassRoom::Mode mode, const std::string& shown, Client* teacher, const json* req) {
    auto t = class_sessions_.find(room.code);
    if (t == class_sessions_.end()) return;
    Session* ts = t->second;
    const ClassRoom::Mode before = room.mode;
    room.mode = mode;
    room.shown = mode == ClassRoom::Mode::show ? shown : "";
    if (records_) records_->log(room.code, "mode", "", std::string(mode_name(mode)) + (shown.empty() ? "" : " " + shown));
    if (!opt_.quiet) log_line("class", room.code + " mode " + mode_name(mode));
    std::vector<std::pair<std::string, std::uint64_t>> online(room.online.begin(), room.online.end());
    if (mode == ClassRoom::Mode::follow) {
        // Bring everyone back: students watch the teacher's session, their copies are dropped.
        for (auto& [name, id] : online)
            if (Client* c = room_client(id)) {
                follow_student(room, *c, *ts, Role::viewer);
                send_class_state(room, *c, "viewer");
            }
        if (teacher && teacher->session != ts) {
            detach(*teacher);
            attach(*teacher, ts, Role::teacher, 0);
            send_describe(*ts, *teacher);
        }
        std::vector<Session*> gone;
        for (auto& [name, s] : room.explore) gone.push_back(s);
        for (Session* s : gone) release_explore(room, *s);
        room.explore.clear();
        room.rows.clear();
        room.last_edit.clear();
    } else if (mode == ClassRoom::Mode::show) {
        Session* es = room.explore.at(shown);
        for (auto& [name, id] : online)
            if (Client* c = room_client(id)) {
                follow_student(room, *c, *es, name == shown ? Role::solo : Role::viewer);
                send_class_state(room, *c, name == shown ? "solo" : "viewer");
            }
        if (teacher) {
            follow_student(room, *teacher, *es, Role::viewer);
        }
    } else if (before == ClassRoom::Mode::show) {
        // From showing one student back to everyone exploring their own copy.
        for (auto& [name, id] : online)
            if (Client* c = room_client(id)) {
                if (auto e = room.explore.find(name); e != room.explore.end()) {
                    follow_student(room, *c, *e->second, Role::solo);
                    send_class_state(room, *c, "solo");
                }
            }
        if (teacher && teacher->session != ts) {
            detach(*teacher);
            attach(*teacher, ts, Role::teacher, 0);
            send_describe(*ts, *teacher);
        }
    } else {
        // Explore (again): every connected student gets a copy of the teacher's scene, as it is now.
        const std::string code = room.code;
        when_idle(*ts, [this, code, ts, online] {
            auto r = rooms_.find(code);
            if (r == rooms_.end() || !ts->controller->loaded()) return;
            const json load = {{"type", "load"}, {"scene", scene_to_json(ts->controller->simulation()->spec())},
                               {"play", ts->controller->status() == SessionStatus::playing}};
            for (auto& [name, id] : online) {
                Client* c = room_client(id);
                if (c && c->room == code && c->name == name) explore_student(r->second, *c, load);
            }
            send_roster(r->second);
        });
    }
    if (teacher) {
        json e = {{"type", "class"}, {"code", room.code}, {"role", "teacher"}, {"mode", mode_name(mode)},
                  {"viewers", viewers_of(*ts)}};
        if (mode == ClassRoom::Mode::show) e["shown"] = shown;
        if (req) e["req"] = *req;
        teacher->send_text(event_text(e));
    }
    send_roster(room);
    room.next_table_s = 0;
}

void SessionHub::handle_room_message(Client& c, const Message& m, double now_s) {
    const json& msg = m.msg;
    const std::string_view type = m.kind->type;
    const json* req = m.req();
    if (type == "handin") {
        auto r = rooms_.find(c.room);
        if (c.room.empty() || r == rooms_.end())
            return error(c, "invalid", "/type", "hand in from a class: join it with a name first ({\"type\":\"join\",\"class\":CODE,\"name\":NAME})", req);
        return handin(c, r->second, m);
    }
    ClassRoom* room = nullptr;
    for (auto& [code, r] : rooms_)
        if (r.teacher == c.id) room = &r;
    if (!room) return error(c, "forbidden", "/type", "\"" + std::string(type) + "\" is for the teacher of a class (host it first)", req);
    auto t = class_sessions_.find(room->code);
    if (t == class_sessions_.end()) return error(c, "not_found", "/class", "class " + room->code + " has no session", req);
    Session* ts = t->second;
    if (type == "class_mode") {
        const std::string mode = msg.contains("mode") && msg["mode"].is_string() ? msg["mode"].get<std::string>() : "";
        if (mode != "follow" && mode != "explore")
            return error(c, "invalid", "/mode", "/mode: required, \"follow\" or \"explore\"", req);
        if (mode == "explore" && !ts->busy && !ts->controller->loaded())
            return error(c, "not_loaded", "", "load a lesson or scene before the students explore it", req);
        return set_mode(*room, mode == "explore" ? ClassRoom::Mode::explore : ClassRoom::Mode::follow, "", &c, req);
    }
    if (type == "class_show") {
        if (!msg.contains("name") || msg["name"].is_null()) {
            if (room->mode != ClassRoom::Mode::show) return send_class_state(*room, c, "teacher");
            return set_mode(*room, ClassRoom::Mode::explore, "", &c, req);
        }
        if (!msg["name"].is_string()) return error(c, "invalid", "/name", "/name: a student's name, or null", req);
        const std::string name = msg["name"].get<std::string>();
        if (!room->explore.count(name))
            return error(c, "not_found", "/name", "/name: no exploring student \"" + name.substr(0, 64) + "\"", req);
        return set_mode(*room, ClassRoom::Mode::show, name, &c, req);
    }
    if (type == "class_pause") {
        post_message(*ts, 0, json{{"type", "pause"}}, Role::teacher);
        for (auto& [name, s] : room->explore) post_message(*s, 0, json{{"type", "pause"}}, Role::solo);
        if (records_) records_->log(room->code, "pause", "", "all sessions paused");
        json e = {{"type", "class"}, {"code", room->code}, {"role", "teacher"}, {"mode", mode_name(room->mode)},
                  {"viewers", viewers_of(*ts)}, {"paused", room->explore.size() + 1}};
        if (req) e["req"] = *req;
        return c.send_text(event_text(e));
    }
    if (type == "class_push") {
        if (records_) records_->log(room->code, "push", "", "the teacher's scene to every student");
        if (room->mode == ClassRoom::Mode::follow) return send_class_state(*room, c, "teacher");
        if (room->mode == ClassRoom::Mode::show) set_mode(*room, ClassRoom::Mode::explore, "", &c, nullptr);
        return set_mode(*room, ClassRoom::Mode::explore, "", &c, req);
    }
    (void)now_s;
    return error(c, "unknown_type", "/type", "unknown class message", req);
}

void SessionHub::room_observe(Session& s, const Reply& r) {
    const std::string& code = !s.explore_of.empty() ? s.explore_of : s.class_code;
    if (code.empty() || !records_) return;
    for (const auto& e : r.broadcast) {
        const std::string type = e.value("type", std::string());
        if (type != "edited" && !(type == "loaded" && e.value("reason", "") == "load")) continue;
        std::string detail;
        if (type == "edited") detail = e.value("edits", json::array()).dump(-1, ' ', false, json::error_handler_t::replace);
        else if (e.contains("source") && e["source"].contains("lesson")) detail = e["source"]["lesson"].get<std::string>();
        else detail = "scene " + e.value("name", std::string());
        records_->log(code, type == "edited" ? "edit" : "load", s.explorer, std::move(detail));
        if (type == "edited" && !s.explore_of.empty())
            if (auto room = rooms_.find(code); room != rooms_.end()) {
                json edits = e.value("edits", json::array());
                if (edits.dump().size() > 2000) edits = json("(" + std::to_string(edits.size()) + " edits)");
                room->second.last_edit[s.explorer] = std::move(edits);
            }
    }
}

json SessionHub::student_row(ClassRoom& room, const std::string& name) {
    json row = {{"name", name}, {"connected", room.online.count(name) > 0}};
    auto e = room.explore.find(name);
    if (e == room.explore.end()) return row;
    Session& s = *e->second;
    if (s.busy) {
        auto old = room.rows.find(name);
        return old != room.rows.end() ? old->second : row;
    }
    const Controller& ctl = *s.controller;
    row["status"] = ctl.status() == SessionStatus::playing ? "playing" : ctl.status() == SessionStatus::paused ? "paused"
                    : ctl.status() == SessionStatus::unstable ? "unstable" : "empty";
    if (const Simulation* sim = ctl.simulation()) {
        const auto& k = sim->model().spring_k;
        row["t"] = sim->state().t;
        row["steps"] = sim->steps_taken();
        row["dt"] = sim->dt();
        row["integrator"] = sim->spec().integrator.name;
        if (!k.empty()) {
            row["k_min"] = *std::min_element(k.begin(), k.end());
            row["k_max"] = *std::max_element(k.begin(), k.end());
        }
        row["energy"] = sim->diagnostics().total;
        row["hash"] = hash_hex(sim->hash());
        row["revision"] = sim->revision();
        row["particles"] = sim->model().n;
    }
    if (auto le = room.last_edit.find(name); le != room.last_edit.end()) row["last_edit"] = le->second;
    room.rows[name] = row;
    return row;
}

void SessionHub::room_tick(double now_s) {
    for (auto it = rooms_.begin(); it != rooms_.end();) {
        ClassRoom& room = it->second;
        if (room.mode != ClassRoom::Mode::follow && room.teacher && now_s >= room.next_table_s) {
            room.next_table_s = now_s + table_period_s;
            if (Client* t = room_client(room.teacher)) {
                json rows = json::array();
                for (const auto& st : room.roster.students)
                    if (room.explore.count(st.name)) rows.push_back(student_row(room, st.name));
                t->send_text(event_text(json{{"type", "students"}, {"code", room.code}, {"mode", mode_name(room.mode)},
                                             {"students", std::move(rows)}}));
            }
        }
        // A class gone without a session (nobody ever loaded it, everyone left): forget its room.
        if (!class_sessions_.count(it->first) && room.online.empty() && room.teacher == 0 && room.explore.empty())
            it = rooms_.erase(it);
        else
            ++it;
    }
}

}  // namespace hooke::server
