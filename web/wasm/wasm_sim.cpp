#include "wasm_sim.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hooke/json_guard.hpp"

namespace hooke::web {
namespace {

using nlohmann::json;

std::string issues_text(const SceneError& e) {
    std::string out;
    for (const auto& issue : e.issues()) {
        if (!out.empty()) out += "\n";
        out += issue.to_string();
    }
    return out.empty() ? std::string(e.what()) : out;
}

/// Run `f`, turning every exception into its message ("" when none was thrown).
template <class F>
std::string guarded(F&& f) {
    try {
        f();
        return "";
    } catch (const SceneError& e) {
        return issues_text(e);
    } catch (const std::exception& e) {
        return e.what();
    }
}

json vec_json(const Vec3& v) { return json::array({v[0], v[1], v[2]}); }

double finite_or_null(double x) { return std::isfinite(x) ? x : -1.0; }

}  // namespace

WasmSim::WasmSim() { diag_.fill(std::numeric_limits<double>::quiet_NaN()); }

std::string WasmSim::load(const std::string& json_text) {
    return guarded([&] {
        auto next = std::make_unique<Simulation>(Simulation::from_json_text(json_text));
        sim_ = std::move(next);
        snapshots_.clear();
        after_model_change();
        top_trace_ = TopTrace();
    });
}

void WasmSim::after_model_change() {
    const Model& m = sim_->model();
    top_vertex_ = static_cast<int>(m.role_pivot);
    top_axis_ = static_cast<int>(m.role_axis);
    if (top_vertex_ < 0 || top_axis_ < 0) top_vertex_ = top_axis_ = -1;
    strain_.assign(m.n_springs(), 0.0);
}

int WasmSim::step(int n) {
    if (!sim_ || n <= 0) return sim_ && sim_->status() == RunStatus::unstable ? 1 : 0;
    return sim_->step(static_cast<std::size_t>(n)) == RunStatus::ok ? 0 : 1;
}

int WasmSim::run_until(double t_end) {
    if (!sim_) return 0;
    return sim_->run_until(t_end) == RunStatus::ok ? 0 : 1;
}

void WasmSim::reset() {
    if (!sim_) return;
    sim_->reset();
    after_model_change();
    top_trace_ = TopTrace();
}

std::string WasmSim::apply_edit(const std::string& edit_json) {
    if (!sim_) return "no scene loaded";
    return guarded([&] {
        json edit;
        try {
            edit = parse_json_guarded(edit_json, json_no_size_limit);
        } catch (const JsonInputError& e) {
            throw SceneError({Issue{"", std::string("edit is not valid JSON: ") + e.what()}});
        }
        sim_->apply_edit(edit);
        // An edit may reorder particles (pinning moves one to the end of model order): re-resolve.
        after_model_change();
    });
}

std::string WasmSim::set_integrator(const std::string& name) {
    if (!sim_) return "no scene loaded";
    return guarded([&] { sim_->set_integrator(name); });
}

std::string WasmSim::set_dt(double dt) {
    if (!sim_) return "no scene loaded";
    return guarded([&] { sim_->set_dt(dt); });
}

void WasmSim::clear_blowup() {
    if (sim_) sim_->clear_blowup();
}

const double* WasmSim::positions() const { return sim_ ? sim_->state().x.data() : nullptr; }
std::size_t WasmSim::position_count() const { return sim_ ? sim_->state().x.size() : 0; }
std::size_t WasmSim::spring_count() const { return sim_ ? sim_->model().n_springs() : 0; }

const double* WasmSim::strains() {
    if (!sim_) return strain_.data();
    const Model& m = sim_->model();
    const auto& x = sim_->state().x;
    strain_.resize(m.n_springs());
    for (std::size_t s = 0; s < m.n_springs(); ++s) strain_[s] = spring_strain(m, x.data(), s);
    return strain_.data();
}

const double* WasmSim::diag_buffer() {
    if (!sim_) return diag_.data();
    const Diagnostics d = sim_->diagnostics();
    diag_[D_T] = d.t;
    diag_[D_KINETIC] = d.kinetic;
    diag_[D_SPRING] = d.spring;
    diag_[D_GRAVITY] = d.gravity;
    diag_[D_CONTACT] = d.contact;
    diag_[D_DISSIPATED] = d.dissipated;
    diag_[D_TOTAL] = d.total;
    diag_[D_DRIFT] = d.total - sim_->energy_reference();  // E + W - E0
    for (int i = 0; i < 3; ++i) {
        diag_[D_LX + i] = d.angular_momentum[i];
        diag_[D_COMX + i] = d.com[i];
    }
    diag_[D_MAX_STRAIN] = d.max_strain;
    const auto top = top_trace_.sample(sim_->model(), sim_->state());
    diag_[D_TILT] = top[0];
    diag_[D_PRECESSION] = top[1];
    diag_[D_STEPS] = static_cast<double>(sim_->steps_taken());
    diag_[D_FORCE_EVALS] = static_cast<double>(sim_->force_evals());
    diag_[D_STATUS] = sim_->status() == RunStatus::ok ? 0 : 1;
    return diag_.data();
}

std::string WasmSim::info() const {
    if (!sim_) return "null";
    const Model& m = sim_->model();
    const SceneSpec& spec = sim_->spec();
    json j;
    j["name"] = spec.name;
    j["description"] = spec.description;
    j["n"] = m.n;
    j["n_free"] = m.n_free;
    j["ids"] = m.ids;
    j["mass"] = m.mass;
    std::vector<bool> pinned(m.n);
    for (std::size_t i = 0; i < m.n; ++i) pinned[i] = i >= m.n_free;
    j["pinned"] = pinned;
    j["scene_index"] = m.scene_index;
    j["spring_a"] = m.spring_a;
    j["spring_b"] = m.spring_b;
    j["spring_k"] = m.spring_k;
    j["spring_c"] = m.spring_c;
    j["spring_rest"] = m.spring_rest;
    json planes = json::array();
    for (const auto& p : m.planes)
        planes.push_back({{"point", vec_json(p.point)}, {"normal", vec_json(p.normal)}, {"reach", p.reach},
                          {"strength", p.strength}, {"friction", p.friction}, {"damping", p.damping}});
    j["planes"] = planes;
    j["gravity"] = vec_json(m.gravity);
    j["integrator"] = sim_->integrator().name();
    j["integrator_label"] = sim_->integrator().label();
    j["dt"] = sim_->dt();
    j["integrators"] = integrator_names();
    j["terms"] = m.active_terms();
    j["revision"] = sim_->revision();
    j["pivot"] = m.pivot;
    j["top"] = top_vertex_ >= 0 ? json{{"vertex", top_vertex_}, {"axis", top_axis_}} : json(nullptr);
    return j.dump();
}

std::string WasmSim::diagnostics_json() const {
    if (!sim_) return "null";
    const Diagnostics d = sim_->diagnostics();
    json j = {{"t", d.t}, {"kinetic", d.kinetic}, {"spring", d.spring}, {"gravity", d.gravity},
              {"contact", d.contact}, {"dissipated", d.dissipated}, {"total", d.total},
              {"drift", d.total - sim_->energy_reference()}, {"momentum", vec_json(d.momentum)},
              {"angular_momentum", vec_json(d.angular_momentum)}, {"com", vec_json(d.com)},
              {"inertia", d.inertia}, {"max_strain", d.max_strain}, {"mass", d.mass}};
    return j.dump();
}

std::string WasmSim::advisor_json() const {
    if (!sim_) return "null";
    const StabilityReport r = sim_->advisor();
    json limits = json::array();
    for (const auto& l : r.limits)
        limits.push_back({{"integrator", l.integrator}, {"label", l.label},
                          // JSON has no infinity: -1 marks "unconditionally stable".
                          {"h_omega", finite_or_null(l.h_omega)}, {"stable_dt", finite_or_null(l.stable_dt)}});
    json j = {{"omega_max", r.omega_max}, {"zeta", r.zeta}, {"limits", limits},
              {"integrator", sim_->integrator().name()}, {"dt", sim_->dt()},
              {"h_omega", sim_->dt() * r.omega_max}};
    if (const auto* lim = r.find(sim_->integrator().name())) {
        j["limit"] = finite_or_null(lim->h_omega);
        j["stable_dt"] = finite_or_null(lim->stable_dt);
    }
    return j.dump();
}

std::string WasmSim::blowup_json() const {
    if (!sim_ || !sim_->blowup()) return "";
    const BlowUp& b = *sim_->blowup();
    json j = {{"t_detected", b.t_detected}, {"t_good", b.t_good}, {"h", b.h}, {"omega_max", b.omega_max},
              {"stable_dt", finite_or_null(b.stable_dt)}, {"reason", b.reason}, {"message", b.message}};
    return j.dump();
}

std::string WasmSim::scene_json() const { return sim_ ? scene_to_json_text(sim_->spec(), -1) : ""; }
std::string WasmSim::hash_hex() const { return sim_ ? hooke::hash_hex(sim_->hash()) : ""; }
double WasmSim::time() const { return sim_ ? sim_->state().t : 0.0; }
std::uint64_t WasmSim::revision() const { return sim_ ? sim_->revision() : 0; }

int WasmSim::snapshot() {
    if (!sim_) return 0;
    const int slot = next_slot_++;
    snapshots_.emplace(slot, sim_->snapshot());
    return slot;
}

std::string WasmSim::restore(int slot) {
    if (!sim_) return "no scene loaded";
    auto it = snapshots_.find(slot);
    if (it == snapshots_.end()) return "no snapshot " + std::to_string(slot);
    return guarded([&] {
        sim_->restore(it->second);
        after_model_change();
    });
}

void WasmSim::drop_snapshot(int slot) { snapshots_.erase(slot); }

double WasmSim::max_position_difference(const WasmSim& other) const {
    if (!sim_ || !other.sim_) return std::numeric_limits<double>::infinity();
    const auto& a = sim_->state().x;
    const auto& b = other.sim_->state().x;
    if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::fmax(worst, std::fabs(a[i] - b[i]));
    return worst;
}

}  // namespace hooke::web
