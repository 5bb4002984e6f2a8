// hooke::Controller: the protocol state machine (docs/protocol.md). Messages are validated field by
// field (errors name a JSON pointer into the message); the core's SceneError pointers are prefixed
// with the field that carried the scene or edit ("/scene", "/edit/2").
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/json_guard.hpp"
#include "hooke/lesson.hpp"
#include "protocol/fields.hpp"

namespace hooke {

using nlohmann::json;
using protocol::MessageError;
using protocol::check_fields;

namespace {

/// Rethrow a core rejection as a message error whose pointers are relative to the message.
[[noreturn]] void rethrow_scene_error(const SceneError& e, const std::string& prefix, const char* code = "invalid") {
    json issues = json::array();
    for (const Issue& i : e.issues()) issues.push_back({{"pointer", prefix + i.pointer}, {"message", i.message}});
    const std::string first_ptr = e.issues().empty() ? prefix : prefix + e.issues().front().pointer;
    const std::string first_msg = e.issues().empty() ? std::string(e.what()) : e.issues().front().message;
    MessageError err(code, first_ptr, first_msg);
    err.issues = std::move(issues);
    throw err;
}

/// Count check before parsing, so an oversized scene gets the "limit" code, not a parse error.
void check_scene_size(const json& doc, const std::string& prefix, const Limits& lim) {
    if (!doc.is_object()) return;
    auto count = [&](const char* key, std::size_t max) {
        auto it = doc.find(key);
        if (it != doc.end() && it->is_array() && it->size() > max)
            throw MessageError("limit", prefix + "/" + key,
                               "at most " + std::to_string(max) + " " + key + " per scene, got " +
                                   std::to_string(it->size()));
    };
    count("particles", lim.max_particles);
    count("springs", lim.max_springs);
    count("planes", lim.max_planes);
}

/// The title of lesson.json (the lesson's id when it has none or it is not valid).
std::string lesson_title(const LessonFiles& f) {
    if (f.lesson_json.empty()) return f.id;
    try {
        return parse_lesson(f.lesson_json, f.id).title;
    } catch (const LessonError&) {
        return f.id;
    }
}

json blowup_event(const BlowUp& b) {
    return json{{"type", "blowup"}, {"t_detected", b.t_detected}, {"t_good", b.t_good}, {"h", b.h},
                {"omega_max", b.omega_max}, {"stable_dt", b.stable_dt}, {"reason", b.reason},
                {"message", b.message}, {"code", b.code}, {"reason_code", b.reason_code},
                {"params", Controller::message_params_json(b.params)}};
}

/// Longest accepted "req", as JSON text [characters].
constexpr std::size_t max_req_chars = 64;

constexpr unsigned solo_teacher = role_bit(Role::solo) | role_bit(Role::teacher);

bool same_planes(const std::vector<Plane>& a, const std::vector<Plane>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].point != b[i].point || a[i].normal != b[i].normal || a[i].reach != b[i].reach ||
            a[i].strength != b[i].strength || a[i].friction != b[i].friction || a[i].damping != b[i].damping)
            return false;
    return true;
}

}  // namespace

/// A row of the message table and the member function that runs it.
struct Controller::Route {
    MessageType info;
    Reply (Controller::*run)(const json& msg, Role role);
};

const std::vector<Controller::Route>& Controller::routes() {
    // type, fields besides type/req, roles, transport, cheap, needs_session; handler
    static const std::vector<Route> table = {
        {{"hello", {"protocol"}, all_roles, false, true, false}, &Controller::on_hello},
        {{"load", {"lesson", "scene", "play"}, solo_teacher}, &Controller::on_load},
        {{"play", {}, solo_teacher, false, true}, &Controller::on_play},
        {{"pause", {}, solo_teacher, false, true}, &Controller::on_pause},
        {{"step", {"n"}, solo_teacher, false, true}, &Controller::on_step},
        {{"reset", {}, solo_teacher}, &Controller::on_reset},
        {{"set_rate", {"rate"}, solo_teacher, false, true}, &Controller::on_set_rate},
        {{"edit", {"edit"}, solo_teacher}, &Controller::on_edit},
        {{"set_dt", {"dt"}, solo_teacher}, &Controller::on_set_shorthand},
        {{"set_integrator", {"name"}, solo_teacher}, &Controller::on_set_shorthand},
        {{"snapshot", {"name"}, solo_teacher}, &Controller::on_snapshot},
        {{"restore", {"name"}, solo_teacher}, &Controller::on_restore},
        {{"subscribe", {"rate_hz", "strains"}, all_roles, false, true, false}, &Controller::on_subscribe},
        {{"get_scene", {}, all_roles}, &Controller::on_get_scene},
        {{"advise", {}, solo_teacher}, &Controller::on_advise},
        {{"ping", {"t"}, all_roles, false, true, false}, &Controller::on_ping},
        {{"grab", {"particle", "target", "k", "c"}, solo_teacher}, &Controller::on_grab},
        {{"drag", {"target"}, solo_teacher, false, true}, &Controller::on_drag},
        {{"release", {}, solo_teacher}, &Controller::on_release},
        {{"measure", {"particle", "axis", "on"}, solo_teacher, false, true}, &Controller::on_measure},
        {{"history", {}, solo_teacher, false, true}, &Controller::on_history},
        {{"seek", {"t"}, solo_teacher}, &Controller::on_seek},
        {{"set_param", {"name", "value"}, solo_teacher}, &Controller::on_set_param},
        {{"watch", {"series"}, solo_teacher}, &Controller::on_watch},
        {{"strobe", {"on", "hz"}, solo_teacher}, &Controller::on_strobe},
        // Class mode runs in the server's hub; a Controller alone (the worker) answers "unsupported".
        {{"host", {"class", "token"}, all_roles, true}, &Controller::on_class_message},
        {{"join", {"class", "name"}, all_roles, true}, &Controller::on_class_message},
        {{"leave", {}, all_roles, true}, &Controller::on_class_message},
        // The teacher's class controls (the hub checks the sender is the class's teacher: while
        // one student's session is shown the teacher watches it as a viewer).
        {{"class_mode", {"mode"}, all_roles, true}, &Controller::on_class_message},
        {{"class_show", {"name"}, all_roles, true}, &Controller::on_class_message},
        {{"class_pause", {}, all_roles, true}, &Controller::on_class_message},
        {{"class_push", {}, all_roles, true}, &Controller::on_class_message},
        {{"handin", {"answer", "quantity", "value", "run"}, all_roles, true}, &Controller::on_class_message},
        {{"resume", {"token"}, all_roles, true}, &Controller::on_class_message},
    };
    return table;
}

const std::vector<MessageType>& Controller::message_types() {
    static const std::vector<MessageType> types = [] {
        std::vector<MessageType> out;
        for (const Route& r : routes()) out.push_back(r.info);
        return out;
    }();
    return types;
}

const json* Message::req() const {
    if (!msg.is_object()) return nullptr;
    auto it = msg.find("req");
    if (it == msg.end() || it->dump().size() > max_req_chars) return nullptr;
    return &*it;
}

std::string event_text(const json& event) { return event.dump(-1, ' ', false, json::error_handler_t::replace); }

Controller::Controller(ControllerLimits limits, LessonResolver lessons, std::string transport)
    : limits_(limits), lessons_(std::move(lessons)), transport_(std::move(transport)) {}
Controller::~Controller() = default;
Controller::Controller(Controller&&) noexcept = default;
Controller& Controller::operator=(Controller&&) noexcept = default;

void Controller::set_status(SessionStatus s, Reply& out) {
    if (s == status_) return;
    status_ = s;
    debt_ = 0;
    out.broadcast.push_back(status_event());
}

Message Controller::read_message(std::string_view text, Role role, std::size_t max_bytes) {
    Message m;
    m.role = role;
    if (text.size() > max_bytes) {
        m.error = error_event("too_large", "", "message of " + std::to_string(text.size()) +
                                                   " bytes exceeds the limit of " + std::to_string(max_bytes) + " bytes");
        return m;
    }
    json msg;
    try {
        msg = parse_json_guarded(text, max_bytes);
    } catch (const JsonInputError& e) {
        m.error = e.code == "bad_json" ? error_event("bad_json", "", "message is not valid JSON")
                                       : error_event(e.code, "", e.what());
        return m;
    }
    return check_message(std::move(msg), role);
}

Message Controller::check_message(json msg, Role role) {
    Message m;
    m.msg = std::move(msg);
    m.role = role;
    if (!m.msg.is_object()) {
        m.error = error_event("bad_json", "", "message must be a JSON object");
        return m;
    }
    if (auto it = m.msg.find("req"); it != m.msg.end() && it->dump().size() > max_req_chars) {
        m.error = error_event("invalid", "/req",
                              "/req: must be at most " + std::to_string(max_req_chars) + " characters of JSON");
        return m;
    }
    const json* req = m.req();
    try {
        auto t = m.msg.find("type");
        if (t == m.msg.end()) throw MessageError("invalid", "/type", "required");
        if (!t->is_string()) throw MessageError("invalid", "/type", "must be a string, got " + protocol::short_dump(*t));
        const std::string& type = t->get_ref<const std::string&>();
        const MessageType* kind = nullptr;
        for (const MessageType& k : message_types())
            if (k.type == type) kind = &k;
        if (!kind) throw MessageError("unknown_type", "/type", "unknown message type " + protocol::short_dump(type));
        if ((kind->roles & role_bit(role)) == 0)
            throw MessageError("read_only", "/type",
                               protocol::short_dump(type) + " is not allowed for a class viewer (read-only)");
        for (auto it = m.msg.begin(); it != m.msg.end(); ++it) {
            const std::string& key = it.key();
            if (key == "type" || key == "req") continue;
            if (std::find(kind->fields.begin(), kind->fields.end(), key) == kind->fields.end())
                throw MessageError("invalid", "/" + protocol::pointer_key(key), "unknown field");
        }
        m.kind = kind;
    } catch (const MessageError& e) {
        m.error = error_event(e.code, e.pointer, e.what(), req);
    }
    return m;
}

Reply Controller::handle(std::string_view text, Role role) {
    return handle(read_message(text, role, limits_.max_message_bytes));
}

Reply Controller::handle_parsed(json msg, Role role) { return handle(check_message(std::move(msg), role)); }

Reply Controller::handle(Message m) {
    Reply out;
    if (!m.ok()) {
        out.reply.push_back(std::move(m.error));
        return out;
    }
    const json* req = m.req();
    const Route* route = nullptr;
    for (const Route& r : routes())
        if (r.info.type == m.kind->type) route = &r;
    try {
        out = dispatch(*route, m.msg, m.role);
    } catch (const MessageError& e) {
        json ev = error_event(e.code, e.pointer, e.what(), req);
        if (!e.issues.empty()) ev["issues"] = e.issues;
        out = Reply{};
        out.reply.push_back(std::move(ev));
        return out;
    } catch (const SceneError& e) {
        out = Reply{};
        out.reply.push_back(error_event("invalid", e.issues().empty() ? "" : e.issues().front().pointer, e.what(), req));
        return out;
    } catch (const std::exception& e) {
        out = Reply{};
        out.reply.push_back(error_event("invalid", "", e.what(), req));
        return out;
    }
    // Echo the request id on the events that answer the sender.
    if (req)
        for (auto& e : out.reply) e["req"] = *req;
    return out;
}

Reply Controller::dispatch(const Route& route, const json& msg, Role role) { return (this->*route.run)(msg, role); }

void Controller::need_scene() const {
    if (!sim_) throw MessageError("not_loaded", "/type", "no scene loaded: send \"load\" first");
}

void Controller::need_stable() const {
    if (status_ == SessionStatus::unstable)
        throw MessageError("invalid", "/type",
                           "the run is unstable: change dt or the model (edit), restore a snapshot, or reset");
}

Reply Controller::on_hello(const json& msg, Role role) {
    protocol::get_integer(msg, "protocol", 1, 1, 1);
    Reply out;
    out.reply.push_back(hello(role));
    return out;
}

Reply Controller::on_load(const json& msg, Role) { return do_load(msg); }

Reply Controller::on_play(const json&, Role) {
    need_scene();
    need_stable();
    Reply out;
    set_status(SessionStatus::playing, out);
    return out;
}

Reply Controller::on_pause(const json&, Role) {
    need_scene();
    pending_steps_ = 0;
    Reply out;
    if (status_ == SessionStatus::playing) set_status(SessionStatus::paused, out);
    return out;
}

Reply Controller::on_step(const json& msg, Role) {
    const auto n = protocol::get_integer(msg, "n", 1, static_cast<long long>(limits_.max_step_n), 1);
    need_scene();
    need_stable();
    Reply out;
    set_status(SessionStatus::paused, out);
    if (limits_.defer_steps) {
        // Taken by advance() within the transport's per-tick budget; the frame follows the last.
        pending_steps_ = std::min<std::size_t>(pending_steps_ + static_cast<std::size_t>(n), limits_.max_step_n);
    } else {
        step_strobed(static_cast<std::size_t>(n));
        if (sim_->status() == RunStatus::unstable) {
            out.broadcast.push_back(blowup_event(*sim_->blowup()));
            set_status(SessionStatus::unstable, out);
        }
        record_history();
        out.frame = true;
    }
    return out;
}

Reply Controller::on_reset(const json&, Role) {
    need_scene();
    sim_->reset();
    sim_->clear_blowup();
    return restarted("reset", SessionStatus::paused, false);
}

Reply Controller::restarted(const char* reason, SessionStatus status, bool with_advisor) {
    status_ = status;
    debt_ = 0;
    pending_steps_ = 0;
    apply_readouts();
    refresh_advisor();
    // a load or reset starts a new history; a restore keeps it (its next entry drops the later ones)
    if (std::string_view(reason) != "restore") clear_history();
    record_history();
    Reply out;
    out.broadcast.push_back(loaded_event(reason));
    out.broadcast.push_back(status_event());
    if (with_advisor) out.broadcast.push_back(advisor_event());
    out.frame = true;
    return out;
}

Reply Controller::on_set_rate(const json& msg, Role) {
    rate_ = protocol::get_number(msg, "rate", limits_.min_rate, limits_.max_rate);
    debt_ = 0;
    Reply out;
    out.broadcast.push_back(status_event());
    return out;
}

Reply Controller::on_edit(const json& msg, Role) {
    need_scene();
    auto it = msg.find("edit");
    if (it == msg.end()) throw MessageError("invalid", "/edit", "required");
    if (it->is_array()) {
        if (it->empty() || it->size() > 1000)
            throw MessageError("invalid", "/edit", "must hold 1 to 1000 edits, got " + std::to_string(it->size()));
        return do_edit(*it, "/edit", true);
    }
    return do_edit(json::array({*it}), "/edit", false);
}

Reply Controller::on_set_shorthand(const json& msg, Role) {
    // "set_dt" and "set_integrator": the edit of the same name with the message's one field.
    const std::string& type = msg["type"].get_ref<const std::string&>();
    need_scene();
    const char* key = type == "set_dt" ? "dt" : "name";
    if (!msg.contains(key)) throw MessageError("invalid", std::string("/") + key, "required");
    json edit = {{"op", type}, {key, msg[key]}};
    return do_edit(json::array({edit}), "", false);
}

Reply Controller::on_snapshot(const json& msg, Role) {
    need_scene();
    const std::string name = protocol::get_string(msg, "name", 64, std::string("default"));
    if (snapshots_.count(name) == 0) {
        snapshot_order_.push_back(name);
        while (snapshot_order_.size() > limits_.max_snapshots) {
            snapshots_.erase(snapshot_order_.front());
            snapshot_order_.pop_front();
        }
    }
    snapshots_.insert_or_assign(name, sim_->snapshot());
    Reply out;
    out.reply.push_back(json{{"type", "snapshot"}, {"name", name}, {"t", sim_->state().t},
                             {"revision", sim_->revision()},
                             {"names", json(std::vector<std::string>(snapshot_order_.begin(), snapshot_order_.end()))}});
    return out;
}

Reply Controller::on_restore(const json& msg, Role) {
    need_scene();
    const std::string name = protocol::get_string(msg, "name", 64, std::string("default"));
    auto it = snapshots_.find(name);
    if (it == snapshots_.end()) throw MessageError("not_found", "/name", "no snapshot named \"" + name + "\"");
    sim_->restore(it->second);
    sim_->clear_blowup();
    return restarted("restore", SessionStatus::paused, true);
}

Reply Controller::on_subscribe(const json& msg, Role) {
    Subscription s;
    s.rate_hz = protocol::get_number(msg, "rate_hz", 0, limits_.max_frame_hz, 30.0);
    s.strains = protocol::get_bool(msg, "strains", false);
    Reply out;
    out.subscribe = s;
    out.reply.push_back(json{{"type", "subscribed"}, {"rate_hz", s.rate_hz}, {"strains", s.strains}});
    return out;
}

Reply Controller::on_get_scene(const json&, Role) {
    need_scene();
    Reply out;
    out.reply.push_back(json{{"type", "scene"}, {"scene", scene_to_json(sim_->spec())}});
    return out;
}

Reply Controller::on_advise(const json&, Role) {
    need_scene();
    refresh_advisor();  // at the current geometry
    Reply out;
    out.reply.push_back(advisor_event());
    return out;
}

Reply Controller::on_ping(const json& msg, Role) {
    const double t = protocol::get_number(msg, "t", -1e300, 1e300, 0.0);
    Reply out;
    out.reply.push_back(json{{"type", "pong"}, {"t", t}});
    return out;
}

Reply Controller::on_class_message(const json& msg, Role) {
    throw MessageError("unsupported", "/type",
                       "\"" + msg["type"].get<std::string>() + "\" needs the class server; this " + transport_ +
                           " runs a private session");
}

Reply Controller::do_load(const json& msg) {
    const bool has_lesson = msg.contains("lesson"), has_scene = msg.contains("scene");
    if (has_lesson == has_scene) throw MessageError("invalid", "", "give exactly one of \"lesson\" or \"scene\"");
    const bool play = protocol::get_bool(msg, "play", false);
    SceneSpec spec;
    std::string lesson_id, title, lesson_json;
    if (has_lesson) {
        lesson_id = protocol::get_string(msg, "lesson", 128);
        std::optional<LessonFiles> files;
        if (lessons_) files = lessons_(lesson_id);
        if (!files) throw MessageError("not_found", "/lesson", "no lesson \"" + lesson_id + "\"");
        json doc;
        try {
            doc = parse_json_guarded(files->scene_json, json_no_size_limit);
        } catch (const JsonInputError& e) {
            throw MessageError("invalid", "/lesson", std::string("lesson scene.json: ") + e.what());
        }
        check_scene_size(doc, "/lesson", limits_.scene);
        try {
            spec = parse_scene_json(doc, limits_.scene);
        } catch (const SceneError& e) {
            rethrow_scene_error(e, "/lesson");
        }
        title = lesson_title(*files);
        lesson_json = files->lesson_json;
    } else {
        const json& s = msg["scene"];
        json parsed;
        const json* doc = &s;
        if (s.is_string()) {
            try {
                parsed = parse_json_guarded(s.get<std::string>(), limits_.max_message_bytes);
            } catch (const JsonInputError& e) {
                if (e.code == "bad_json") throw MessageError("invalid", "/scene", "scene text is not valid JSON");
                throw MessageError(e.code, "/scene", std::string("scene text: ") + e.what());
            }
            doc = &parsed;
        }
        if (!doc->is_object()) throw MessageError("invalid", "/scene", "must be a scene object");
        check_scene_size(*doc, "/scene", limits_.scene);
        try {
            spec = parse_scene_json(*doc, limits_.scene);
        } catch (const SceneError& e) {
            rethrow_scene_error(e, "/scene");
        }
    }
    std::unique_ptr<Simulation> sim;
    try {
        sim = std::make_unique<Simulation>(std::move(spec), limits_.scene);
    } catch (const SceneError& e) {
        rethrow_scene_error(e, has_lesson ? "/lesson" : "/scene");
    }
    sim_ = std::move(sim);
    lesson_id_ = lesson_id;
    lesson_title_ = title;
    adopt_lesson(lesson_json);
    const bool had_watch = !watch_.empty();
    watch_.clear();
    snapshots_.clear();
    snapshot_order_.clear();
    behind_ = false;
    Reply out = restarted("load", play ? SessionStatus::playing : SessionStatus::paused, true);
    if (had_watch) out.broadcast.push_back(watching_event());
    return out;
}

Reply Controller::do_edit(const json& edits, const std::string& prefix, bool is_array) {
    const Model& before = sim_->model();
    const std::vector<std::string> ids_before = before.ids, spring_ids_before = before.spring_ids;
    const std::size_t springs_before = before.n_springs(), free_before = before.n_free;
    const std::vector<Plane> planes_before = before.planes;
    const Snapshot undo = sim_->snapshot();
    for (std::size_t i = 0; i < edits.size(); ++i) {
        const std::string where = is_array ? prefix + "/" + std::to_string(i) : prefix;
        const json& e = edits[i];
        if (!e.is_object()) {
            if (i > 0) sim_->restore(undo);
            throw MessageError("invalid", where.empty() ? "" : where, "an edit must be a JSON object");
        }
        try {
            sim_->apply_edit(e);
        } catch (const SceneError& err) {
            if (i > 0) sim_->restore(undo);
            rethrow_scene_error(err, where);
        } catch (const std::exception& err) {
            if (i > 0) sim_->restore(undo);
            throw MessageError("invalid", where, err.what());
        }
    }
    const Model& after = sim_->model();
    const bool structural = after.ids != ids_before || after.n_springs() != springs_before ||
                            after.n_free != free_before || after.spring_ids != spring_ids_before ||
                            !same_planes(after.planes, planes_before);  // a plane edit: the page redraws its floors
    Reply out;
    if (status_ == SessionStatus::unstable || sim_->status() == RunStatus::unstable) {
        sim_->clear_blowup();
        set_status(SessionStatus::paused, out);
    }
    refresh_advisor();
    record_history();
    out.broadcast.insert(out.broadcast.begin(),
                         json{{"type", "edited"}, {"edits", edits}, {"revision", sim_->revision()},
                              {"values", sim_->edited_values(edits)}});
    if (structural) out.broadcast.insert(out.broadcast.begin() + 1, loaded_event("edit"));
    out.broadcast.push_back(advisor_event());
    out.frame = true;
    return out;
}

Reply Controller::advance(double wall_seconds, std::size_t max_steps) {
    Reply out;
    if (sim_ && pending_steps_ > 0) {
        if (status_ != SessionStatus::paused) {
            pending_steps_ = 0;
        } else {
            const std::size_t cap = max_steps > 0 ? std::min(max_steps, limits_.max_steps_per_advance)
                                                  : limits_.max_steps_per_advance;
            const std::size_t n = std::min(pending_steps_, std::max<std::size_t>(cap, 1));
            step_strobed(n);
            pending_steps_ -= n;
            if (sim_->status() == RunStatus::unstable) {
                pending_steps_ = 0;
                out.broadcast.push_back(blowup_event(*sim_->blowup()));
                set_status(SessionStatus::unstable, out);
            }
            if (pending_steps_ == 0) {
                record_history();
                out.frame = true;
            }
            return out;
        }
    }
    if (!sim_ || status_ != SessionStatus::playing) return out;
    if (!(wall_seconds > 0) || !std::isfinite(wall_seconds)) return out;
    bool capped = false;
    if (wall_seconds > limits_.max_catchup_s) {
        wall_seconds = limits_.max_catchup_s;
        capped = true;
    }
    debt_ += wall_seconds * rate_;  // simulated time owed [s]
    // Steps the budget leaves out stay owed, up to max_catchup_s of wall time: a tick the transport
    // had to cut short (its share, a slow tick) is made up in the next ones; a machine that cannot
    // keep up drops the rest and runs slower than real time.
    const double max_debt = limits_.max_catchup_s * rate_;
    const std::size_t budget = max_steps > 0 ? std::min(max_steps, limits_.max_steps_per_advance)
                                             : limits_.max_steps_per_advance;
    if (!sim_->integrator().adaptive()) {
        const double want = std::floor(debt_ / sim_->dt());
        std::size_t n = 0;
        if (want > static_cast<double>(budget)) {
            n = budget;
            capped = true;
            debt_ = std::min(debt_ - static_cast<double>(n) * sim_->dt(), max_debt);
        } else {
            n = static_cast<std::size_t>(want);
            debt_ -= static_cast<double>(n) * sim_->dt();
        }
        if (n > 0) step_strobed(n);
    } else {
        const double target = sim_->state().t + debt_;
        std::size_t k = 0;
        while (sim_->state().t < target && k < budget && sim_->status() == RunStatus::ok) {
            step_strobed(1);
            ++k;
        }
        if (k == budget && sim_->state().t < target) {
            capped = true;
            debt_ = std::min(target - sim_->state().t, max_debt);
        } else {
            debt_ = target - sim_->state().t;
        }
    }
    history_wall_ += wall_seconds;
    if (history_wall_ * limits_.history_hz >= 1 - 1e-9) {
        history_wall_ = 0;
        record_history();
    }
    // `behind` with hysteresis: set at once, cleared after 1 s of keeping up, so it does not flap.
    if (capped) {
        since_capped_ = 0;
        if (!behind_) {
            behind_ = true;
            out.broadcast.push_back(status_event());
        }
    } else {
        since_capped_ += wall_seconds;
        if (behind_ && since_capped_ > 1.0) {
            behind_ = false;
            out.broadcast.push_back(status_event());
        }
    }
    // The advisor re-linearised during the run (the state moved far): the gauge follows.
    if (sim_->advice_revision() != advice_seen_ && sim_->status() == RunStatus::ok) {
        refresh_advisor();
        out.broadcast.push_back(advisor_event());
    }
    if (sim_->status() == RunStatus::unstable) {
        out.broadcast.push_back(blowup_event(*sim_->blowup()));
        set_status(SessionStatus::unstable, out);
        out.frame = true;
    }
    return out;
}

}  // namespace hooke
