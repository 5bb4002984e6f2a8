// The JSON events of docs/protocol.md built from the Controller's simulation.
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "hooke/constraints.hpp"
#include "hooke/controller.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/integrator.hpp"

namespace hooke {

using nlohmann::json;

namespace {
const char* status_name(SessionStatus s) {
    switch (s) {
        case SessionStatus::empty: return "empty";
        case SessionStatus::paused: return "paused";
        case SessionStatus::playing: return "playing";
        case SessionStatus::unstable: return "unstable";
    }
    return "empty";
}
const char* role_name(Role r) {
    switch (r) {
        case Role::solo: return "solo";
        case Role::teacher: return "teacher";
        case Role::viewer: return "viewer";
    }
    return "solo";
}
/// JSON has no infinity: unconditional limits are written as null.
json finite_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
/// The numbers of AutoChoice::summary() (codes "auto_met", "auto_not_met"): an adaptive method's
/// tolerance as "tol", a fixed-step one's step as "dt".
json auto_params(const AutoChoice& a) {
    json p = {{"integrator", a.spec.name}, {"predicted_error", finite_or_null(a.predicted_error)},
              {"horizon", a.horizon}, {"target", a.target}, {"evals_per_second", finite_or_null(a.work_per_second)},
              {"pilots", a.pilots.size()}};
    if (const auto it = a.spec.options.find("rtol"); it != a.spec.options.end()) p["tol"] = it->second;
    else p["dt"] = a.spec.dt;
    p["measure"] = a.measure;
    if (a.measure == "observable") p["cycles"] = a.cycles;
    return p;
}
json vec3(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }
}  // namespace

void Reply::merge(Reply&& other) {
    for (auto& e : other.reply) reply.push_back(std::move(e));
    for (auto& e : other.broadcast) broadcast.push_back(std::move(e));
    frame = frame || other.frame;
    if (other.subscribe) subscribe = other.subscribe;
}

json Controller::message_params_json(const MessageParams& params) {
    json out = json::object();
    for (const MessageParam& p : params) out[p.name] = p.is_text ? json(p.text) : finite_or_null(p.number);
    return out;
}

json Controller::error_event(std::string_view code, std::string_view pointer, std::string_view message,
                             const json* req) {
    json e = {{"type", "error"}, {"code", code}, {"pointer", pointer}, {"message", message}};
    if (req) e["req"] = *req;
    return e;
}

namespace {
/// Every integrator of the registry with its h*omega stability limit on the undamped mode (zeta =
/// 0; null: unconditionally stable, 0: no step is stable) and its kind. Computed once: each limit
/// is a bisection.
const json& integrators_json() {
    static const json list = [] {
        json out = json::array();
        for (const IntegratorInfo& i : integrator_infos())
            out.push_back({{"name", i.name}, {"label", i.label}, {"adaptive", i.adaptive},
                           {"implicit", i.implicit}, {"constraints", is_constraint_method(i.name) || i.name == "xpbd"},
                           {"limit", finite_or_null(stability_limit(i.name, 0.0))}});
        return out;
    }();
    return list;
}
}  // namespace

json Controller::hello(Role role) const {
    json limits = {{"max_particles", limits_.scene.max_particles},
                   {"max_springs", limits_.scene.max_springs},
                   {"max_message_bytes", limits_.max_message_bytes},
                   {"max_messages_per_s", limits_.max_messages_per_s},
                   {"max_step_n", limits_.max_step_n},
                   {"max_frame_hz", limits_.max_frame_hz},
                   {"min_rate", limits_.min_rate},
                   {"max_rate", limits_.max_rate},
                   {"max_snapshots", limits_.max_snapshots}};
    json frame = {{"magic", frame_format::magic},
                  {"version", frame_format::version},
                  {"header_bytes", frame_format::header_bytes},
                  {"diagnostics", frame_format::diagnostic_names()},
                  {"diagnostic_units", frame_format::diagnostic_units()}};
    return json{{"type", "hello"}, {"protocol", 1}, {"version", HOOKE_VERSION},
                {"transport", transport_}, {"role", role_name(role)}, {"limits", limits},
                {"frame", frame}, {"integrators", integrators_json()}};
}

json Controller::status_event() const {
    json e = {{"type", "status"}, {"status", status_name(status_)}, {"rate", rate_}, {"behind", behind_}};
    if (sim_) {
        e["t"] = sim_->state().t;
        e["dt"] = sim_->dt();
        e["integrator"] = sim_->spec().integrator.name;
    } else {
        e["t"] = 0.0;
        e["dt"] = nullptr;
        e["integrator"] = nullptr;
    }
    return e;
}

void Controller::refresh_advisor() {
    omega_max_ = 0;
    h_omega_limit_ = std::numeric_limits<double>::infinity();
    report_ = StabilityReport{};
    if (!sim_) return;
    report_ = sim_->advisor();
    advice_seen_ = sim_->advice_revision();
    const StabilityReport& r = report_;
    omega_max_ = r.omega_step;  // the frame's h*omega is on the step-limiting frequency
    // The user's drag spring adds k/m_p to the stiffness matrix's M^-1 K on its particle: the
    // highest frequency grows by at most that, omega^2 <= omega_step^2 + k/m_p (Weyl).
    if (const auto& d = sim_->drag()) {
        const long p = sim_->model().index_of(d->id);
        if (p >= 0) omega_max_ = std::sqrt(omega_max_ * omega_max_ + d->k / sim_->model().mass[std::size_t(p)]);
    }
    if (const auto* lim = r.find(sim_->spec().integrator.name)) h_omega_limit_ = lim->h_omega;
}

json Controller::advisor_event() const {
    const StabilityReport& r = report_;
    const std::string& name = sim_->spec().integrator.name;
    const double dt = sim_->dt();
    const double h_omega = dt * omega_max_;  // omega_step, with the drag spring's bound while one is held
    json stable = json::object();
    for (const auto& l : r.limits) stable[l.integrator] = finite_or_null(l.stable_dt);
    const auto* lim = r.find(name);
    const double limit = lim ? lim->h_omega : std::numeric_limits<double>::infinity();
    const double ratio = stability_ratio(h_omega, limit);
    const char* level = stability_level_name(stability_level(ratio));
    json warnings = json::array();
    for (const auto& w : r.warnings)
        warnings.push_back({{"code", w.code}, {"message", w.message}, {"value", finite_or_null(w.value)}, {"limit", w.limit},
                            {"params", message_params_json(w.params)}});
    json basis = json::object();
    for (const auto& l : r.limits) basis[l.integrator] = l.basis;
    json e = {{"type", "advisor"}, {"omega_max", r.omega_max}, {"omega_body", r.omega_body},
                {"omega_contact", r.omega_contact}, {"omega_step", r.omega_step}, {"zeta", r.zeta}, {"dt", dt}, {"t", sim_->state().t},
                {"warnings", warnings}, {"basis", lim ? json(lim->basis) : json(nullptr)}, {"stable_basis", basis},
                {"integrator", name}, {"h_omega", h_omega}, {"limit", finite_or_null(limit)},
                {"ratio", finite_or_null(ratio)},
                {"stable_dt", lim ? finite_or_null(lim->stable_dt) : json(nullptr)},
                {"stable", stable}, {"level", level}};
    if (const auto& d = sim_->drag()) {
        const long p = sim_->model().index_of(d->id);
        const double omega = p >= 0 ? std::sqrt(d->k / sim_->model().mass[std::size_t(p)]) : 0;
        e["drag"] = {{"particle", d->id}, {"k", d->k}, {"c", d->c}, {"omega", omega}, {"h_omega", dt * omega},
                     {"omega_step", omega_max_}};
    }
    // The accuracy dial's choice, while the scene still runs what it chose.
    if (const auto& a = sim_->auto_choice(); a && a->spec.name == name && a->spec.dt == dt) {
        e["auto"] = {{"target", a->target}, {"horizon", a->horizon}, {"met", a->met},
                     {"predicted_error", a->predicted_error}, {"evals_per_second", a->work_per_second},
                     {"summary", a->summary()}, {"code", a->met ? "auto_met" : "auto_not_met"},
                     {"params", auto_params(*a)}, {"measure", a->measure},
                     {"wall_per_second", finite_or_null(a->wall_per_second)}, {"dt", a->spec.dt}};
        if (const auto it = a->spec.options.find("rtol"); it != a->spec.options.end()) e["auto"]["tol"] = it->second;
        if (a->measure == "observable") {
            e["auto"]["cycles"] = a->cycles;
            for (std::size_t i = 0; i < a->observables.size(); ++i)
                e["auto"]["observables"][a->observables[i]] = {
                    {"reference", finite_or_null(a->reference_values[i])},
                    {"predicted", finite_or_null(i < a->predicted_values.size() ? a->predicted_values[i] : NAN)}};
        }
    }
    return e;
}

json Controller::loaded_event(const char* reason) const {
    const Model& m = sim_->model();
    const SceneSpec& spec = sim_->spec();
    json pinned = json::array(), springs = json::array(), planes = json::array(), tracked = json::object();
    for (std::size_t i = 0; i < m.n; ++i) pinned.push_back(i >= m.n_free);
    for (std::size_t k = 0; k < m.n_springs(); ++k) springs.push_back({m.spring_a[k], m.spring_b[k]});
    for (const Plane& p : m.planes)
        planes.push_back({{"point", vec3(p.point)}, {"normal", vec3(p.normal)}, {"reach", p.reach},
                          {"strength", p.strength}, {"friction", p.friction}, {"damping", p.damping}});
    json roles = json::object();
    if (m.role_pivot >= 0) roles["pivot"] = m.role_pivot;
    if (m.role_axis >= 0) roles["axis"] = m.role_axis;
    // "tracked": the same particles keyed by their ids (older pages read it)
    for (long i : {m.role_pivot, m.role_axis})
        if (i >= 0) tracked[m.ids[std::size_t(i)]] = i;
    json source = lesson_id_.empty() ? json{{"scene", true}} : json{{"lesson", lesson_id_}};
    json e = {{"type", "loaded"}, {"reason", reason}, {"source", source}, {"name", spec.name},
              {"description", spec.description}, {"revision", sim_->revision()}, {"t", sim_->state().t},
              {"ids", m.ids}, {"scene_index", m.scene_index}, {"mass", m.mass}, {"pinned", pinned},
              {"springs", springs}, {"spring_ids", m.spring_ids}, {"rest", m.spring_rest}, {"k", m.spring_k}, {"c", m.spring_c},
              {"planes", planes}, {"gravity", vec3(m.gravity)}, {"integrator", spec.integrator.name},
              {"dt", sim_->dt()}, {"tracked", tracked}, {"roles", roles}};
    if (!lesson_title_.empty()) e["title"] = lesson_title_;
    add_lesson_fields(e);
    return e;
}

std::vector<json> Controller::describe() const {
    if (!sim_) return {status_event()};
    return {loaded_event("load"), status_event(), advisor_event()};
}

}  // namespace hooke
