// Live edits. Each edit is validated like a scene (values first, with pointers into the edit
// message, then the whole edited scene through compile()); a rejected edit throws SceneError and
// changes nothing. An accepted edit installs a new model revision and keeps the state, remapped by
// particle id. Parameters (mass, pinned, springs, gravity, integrator, dt) change the scene and so
// survive reset(); positions and velocities change the current state only.
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "hooke/simulation.hpp"
#include "hooke/vec3.hpp"
#include "scenes/json_reader.hpp"

namespace hooke {

namespace {

using detail::fmt_num;

[[noreturn]] void reject(const std::string& pointer, const std::string& message) {
    throw SceneError(pointer, message);
}

void require_finite(const std::string& ptr, double x) {
    if (!std::isfinite(x)) reject(ptr, "must be a finite number, got " + fmt_num(x));
}
void require_positive(const std::string& ptr, double x) {
    require_finite(ptr, x);
    if (!(x > 0)) reject(ptr, "must be > 0, got " + fmt_num(x));
}
void require_non_negative(const std::string& ptr, double x) {
    require_finite(ptr, x);
    if (!(x >= 0)) reject(ptr, "must be >= 0, got " + fmt_num(x));
}
void require_finite3(const std::string& ptr, const Vec3& a) {
    for (int i = 0; i < 3; ++i) require_finite(ptr + "/" + std::to_string(i), a[i]);
}

/// The state for an edited scene: every particle that still exists keeps its x and v (by id);
/// new particles start from the scene; pinned particles are at rest.
State remap(const State& old, const Model& old_model, const SceneSpec& spec, const Model& model) {
    State s = initial_state(spec, model);
    s.t = old.t;
    s.dissipated = old.dissipated;
    std::map<std::string_view, std::size_t> old_index;
    for (std::size_t j = 0; j < old_model.n; ++j) old_index.emplace(old_model.ids[j], j);
    for (std::size_t j = 0; j < model.n; ++j) {
        auto it = old_index.find(model.ids[j]);
        if (it == old_index.end()) continue;
        const bool pinned = j >= model.n_free;
        for (int c = 0; c < 3; ++c) {
            s.x[3 * j + c] = old.x[3 * it->second + c];
            s.v[3 * j + c] = pinned ? 0.0 : old.v[3 * it->second + c];
        }
    }
    return s;
}

}  // namespace

void Simulation::edit_spec(const std::function<void(SceneSpec&)>& change, const char* /*what*/) {
    SceneSpec next = spec_;
    // Freeze default rest lengths at their compiled values: an edit never changes them implicitly
    // (pinning a particle moves its scene position to where it is now).
    for (std::size_t s = 0; s < next.springs.size(); ++s)
        if (!next.springs[s].rest) next.springs[s].rest = model_.spring_rest[s];
    change(next);
    Model model = compile(next, limits_);  // validates the edited scene; throws with scene pointers
    State s = remap(state_, model_, next, model);
    install(std::move(next), std::move(s), true);
    blowup_.reset();
}

namespace {
std::size_t require_particle(const SceneSpec& spec, std::string_view id) {
    auto i = spec.find(id);
    if (!i) reject("/id", "no particle with id '" + std::string(id) + "'");
    return *i;
}
}  // namespace

void Simulation::set_particle_mass(std::string_view id, double m) {
    const std::size_t i = require_particle(spec_, id);
    require_positive("/m", m);
    edit_spec([&](SceneSpec& s) { s.particles[i].m = m; }, "mass");
}

void Simulation::set_particle_position(std::string_view id, const Vec3& x) {
    const std::size_t i = require_particle(spec_, id);
    require_finite3("/x", x);
    const std::size_t j = model_.model_index[i];
    // The same geometric rules as a scene: no spring of zero length, nothing inside a barrier.
    for (std::size_t s = 0; s < model_.n_springs(); ++s) {
        const std::size_t other = model_.spring_a[s] == j ? model_.spring_b[s] : model_.spring_b[s] == j ? model_.spring_a[s] : j;
        if (other == j) continue;
        const double* xo = &state_.x[3 * other];
        if (xo[0] == x[0] && xo[1] == x[1] && xo[2] == x[2])
            reject("/x", "would put particle '" + std::string(id) + "' on top of '" + model_.ids[other] +
                             "', leaving spring " + std::to_string(s) + " without a direction");
    }
    for (std::size_t p = 0; p < model_.planes.size(); ++p) {
        const Plane& pl = model_.planes[p];
        const double d = (x[0] - pl.point[0]) * pl.normal[0] + (x[1] - pl.point[1]) * pl.normal[1] + (x[2] - pl.point[2]) * pl.normal[2];
        if (d < pl.reach / 10)
            reject("/x", "inside plane " + std::to_string(p) + "'s barrier (distance " + fmt_num(d) + " m < " + fmt_num(pl.reach / 10) + " m)");
    }
    State s = state_;
    for (int c = 0; c < 3; ++c) s.x[3 * j + c] = x[c];
    install(spec_, std::move(s), true);
    blowup_.reset();
}

void Simulation::set_particle_velocity(std::string_view id, const Vec3& v) {
    const std::size_t i = require_particle(spec_, id);
    require_finite3("/v", v);
    if (spec_.particles[i].pinned) reject("/v", "particle '" + std::string(id) + "' is pinned; unpin it first");
    const std::size_t j = model_.model_index[i];
    State s = state_;
    for (int c = 0; c < 3; ++c) s.v[3 * j + c] = v[c];
    install(spec_, std::move(s), true);
    blowup_.reset();
}

void Simulation::set_particle_pinned(std::string_view id, bool pinned) {
    const std::size_t i = require_particle(spec_, id);
    const std::size_t j = model_.model_index[i];
    Vec3 here{state_.x[3 * j], state_.x[3 * j + 1], state_.x[3 * j + 2]};
    edit_spec(
        [&](SceneSpec& s) {
            s.particles[i].pinned = pinned;
            if (pinned) {
                s.particles[i].v = {0, 0, 0};
                s.particles[i].x = here;  // held where it is now
            }
        },
        "pinned");
}

std::string Simulation::add_particle(const ParticleSpec& p) {
    ParticleSpec q = p;
    if (q.id.empty()) {
        std::size_t k = spec_.particles.size();
        while (spec_.find(std::to_string(k))) ++k;
        q.id = std::to_string(k);
    }
    if (spec_.find(q.id)) reject("/id", "duplicate id '" + q.id + "'");
    require_finite3("/x", q.x);
    require_finite3("/v", q.v);
    require_positive("/m", q.m);
    if (q.pinned && (q.v[0] != 0 || q.v[1] != 0 || q.v[2] != 0)) reject("/v", "a pinned particle must have zero velocity");
    edit_spec([&](SceneSpec& s) { s.particles.push_back(q); }, "add particle");
    return q.id;
}

void Simulation::remove_particle(std::string_view id) {
    const std::size_t i = require_particle(spec_, id);
    if (spec_.particles.size() == 1) reject("/id", "cannot remove the last particle");
    edit_spec(
        [&](SceneSpec& s) {
            std::vector<SpringSpec> kept;
            for (auto sp : s.springs) {
                if (sp.a == i || sp.b == i) continue;
                if (sp.a > i) --sp.a;
                if (sp.b > i) --sp.b;
                kept.push_back(sp);
            }
            s.springs = std::move(kept);
            s.particles.erase(s.particles.begin() + long(i));
            std::erase_if(s.roles, [&](const auto& role) { return role.second == id; });  // the role goes with it
        },
        "remove particle");
}

void Simulation::set_spring(std::size_t index, std::optional<double> k, std::optional<double> c, std::optional<double> rest) {
    if (index >= spec_.springs.size())
        reject("/index", "no spring " + std::to_string(index) + " (" + std::to_string(spec_.springs.size()) + " springs)");
    if (k) require_positive("/k", *k);
    if (c) require_non_negative("/c", *c);
    if (rest) require_positive("/rest", *rest);
    // A spring without an explicit rest length keeps the one it was compiled with.
    const double current_rest = model_.spring_rest[index];
    edit_spec(
        [&](SceneSpec& s) {
            auto& sp = s.springs[index];
            if (k) sp.k = *k;
            if (c) sp.c = *c;
            sp.rest = rest ? *rest : (sp.rest ? *sp.rest : current_rest);
        },
        "spring");
}

std::size_t Simulation::spring_index(std::string_view id, const std::string& pointer) const {
    auto i = spec_.find_spring(id);
    if (!i) reject(pointer, "no spring with id '" + std::string(id) + "'");
    return *i;
}

std::size_t Simulation::add_spring(std::string_view a, std::string_view b, double k, double c, std::optional<double> rest,
                                   std::string_view id, std::optional<std::size_t> at) {
    auto ia = spec_.find(a);
    auto ib = spec_.find(b);
    if (!ia) reject("/a", "no particle with id '" + std::string(a) + "'");
    if (!ib) reject("/b", "no particle with id '" + std::string(b) + "'");
    if (*ia == *ib) reject("/b", "a spring cannot join particle '" + std::string(a) + "' to itself");
    require_positive("/k", k);
    require_non_negative("/c", c);
    if (rest) require_positive("/rest", *rest);
    const double* xa = &state_.x[3 * model_.model_index[*ia]];
    const double* xb = &state_.x[3 * model_.model_index[*ib]];
    double u[3];
    sub(u, xb, xa);
    const double dist = norm(u);
    if (!(dist > 0)) reject("/b", "the ends coincide: the spring has no direction");
    if (!id.empty() && spec_.find_spring(id)) reject("/id", "duplicate spring id '" + std::string(id) + "'");
    const std::size_t index = at.value_or(spec_.springs.size());
    if (index > spec_.springs.size())
        reject("/index", "spring index " + std::to_string(index) + " out of range (0 to " + std::to_string(spec_.springs.size()) + ")");
    const std::string new_id = id.empty() ? spec_.free_spring_id() : std::string(id);
    const double r = rest ? *rest : dist;  // default: relaxed at the particles' current distance
    edit_spec([&](SceneSpec& s) { s.springs.insert(s.springs.begin() + long(index), SpringSpec{*ia, *ib, k, c, r, new_id}); },
              "add spring");
    return index;
}

void Simulation::remove_spring(std::size_t index) {
    if (index >= spec_.springs.size())
        reject("/index", "no spring " + std::to_string(index) + " (" + std::to_string(spec_.springs.size()) + " springs)");
    edit_spec([&](SceneSpec& s) { s.springs.erase(s.springs.begin() + long(index)); }, "remove spring");
}

void Simulation::set_gravity(const Vec3& g) {
    require_finite3("/g", g);
    edit_spec([&](SceneSpec& s) { s.gravity = g; }, "gravity");
}

void Simulation::set_integrator(std::string_view name) {
    if (!is_integrator(name)) {
        std::string known;
        for (const auto& n : integrator_names()) known += (known.empty() ? "" : ", ") + n;
        reject("/name", "unknown integrator '" + std::string(name) + "' (known: " + known + ")");
    }
    edit_spec([&](SceneSpec& s) { s.integrator.name = std::string(name); }, "integrator");
}

void Simulation::set_dt(double dt) {
    require_positive("/dt", dt);
    edit_spec([&](SceneSpec& s) { s.integrator.dt = dt; }, "dt");
}

}  // namespace hooke
