#include "scenes/check.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "hooke/integrator.hpp"
#include "scenes/json_reader.hpp"

namespace hooke::detail {

namespace {

bool finite3(const Vec3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }

void check_vec(JsonReader& r, const std::string& ptr, const Vec3& a) {
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(a[i])) r.fail(ptr + "/" + std::to_string(i), "must be a finite number, got " + fmt_num(a[i]));
}

}  // namespace

std::vector<Issue> check_spec(const SceneSpec& spec, const Limits& limits) {
    JsonReader r;
    check_vec(r, "/gravity", spec.gravity);

    const std::size_t n = spec.particles.size();
    if (n == 0) r.fail("/particles", "a scene needs at least one particle");
    if (n > limits.max_particles)
        r.fail("/particles", std::to_string(n) + " particles exceed the limit of " + std::to_string(limits.max_particles));
    if (spec.springs.size() > limits.max_springs)
        r.fail("/springs", std::to_string(spec.springs.size()) + " springs exceed the limit of " +
                               std::to_string(limits.max_springs));
    if (spec.planes.size() > limits.max_planes)
        r.fail("/planes", std::to_string(spec.planes.size()) + " planes exceed the limit of " +
                              std::to_string(limits.max_planes));

    std::set<std::string> ids;
    for (std::size_t i = 0; i < n; ++i) {
        const auto& p = spec.particles[i];
        const std::string ptr = "/particles/" + std::to_string(i);
        if (p.id.empty()) r.fail(ptr + "/id", "must not be empty");
        else if (!ids.insert(p.id).second) r.fail(ptr + "/id", "duplicate id '" + p.id + "'");
        check_vec(r, ptr + "/x", p.x);
        check_vec(r, ptr + "/v", p.v);
        if (!std::isfinite(p.m)) r.fail(ptr + "/m", "must be a finite number, got " + fmt_num(p.m));
        else r.positive(ptr + "/m", p.m);
        if (p.pinned && (p.v[0] != 0 || p.v[1] != 0 || p.v[2] != 0))
            r.fail(ptr + "/v", "a pinned particle is held fixed: its velocity must be [0, 0, 0]");
    }

    std::set<std::string> spring_ids;
    for (std::size_t s = 0; s < spec.springs.size(); ++s) {
        const auto& sp = spec.springs[s];
        const std::string ptr = "/springs/" + std::to_string(s);
        if (!sp.id.empty() && !spring_ids.insert(sp.id).second) r.fail(ptr + "/id", "duplicate spring id '" + sp.id + "'");
        bool ends_ok = true;
        if (sp.a >= n) { r.fail(ptr + "/a", "particle index " + std::to_string(sp.a) + " out of range"); ends_ok = false; }
        if (sp.b >= n) { r.fail(ptr + "/b", "particle index " + std::to_string(sp.b) + " out of range"); ends_ok = false; }
        if (!std::isfinite(sp.k)) r.fail(ptr + "/k", "must be a finite number, got " + fmt_num(sp.k));
        else r.positive(ptr + "/k", sp.k);
        if (!std::isfinite(sp.c)) r.fail(ptr + "/c", "must be a finite number, got " + fmt_num(sp.c));
        else r.non_negative(ptr + "/c", sp.c);
        if (sp.rest) {
            if (!std::isfinite(*sp.rest)) r.fail(ptr + "/rest", "must be a finite number, got " + fmt_num(*sp.rest));
            else r.positive(ptr + "/rest", *sp.rest);
        }
        if (!ends_ok) continue;
        if (sp.a == sp.b) {
            r.fail(ptr + "/b", "a spring cannot join particle '" + spec.particles[sp.a].id + "' to itself");
            continue;
        }
        const Vec3& xa = spec.particles[sp.a].x;
        const Vec3& xb = spec.particles[sp.b].x;
        if (finite3(xa) && finite3(xb) && xa == xb)
            r.fail(ptr, "the ends '" + spec.particles[sp.a].id + "' and '" + spec.particles[sp.b].id +
                            "' coincide: the spring has no direction");
    }

    for (std::size_t i = 0; i < spec.planes.size(); ++i) {
        const auto& pl = spec.planes[i];
        const std::string ptr = "/planes/" + std::to_string(i);
        check_vec(r, ptr + "/point", pl.point);
        check_vec(r, ptr + "/normal", pl.normal);
        const double nn = pl.normal[0] * pl.normal[0] + pl.normal[1] * pl.normal[1] + pl.normal[2] * pl.normal[2];
        if (finite3(pl.normal) && !(nn > 1e-24)) r.fail(ptr + "/normal", "must not be the zero vector");
        r.positive(ptr + "/reach", pl.reach);
        r.positive(ptr + "/strength", pl.strength);
        r.non_negative(ptr + "/friction", pl.friction);
        r.non_negative(ptr + "/damping", pl.damping);
        for (std::size_t j = 0; j < n; ++j) {
            const auto& x = spec.particles[j].x;
            const double d = ((x[0] - pl.point[0]) * pl.normal[0] + (x[1] - pl.point[1]) * pl.normal[1] +
                              (x[2] - pl.point[2]) * pl.normal[2]) / std::sqrt(nn > 0 ? nn : 1.0);
            if (nn > 1e-24 && d < pl.reach / 10) {
                r.fail("/particles/" + std::to_string(j) + "/x",
                       "particle '" + spec.particles[j].id + "' starts inside plane " + std::to_string(i) +
                           "'s barrier (distance " + fmt_num(d) + " m < reach/10 = " + fmt_num(pl.reach / 10) + " m)");
            }
        }
    }

    if (!is_integrator(spec.integrator.name) && spec.integrator.name != "auto") {
        std::string known;
        for (const auto& name : integrator_names()) known += (known.empty() ? "" : ", ") + name;
        known += ", auto";
        r.fail("/integrator/name", "unknown integrator '" + spec.integrator.name + "' (known: " + known + ")");
    }
    if (!std::isfinite(spec.integrator.dt)) r.fail("/integrator/dt", "must be a finite number");
    else r.positive("/integrator/dt", spec.integrator.dt);
    for (const auto& [key, value] : spec.integrator.options)
        if (!std::isfinite(value)) r.fail("/integrator/options/" + pointer_escape(key), "must be a finite number");

    const auto& known_roles = role_names();
    for (const auto& [role, id] : spec.roles) {
        const std::string ptr = "/roles/" + pointer_escape(role);
        if (std::find(known_roles.begin(), known_roles.end(), role) == known_roles.end()) {
            std::string known;
            for (const auto& name : known_roles) known += (known.empty() ? "" : ", ") + name;
            r.fail(ptr, "unknown role '" + role + "' (known: " + known + ")");
        } else if (!ids.count(id)) {
            r.fail(ptr, "no particle with id '" + id + "'");
        }
    }

    // A constraint between two pinned particles has nothing to move: reject it where it is chosen.
    std::vector<double> k(spec.springs.size());
    std::vector<RigidMark> marks(spec.springs.size());
    for (std::size_t s = 0; s < spec.springs.size(); ++s) {
        k[s] = spec.springs[s].k;
        marks[s] = spec.springs[s].rigid;
    }
    const bool constraint_method = is_constraint_method(spec.integrator.name);
    const auto chosen = select_constraints(spec.integrator.constraints, k, marks);
    for (std::size_t s = 0; s < spec.springs.size(); ++s) {
        const auto& sp = spec.springs[s];
        if (sp.a >= n || sp.b >= n || !spec.particles[sp.a].pinned || !spec.particles[sp.b].pinned) continue;
        const std::string ends = "'" + spec.particles[sp.a].id + "' and '" + spec.particles[sp.b].id + "'";
        if (sp.rigid == 1)
            r.fail("/springs/" + std::to_string(s) + "/rigid",
                   "a rigid spring between two pinned particles (" + ends + ") cannot be a constraint");
        else if (constraint_method && chosen[s])
            r.fail("/springs/" + std::to_string(s),
                   "joins two pinned particles (" + ends + "): " + spec.integrator.name +
                       " cannot make it a constraint; set \"rigid\": false on it or choose springs with "
                       "/integrator/options/constraints");
    }
    return r.issues;
}

}  // namespace hooke::detail
