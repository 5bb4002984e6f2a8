// Class sessions in the class store (server/class_store.cpp): each second the hub looks at every
// class session its worker is not using; one whose scene changed (a load, an edit, a reset: a new
// model or revision) is saved now, one that only ran on is saved every --class-save-seconds, one
// that stands still is not saved again. The state is serialised here, on the io thread (the
// Controller is not thread-safe), and written by the store's thread. After a restart,
// restore_class() rebuilds a class's session at its last saved state, paused. The roster is saved
// whenever it changed (a new student, a join or a disconnect), and restored with every student
// not connected; the hand-ins' and activity log's retention is checked on the same clock.
#include <chrono>

#include <nlohmann/json.hpp>

#include "class_store.hpp"
#include "hooke/json_guard.hpp"
#include "log.hpp"
#include "roster.hpp"
#include "session_hub.hpp"

namespace hooke::server {

using nlohmann::json;

namespace {
long long epoch_ms_now() {
    using namespace std::chrono;
    return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}
}  // namespace

void SessionHub::persist_classes(double now_s) {
    if (records_) records_->purge(std::chrono::system_clock::now());
    if (!store_) return;
    persist_rosters();
    for (auto& p : sessions_) {
        Session& s = *p;
        if (s.class_code.empty() || s.busy) continue;
        const Simulation* sim = s.controller->simulation();
        const bool someone = !s.clients.empty();
        if (!sim) {
            if (someone && now_s - s.saved_s >= opt_.class_save_seconds) {
                s.saved_s = now_s;
                store_->save_state(s.class_code, std::string(), epoch_ms_now());
            }
            continue;
        }
        const bool changed = sim != s.saved_sim || sim->revision() != s.saved_revision;
        const bool due = now_s - s.saved_s >= opt_.class_save_seconds;
        const bool ran = sim->state().t != s.saved_t;
        if (!changed && !(ran && due)) {
            if (someone && due) {  // nothing new to save but the activity (the idle clock)
                s.saved_s = now_s;
                store_->save_state(s.class_code, std::string(), epoch_ms_now());
            }
            continue;
        }
        s.saved_s = now_s;
        s.saved_sim = sim;
        s.saved_revision = sim->revision();
        s.saved_t = sim->state().t;
        std::string text = event_text(s.controller->saved());
        if (text.size() > opt_.max_class_state_bytes) {
            if (!opt_.quiet)
                log_line("class", s.class_code + " state of " + std::to_string(text.size()) +
                                      " bytes exceeds --max-class-state-bytes; not saved");
            text.clear();
        }
        store_->save_state(s.class_code, std::move(text), someone ? epoch_ms_now() : 0);
    }
}

void SessionHub::persist_rosters() {
    for (auto& [code, room] : rooms_) {
        if (!class_sessions_.count(code)) continue;
        json list = json::array();
        for (const auto& st : room.roster.students)
            list.push_back({{"name", st.name}, {"joined_ms", st.joined_ms}, {"last_seen_ms", st.last_seen_ms}});
        std::string text = list.dump();
        if (text == room.saved_roster) continue;
        room.saved_roster = text;
        store_->save_roster(code, std::move(text));
    }
}

std::string SessionHub::restore_roster(const std::string& code, const std::string& roster_json) {
    json list;
    try {
        list = parse_json_guarded(roster_json, opt_.max_class_state_bytes);
    } catch (const std::exception& e) {
        return std::string("roster refused: ") + e.what();
    }
    if (!list.is_array()) return "roster refused: not a JSON array";
    ClassRoom& room = rooms_[code];
    room.code = code;
    const std::size_t max_entries = 2 * std::max<std::size_t>(1, opt_.max_viewers);
    std::string problems;
    auto refuse = [&](std::size_t i, const std::string& why) {
        if (problems.size() < 400) problems += (problems.empty() ? "" : "; ") + ("/roster/" + std::to_string(i) + ": " + why);
    };
    for (std::size_t i = 0; i < list.size(); ++i) {
        const json& e = list[i];
        std::string name;
        std::int64_t joined = 0, seen = 0;
        if (e.is_string()) {
            name = e.get<std::string>();
        } else if (e.is_object() && e.contains("name") && e["name"].is_string()) {
            name = e["name"].get<std::string>();
            for (const char* key : {"joined_ms", "last_seen_ms"})
                if (e.contains(key) && !e[key].is_number_integer()) {
                    refuse(i, std::string(key) + " must be an integer");
                    name.clear();
                }
            if (name.empty()) continue;
            joined = e.value("joined_ms", std::int64_t{0});
            seen = e.value("last_seen_ms", joined);
        } else {
            refuse(i, "must be a name or {\"name\", \"joined_ms\", \"last_seen_ms\"}");
            continue;
        }
        const std::string given = name;
        if (auto why = validate_display_name(name)) {
            refuse(i, *why);
            continue;
        }
        if (name != given) {
            refuse(i, "/name: has leading or trailing spaces");
            continue;
        }
        if (room.roster.find(name)) {
            refuse(i, "/name: \"" + name + "\" appears twice");
            continue;
        }
        if (room.roster.students.size() >= max_entries) {
            refuse(i, "more than " + std::to_string(max_entries) + " students (2 x --max-viewers)");
            break;
        }
        room.roster.students.push_back(RosterEntry{name, false, joined, seen});
    }
    json saved = json::array();
    for (const auto& st : room.roster.students)
        saved.push_back({{"name", st.name}, {"joined_ms", st.joined_ms}, {"last_seen_ms", st.last_seen_ms}});
    room.saved_roster = saved.dump();
    return problems.empty() ? "" : "roster entries refused: " + problems;
}

std::string SessionHub::restore_class(const std::string& code, const std::string& saved_json) {
    if (class_sessions_.count(code)) return "the class already has a session";
    if (sessions_.size() >= opt_.max_sessions) return "the server runs its limit of sessions";
    Session* s = new_session(code, 0);
    if (saved_json.empty()) return "";
    json doc;
    try {
        doc = parse_json_guarded(saved_json, opt_.max_class_state_bytes);
    } catch (const std::exception& e) {
        return std::string("saved state rejected: ") + e.what() + "; the class starts empty";
    }
    Reply r = s->controller->restore_saved(doc);
    for (const auto& e : r.reply)
        if (e.value("type", std::string()) == "error")
            return "saved state rejected: " + e.value("message", std::string("invalid")) + "; the class starts empty";
    if (const Simulation* sim = s->controller->simulation()) {
        s->saved_sim = sim;  // what the store holds already
        s->saved_revision = sim->revision();
        s->saved_t = sim->state().t;
    }
    return "";
}

}  // namespace hooke::server
