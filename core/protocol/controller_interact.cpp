// The Controller's hands-on messages (docs/protocol.md): the user's drag spring (grab, drag,
// release), the live readouts (measure) and the history ring buffer (history, seek).
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "protocol/fields.hpp"

namespace hooke {

using nlohmann::json;
using protocol::MessageError;

namespace {
json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

/// A [x, y, z] field of finite numbers, with pointers to the bad entry.
Vec3 get_vec3(const json& msg, const char* key) {
    auto it = msg.find(key);
    const std::string ptr = std::string("/") + key;
    if (it == msg.end()) throw MessageError("invalid", ptr, "required ([x, y, z] in m)");
    if (!it->is_array() || it->size() != 3)
        throw MessageError("invalid", ptr, "must be [x, y, z] (3 numbers in m), got " + protocol::short_dump(*it));
    Vec3 v{};
    for (std::size_t i = 0; i < 3; ++i) {
        const json& c = (*it)[i];
        if (!c.is_number() || !std::isfinite(c.get<double>()))
            throw MessageError("invalid", ptr + "/" + std::to_string(i), "must be a finite number, got " + protocol::short_dump(c));
        v[i] = c.get<double>();
    }
    return v;
}

/// Rethrow a core rejection with its pointer (already relative to the message).
[[noreturn]] void rethrow(const SceneError& e) {
    const std::string ptr = e.issues().empty() ? "" : e.issues().front().pointer;
    const std::string msg = e.issues().empty() ? std::string(e.what()) : e.issues().front().message;
    throw MessageError("invalid", ptr, msg);
}

std::size_t state_bytes(const State& s) { return sizeof(State) + 8 * (s.x.size() + s.v.size()); }
}  // namespace

json Controller::drag_event(const char* action) const {
    json e = {{"type", "drag"}, {"action", action}, {"work", sim_->user_work()}};
    if (const auto& d = sim_->drag()) {
        const long p = sim_->model().index_of(d->id);
        const double m = p >= 0 ? sim_->model().mass[std::size_t(p)] : 0;
        const double omega = m > 0 ? std::sqrt(d->k / m) : 0;
        e["particle"] = d->id;
        e["index"] = p;
        e["target"] = json::array({d->target[0], d->target[1], d->target[2]});
        e["k"] = d->k;
        e["c"] = d->c;
        e["omega"] = omega;
        e["h_omega"] = sim_->dt() * omega;
    }
    return e;
}

Reply Controller::on_grab(const json& msg, Role) {
    need_scene();
    need_stable();
    const std::string id = protocol::get_string(msg, "particle", 128);
    const Vec3 target = get_vec3(msg, "target");
    std::optional<double> k, c;
    if (msg.contains("k")) k = protocol::get_number(msg, "k", 0, 1e300);
    if (msg.contains("c")) c = protocol::get_number(msg, "c", 0, 1e300);
    try {
        sim_->grab(id, target, k, c);
    } catch (const SceneError& e) {
        rethrow(e);
    }
    refresh_advisor();
    Reply out;
    out.broadcast.push_back(drag_event("grab"));
    out.broadcast.push_back(advisor_event());
    out.frame = true;
    return out;
}

Reply Controller::on_drag(const json& msg, Role) {
    need_scene();
    const Vec3 target = get_vec3(msg, "target");
    if (!sim_->drag()) throw MessageError("invalid", "/type", "nothing is grabbed: send \"grab\" first");
    try {
        sim_->drag_to(target);
    } catch (const SceneError& e) {
        rethrow(e);
    }
    Reply out;
    out.frame = true;
    return out;
}

Reply Controller::on_release(const json&, Role) {
    need_scene();
    Reply out;
    if (!sim_->drag()) return out;  // nothing held: nothing to do
    sim_->release();
    refresh_advisor();
    out.broadcast.push_back(drag_event("release"));
    out.broadcast.push_back(advisor_event());
    out.frame = true;
    return out;
}

void Controller::apply_readouts() {
    if (!sim_) return;
    const bool want = lesson_readouts_ || readouts_asked_;
    if (want && !readouts_on()) sim_->readouts().restart(sim_->model());
    sim_->enable_readouts(want);
    readouts_sim_ = sim_.get();
    readouts_live_ = want;
}

ReadoutValues Controller::readout_values() const {
    return readouts_on() ? sim_->readouts().values() : ReadoutValues{};
}

json Controller::readouts_event() const {
    const ReadoutValues r = readout_values();
    static const char* axes[] = {"x", "y", "z"};
    return json{{"type", "readouts"},
                {"t", sim_->state().t},
                {"on", readouts_on()},
                {"period", finite_or_null(r.period)},
                {"period_cycles", r.period_cycles},
                {"period_axis", r.period_axis >= 0 ? json(axes[r.period_axis]) : json(nullptr)},
                {"period_source", r.period_source},
                {"nutation_period", finite_or_null(r.nutation_period)},
                {"nutation_cycles", r.nutation_cycles},
                {"precession_rate", finite_or_null(r.precession_rate)}};
}

Reply Controller::on_measure(const json& msg, Role) {
    need_scene();
    readouts_asked_ = protocol::get_bool(msg, "on", true);
    if (!readouts_asked_) {
        apply_readouts();
        Reply out;
        out.reply.push_back(readouts_event());
        return out;
    }
    std::string particle;
    if (msg.contains("particle") && !msg["particle"].is_null()) {
        particle = protocol::get_string(msg, "particle", 128);
        if (!particle.empty() && sim_->model().index_of(particle) < 0)
            throw MessageError("not_found", "/particle", "no particle with id \"" + particle + "\"");
    }
    int axis = -1;
    if (msg.contains("axis") && !msg["axis"].is_null()) {
        const json& a = msg["axis"];
        if (a == "x") axis = 0;
        else if (a == "y") axis = 1;
        else if (a == "z") axis = 2;
        else if (a == "auto") axis = -1;
        else throw MessageError("invalid", "/axis", "must be \"x\", \"y\", \"z\" or \"auto\", got " + protocol::short_dump(a));
    }
    sim_->readouts().choose(particle, axis);
    sim_->readouts().restart(sim_->model());
    apply_readouts();
    Reply out;
    out.reply.push_back(readouts_event());
    return out;
}

void Controller::clear_history() {
    history_.clear();
    history_bytes_ = 0;
    history_wall_ = 0;
    history_spec_.reset();
    branch_t_.reset();
}

void Controller::record_history() {
    if (!sim_ || limits_.max_history_bytes == 0) return;
    const State& s = sim_->state();
    if (branch_t_) {  // resumed after a seek: the old future is gone
        const double tb = *branch_t_;
        while (!history_.empty() && history_.back().state.t > tb) {
            history_bytes_ -= history_.back().bytes;
            history_.pop_back();
        }
        branch_t_.reset();
    }
    while (!history_.empty() && history_.back().state.t >= s.t) {
        history_bytes_ -= history_.back().bytes;
        history_.pop_back();
    }
    std::size_t bytes = state_bytes(s) + sizeof(HistoryEntry);
    if (!history_spec_ || history_rev_ != sim_->revision()) {
        history_spec_ = std::make_shared<const SceneSpec>(sim_->spec());
        history_rev_ = sim_->revision();
        // a scene's size, roughly: what its particles and springs hold
        bytes += sizeof(SceneSpec) + 96 * sim_->spec().particles.size() + 64 * sim_->spec().springs.size();
    }
    history_.push_back(HistoryEntry{history_spec_, s, sim_->energy_reference(), sim_->user_work(), bytes});
    history_bytes_ += bytes;
    const auto max_entries = static_cast<std::size_t>(std::max(1.0, limits_.history_seconds * limits_.history_hz));
    while (history_.size() > 1 && (history_.size() > max_entries || history_bytes_ > limits_.max_history_bytes)) {
        history_bytes_ -= history_.front().bytes;
        history_.pop_front();
    }
}

json Controller::history_event() const {
    json times = json::array();
    for (const auto& e : history_) times.push_back(e.state.t);
    return json{{"type", "history"},
                {"count", history_.size()},
                {"t0", history_.empty() ? json(nullptr) : json(history_.front().state.t)},
                {"t1", history_.empty() ? json(nullptr) : json(history_.back().state.t)},
                {"t", sim_ ? json(sim_->state().t) : json(nullptr)},
                {"times", times},
                {"bytes", history_bytes_},
                {"max_bytes", limits_.max_history_bytes},
                {"max_entries", static_cast<std::size_t>(limits_.history_seconds * limits_.history_hz)}};
}

Reply Controller::on_history(const json&, Role) {
    need_scene();
    Reply out;
    out.reply.push_back(history_event());
    return out;
}

Reply Controller::on_seek(const json& msg, Role) {
    need_scene();
    const double t = protocol::get_number(msg, "t", -1e300, 1e300);
    if (history_.empty()) throw MessageError("not_found", "/t", "the history is empty");
    // the last entry at or before t (the first one when t is earlier than all)
    auto it = std::upper_bound(history_.begin(), history_.end(), t,
                               [](double tt, const HistoryEntry& e) { return tt < e.state.t; });
    if (it != history_.begin()) --it;
    const HistoryEntry& e = *it;
    const bool same_scene = e.spec == history_spec_;
    const std::size_t n_before = sim_->model().n;
    const auto ids_before = sim_->model().ids;
    Snapshot snap{*e.spec, e.state, e.energy_reference, 0, e.user_work};
    sim_->restore(snap);
    sim_->clear_blowup();
    history_spec_ = e.spec;  // entries recorded from here share it
    history_rev_ = sim_->revision();
    branch_t_ = e.state.t;
    status_ = SessionStatus::paused;
    debt_ = 0;
    pending_steps_ = 0;
    Reply out;
    if (!same_scene) {
        refresh_advisor();
        if (sim_->model().n != n_before || sim_->model().ids != ids_before) out.broadcast.push_back(loaded_event("seek"));
        out.broadcast.push_back(advisor_event());
    } else {
        advice_seen_ = sim_->advice_revision();  // the same scene: the advice holds
    }
    out.broadcast.push_back(status_event());
    json h = history_event();
    h.erase("times");
    out.broadcast.push_back(std::move(h));
    out.frame = true;
    return out;
}

}  // namespace hooke
