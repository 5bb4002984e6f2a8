// SceneSpec -> Model: validate once, reorder particles (free first), resolve rest lengths, and
// record which force terms exist so the step loop runs only those.
#include <cmath>

#include "hooke/model.hpp"
#include "hooke/vec3.hpp"
#include "scenes/check.hpp"

namespace hooke {

long Model::index_of(std::string_view id) const {
    for (std::size_t i = 0; i < n; ++i)
        if (ids[i] == id) return static_cast<long>(i);
    return -1;
}

std::vector<std::string> Model::active_terms() const {
    std::vector<std::string> t;
    if (n_springs() > 0) t.emplace_back("springs");
    if (terms.spring_damping) t.emplace_back("spring_damping");
    if (terms.gravity) t.emplace_back("gravity");
    if (terms.planes) t.emplace_back("plane_repulsion");
    if (terms.plane_damping) t.emplace_back("plane_damping");
    if (terms.plane_friction) t.emplace_back("plane_friction");
    if (terms.planes) t.emplace_back("plane_barrier");
    if (terms.drag) t.emplace_back("drag");
    return t;
}

SpringIncidence spring_incidence(const Model& m) {
    // Counting sort by particle, stable in spring order (end a before end b of one spring).
    SpringIncidence inc;
    inc.offsets.assign(m.n + 1, 0);
    const std::size_t ns = m.n_springs();
    for (std::size_t s = 0; s < ns; ++s) {
        ++inc.offsets[m.spring_a[s] + 1];
        ++inc.offsets[m.spring_b[s] + 1];
    }
    for (std::size_t p = 0; p < m.n; ++p) inc.offsets[p + 1] += inc.offsets[p];
    inc.entries.resize(2 * ns);
    std::vector<std::uint32_t> next(inc.offsets.begin(), inc.offsets.end() - 1);
    for (std::size_t s = 0; s < ns; ++s) {
        inc.entries[next[m.spring_a[s]]++] = std::uint32_t(2 * s);
        inc.entries[next[m.spring_b[s]]++] = std::uint32_t(2 * s + 1);
    }
    return inc;
}

Model compile(const SceneSpec& spec, const Limits& limits) {
    if (auto issues = detail::check_spec(spec, limits); !issues.empty()) throw SceneError(std::move(issues));

    Model m;
    m.n = spec.particles.size();
    m.scene_index.reserve(m.n);
    for (std::size_t i = 0; i < m.n; ++i)
        if (!spec.particles[i].pinned) m.scene_index.push_back(static_cast<std::uint32_t>(i));
    m.n_free = m.scene_index.size();
    for (std::size_t i = 0; i < m.n; ++i)
        if (spec.particles[i].pinned) m.scene_index.push_back(static_cast<std::uint32_t>(i));

    m.model_index.resize(m.n);
    m.ids.resize(m.n);
    m.mass.resize(m.n);
    m.inv_mass.resize(m.n);
    for (std::size_t j = 0; j < m.n; ++j) {
        const auto& p = spec.particles[m.scene_index[j]];
        m.model_index[m.scene_index[j]] = static_cast<std::uint32_t>(j);
        m.ids[j] = p.id;
        m.mass[j] = p.m;
        m.inv_mass[j] = p.pinned ? 0.0 : 1.0 / p.m;
    }
    for (std::size_t i = 0; i < m.n && m.pivot < 0; ++i)
        if (spec.particles[i].pinned) m.pivot = m.model_index[i];
    auto role = [&](const char* name) {
        auto it = spec.roles.find(name);
        auto i = it == spec.roles.end() ? std::nullopt : spec.find(it->second);
        return i ? long(m.model_index[*i]) : -1L;
    };
    m.role_pivot = role("pivot");
    m.role_axis = role("axis");

    const std::size_t ns = spec.springs.size();
    m.spring_ids.resize(ns);
    m.spring_a.resize(ns);
    m.spring_b.resize(ns);
    m.spring_k.resize(ns);
    m.spring_c.resize(ns);
    m.spring_rest.resize(ns);
    for (std::size_t s = 0; s < ns; ++s) {
        const auto& sp = spec.springs[s];
        m.spring_ids[s] = sp.id.empty() ? "s" + std::to_string(s) : sp.id;  // hand-made specs may leave it out
        m.spring_a[s] = m.model_index[sp.a];
        m.spring_b[s] = m.model_index[sp.b];
        m.spring_k[s] = sp.k;
        m.spring_c[s] = sp.c;
        if (sp.rest) {
            m.spring_rest[s] = *sp.rest;
        } else {
            m.spring_rest[s] = norm(sub(spec.particles[sp.b].x, spec.particles[sp.a].x));
        }
        if (sp.c > 0) m.terms.spring_damping = true;
        if (sp.rigid >= 0) {
            m.spring_rigid.resize(ns, RigidMark(-1));
            m.spring_rigid[s] = sp.rigid;
        }
    }

    for (const auto& ps : spec.planes) {
        Plane pl{ps.point, ps.normal, ps.reach, ps.strength, ps.friction, ps.damping};
        const double len = std::sqrt(ps.normal[0] * ps.normal[0] + ps.normal[1] * ps.normal[1] + ps.normal[2] * ps.normal[2]);
        for (double& c : pl.normal) c /= len;
        m.terms.plane_friction = m.terms.plane_friction || ps.friction > 0;
        m.terms.plane_damping = m.terms.plane_damping || ps.damping > 0;
        m.planes.push_back(pl);
    }
    m.terms.planes = !m.planes.empty();
    m.gravity = spec.gravity;
    m.terms.gravity = spec.gravity[0] != 0 || spec.gravity[1] != 0 || spec.gravity[2] != 0;
    m.integrator = spec.integrator;
    m.incidence = std::make_shared<const SpringIncidence>(spring_incidence(m));
    return m;
}

State initial_state(const SceneSpec& spec, const Model& model) {
    State s;
    s.x.resize(3 * model.n);
    s.v.assign(3 * model.n, 0.0);
    for (std::size_t j = 0; j < model.n; ++j) {
        const auto& p = spec.particles[model.scene_index[j]];
        for (int d = 0; d < 3; ++d) {
            s.x[3 * j + d] = p.x[d];
            if (!p.pinned) s.v[3 * j + d] = p.v[d];
        }
    }
    return s;
}

std::uint64_t state_hash(const State& state) {
    // FNV-1a over the raw bytes: any bit difference in t, x, v or W changes the hash.
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&h](const void* data, std::size_t bytes) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < bytes; ++i) {
            h ^= p[i];
            h *= 1099511628211ull;
        }
    };
    mix(&state.t, sizeof state.t);
    mix(state.x.data(), state.x.size() * sizeof(double));
    mix(state.v.data(), state.v.size() * sizeof(double));
    mix(&state.dissipated, sizeof state.dissipated);
    return h;
}

std::string hash_hex(std::uint64_t hash) {
    static const char* digits = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 15; i >= 0; --i, hash >>= 4) s[i] = digits[hash & 15];
    return s;
}

}  // namespace hooke
