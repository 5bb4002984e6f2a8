// Scene JSON -> SceneSpec (docs/scene-format.md). Every problem is collected with its JSON pointer.
#include <cmath>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "hooke/scene.hpp"
#include "hooke/json_guard.hpp"
#include "scenes/check.hpp"
#include "scenes/json_reader.hpp"
#include "scenes/locate_error.hpp"

namespace hooke {

using nlohmann::json;
using detail::JsonReader;

SceneError::SceneError(std::vector<Issue> issues)
    : std::runtime_error([&] {
          std::string s;
          for (const auto& i : issues) {
              if (!s.empty()) s += '\n';
              s += i.to_string();
          }
          return s.empty() ? std::string("invalid scene") : s;
      }()),
      issues_(std::move(issues)) {}

const std::vector<std::string>& role_names() {
    static const std::vector<std::string> names = {"pivot", "axis"};
    return names;
}

const Roles& legacy_roles() {
    static const Roles roles = {{"pivot", "v"}, {"axis", "p"}};
    return roles;
}

std::optional<std::size_t> SceneSpec::find(std::string_view id) const {
    for (std::size_t i = 0; i < particles.size(); ++i)
        if (particles[i].id == id) return i;
    return std::nullopt;
}

std::optional<std::size_t> SceneSpec::find_spring(std::string_view id) const {
    for (std::size_t i = 0; i < springs.size(); ++i)
        if (springs[i].id == id) return i;
    return std::nullopt;
}

std::string SceneSpec::free_spring_id() const {
    std::set<std::string_view> used;
    for (const auto& s : springs) used.insert(s.id);
    for (std::size_t k = springs.size();; ++k)
        if (std::string id = "s" + std::to_string(k); !used.count(id)) return id;
}

void fill_spring_ids(SceneSpec& spec) {
    std::set<std::string> used;
    for (const auto& sp : spec.springs)
        if (!sp.id.empty()) used.insert(sp.id);
    std::vector<std::size_t> clashing;  // springs whose "s<index>" a named spring has
    for (std::size_t s = 0; s < spec.springs.size(); ++s) {
        if (!spec.springs[s].id.empty()) continue;
        if (used.insert("s" + std::to_string(s)).second) spec.springs[s].id = "s" + std::to_string(s);
        else clashing.push_back(s);
    }
    std::size_t k = spec.springs.size();
    for (std::size_t s : clashing) {
        while (used.count("s" + std::to_string(k))) ++k;
        spec.springs[s].id = "s" + std::to_string(k);
        used.insert(spec.springs[s].id);
    }
}

namespace {

struct Defaults {
    double k = 0, c = 0, m = 1;
    bool has_k = false;
};

Defaults read_defaults(JsonReader& r, const json& doc) {
    Defaults d;
    auto it = doc.find("defaults");
    if (it == doc.end()) return d;
    if (!it->is_object()) {
        r.fail("/defaults", "must be an object");
        return d;
    }
    r.only(*it, "/defaults", {"k", "c", "m"});
    d.has_k = r.number(*it, "/defaults", "k", d.k);
    if (d.has_k) r.positive("/defaults/k", d.k);
    if (r.number(*it, "/defaults", "c", d.c)) r.non_negative("/defaults/c", d.c);
    if (r.number(*it, "/defaults", "m", d.m)) r.positive("/defaults/m", d.m);
    return d;
}

void read_particles(JsonReader& r, const json& doc, const Defaults& d, SceneSpec& spec) {
    auto it = doc.find("particles");
    if (it == doc.end()) {
        r.fail("/particles", "missing (a scene needs at least one particle)");
        return;
    }
    if (!it->is_array()) {
        r.fail("/particles", "must be an array");
        return;
    }
    for (std::size_t i = 0; i < it->size(); ++i) {
        const json& pj = (*it)[i];
        const std::string ptr = "/particles/" + std::to_string(i);
        ParticleSpec p;
        p.id = std::to_string(i);
        p.m = d.m;
        if (!pj.is_object()) {
            r.fail(ptr, "must be an object");
            spec.particles.push_back(p);
            continue;
        }
        r.only(pj, ptr, {"id", "x", "v", "m", "pinned"});
        r.string(pj, ptr, "id", p.id);
        if (!pj.contains("x")) r.fail(ptr + "/x", "missing (position [x, y, z] in m)");
        r.vec3(pj, ptr, "x", p.x);
        r.vec3(pj, ptr, "v", p.v);
        r.number(pj, ptr, "m", p.m);  // values are checked by check_spec()
        r.boolean(pj, ptr, "pinned", p.pinned);
        spec.particles.push_back(p);
    }
}

/// A spring end: a particle id (string) or a scene index (non-negative integer).
bool read_end(JsonReader& r, const json& sj, const std::string& ptr, const char* key,
              const std::map<std::string, std::size_t>& by_id, std::size_t n, std::size_t& out) {
    auto it = sj.find(key);
    const std::string p = ptr + "/" + key;
    if (it == sj.end()) {
        r.fail(p, "missing (a particle id or index)");
        return false;
    }
    if (it->is_string()) {
        auto f = by_id.find(it->get<std::string>());
        if (f == by_id.end()) {
            r.fail(p, "no particle with id '" + it->get<std::string>() + "'");
            return false;
        }
        out = f->second;
        return true;
    }
    if (it->is_number_integer() && it->get<long long>() >= 0) {
        const auto idx = static_cast<std::size_t>(it->get<long long>());
        if (idx >= n) {
            r.fail(p, "particle index " + std::to_string(idx) + " out of range (" + std::to_string(n) + " particles)");
            return false;
        }
        out = idx;
        return true;
    }
    r.fail(p, "must be a particle id (string) or index (integer >= 0)");
    return false;
}

void read_springs(JsonReader& r, const json& doc, const Defaults& d, SceneSpec& spec) {
    auto it = doc.find("springs");
    if (it == doc.end()) return;
    if (!it->is_array()) {
        r.fail("/springs", "must be an array");
        return;
    }
    std::map<std::string, std::size_t> by_id;
    for (std::size_t i = 0; i < spec.particles.size(); ++i) by_id.emplace(spec.particles[i].id, i);
    for (std::size_t s = 0; s < it->size(); ++s) {
        const json& sj = (*it)[s];
        const std::string ptr = "/springs/" + std::to_string(s);
        if (!sj.is_object()) {
            r.fail(ptr, "must be an object");
            continue;
        }
        r.only(sj, ptr, {"id", "a", "b", "k", "c", "rest", "rigid"});
        SpringSpec sp;
        if (r.string(sj, ptr, "id", sp.id) && sp.id.empty()) r.fail(ptr + "/id", "must not be empty");
        sp.k = d.k;
        sp.c = d.c;
        bool ok = read_end(r, sj, ptr, "a", by_id, spec.particles.size(), sp.a);
        ok = read_end(r, sj, ptr, "b", by_id, spec.particles.size(), sp.b) && ok;
        if (!r.number(sj, ptr, "k", sp.k) && !d.has_k && !sj.contains("k"))
            r.fail(ptr + "/k", "missing (stiffness in N/m; or set /defaults/k)");
        r.number(sj, ptr, "c", sp.c);
        double rest = 0;
        if (r.number(sj, ptr, "rest", rest)) sp.rest = rest;
        bool rigid = false;
        if (r.boolean(sj, ptr, "rigid", rigid)) sp.rigid = rigid ? 1 : 0;
        if (ok) spec.springs.push_back(sp);
        else spec.springs.push_back(SpringSpec{0, 0, 1, 0, std::nullopt, sp.id});  // keep indices aligned
    }
    fill_spring_ids(spec);
}

void read_planes(JsonReader& r, const json& doc, SceneSpec& spec) {
    auto it = doc.find("planes");
    if (it == doc.end()) return;
    if (!it->is_array()) {
        r.fail("/planes", "must be an array");
        return;
    }
    for (std::size_t i = 0; i < it->size(); ++i) {
        const json& pj = (*it)[i];
        const std::string ptr = "/planes/" + std::to_string(i);
        if (!pj.is_object()) {
            r.fail(ptr, "must be an object");
            continue;
        }
        r.only(pj, ptr, {"point", "normal", "reach", "strength", "friction", "damping"});
        PlaneSpec pl;
        r.vec3(pj, ptr, "point", pl.point);
        r.vec3(pj, ptr, "normal", pl.normal);
        r.number(pj, ptr, "reach", pl.reach);
        r.number(pj, ptr, "strength", pl.strength);
        r.number(pj, ptr, "friction", pl.friction);
        r.number(pj, ptr, "damping", pl.damping);
        spec.planes.push_back(pl);
    }
}

/// integrator.options.constraints: "all" | "none" | "marked" | {"k_min": K > 0}.
void read_constraints(JsonReader& r, const json& c, ConstraintSelection& out) {
    const std::string ptr = "/integrator/options/constraints";
    const std::string expected = "must be \"all\", \"none\", \"marked\" or {\"k_min\": K} (K > 0 in N/m)";
    using Mode = ConstraintSelection::Mode;
    if (c.is_string()) {
        const std::string v = c.get<std::string>();
        if (v == "all") out.mode = Mode::all;
        else if (v == "none") out.mode = Mode::none;
        else if (v == "marked") out.mode = Mode::marked;
        else r.fail(ptr, expected + ", got \"" + v + "\"");
        return;
    }
    if (!c.is_object()) {
        r.fail(ptr, expected);
        return;
    }
    r.only(c, ptr, {"k_min"});
    if (!c.contains("k_min")) {
        r.fail(ptr + "/k_min", "missing (the least stiffness [N/m] of a spring made a constraint)");
        return;
    }
    double k = 0;
    if (r.number(c, ptr, "k_min", k)) {
        if (std::isfinite(k) && k > 0) {
            out.mode = Mode::k_min;
            out.k_min = k;
        } else {
            r.fail(ptr + "/k_min", "must be a finite number > 0 [N/m], got " + detail::fmt_num(k));
        }
    }
}

void read_integrator(JsonReader& r, const json& doc, SceneSpec& spec) {
    auto it = doc.find("integrator");
    if (it == doc.end()) return;
    if (!it->is_object()) {
        r.fail("/integrator", "must be an object");
        return;
    }
    r.only(*it, "/integrator", {"name", "dt", "options"});
    r.string(*it, "/integrator", "name", spec.integrator.name);
    r.number(*it, "/integrator", "dt", spec.integrator.dt);
    auto o = it->find("options");
    if (o == it->end()) return;
    if (!o->is_object()) {
        r.fail("/integrator/options", "must be an object of numbers");
        return;
    }
    for (auto e = o->begin(); e != o->end(); ++e) {
        if (e.key() == "constraints") {
            read_constraints(r, e.value(), spec.integrator.constraints);
            continue;
        }
        if (e.key() == "measure") {  // the accuracy dial's error measure
            const std::string ptr = "/integrator/options/measure";
            if (spec.integrator.name != "auto")
                r.fail(ptr, "only the integrator \"auto\" (the accuracy dial) has this option");
            else if (!e.value().is_string() || (e.value() != "position" && e.value() != "observable"))
                r.fail(ptr, "must be \"position\" (particle position error [m]) or \"observable\" (the relative "
                            "error of the scene's period or its top's nutation period and precession rate), got " +
                                e.value().dump());
            else
                spec.integrator.text_options["measure"] = e.value().get<std::string>();
            continue;
        }
        if (e.key() == "planes") {  // rattle and rattle4: planes as constraints or penalty forces
            if (!e.value().is_string() || (e.value() != "constraint" && e.value() != "penalty"))
                r.fail("/integrator/options/planes",
                       "must be \"constraint\" (rattle and rattle4 keep particles on the plane's side as "
                       "inequality constraints, the default) or \"penalty\" (the planes' repulsion and barrier), got " +
                           e.value().dump());
            else
                spec.integrator.text_options["planes"] = e.value().get<std::string>();
            continue;
        }
        double x = 0;
        if (r.number(*o, "/integrator/options", e.key().c_str(), x)) spec.integrator.options[e.key()] = x;
    }
}

void read_roles(JsonReader& r, const json& doc, SceneSpec& spec) {
    auto it = doc.find("roles");
    if (it == doc.end()) {
        // A file from before roles existed: its top's particles are known by their ids.
        bool all = true;
        for (const auto& [role, id] : legacy_roles()) all = all && spec.find(id).has_value();
        if (all) spec.roles = legacy_roles();
        return;
    }
    if (!it->is_object()) {
        r.fail("/roles", "must be an object of role -> particle id, e.g. {\"pivot\": \"tip\", \"axis\": \"top\"}");
        return;
    }
    for (auto e = it->begin(); e != it->end(); ++e) {
        std::string id;
        if (r.string(*it, "/roles", e.key().c_str(), id)) spec.roles[e.key()] = id;  // checked by check_spec()
    }
}

}  // namespace

SceneSpec parse_scene_json(const json& doc, const Limits& limits) {
    JsonReader r;
    SceneSpec spec;
    if (!doc.is_object()) throw SceneError("", "a scene must be a JSON object");
    r.only(doc, "", {"name", "description", "gravity", "defaults", "particles", "springs", "planes", "integrator", "roles"});
    r.string(doc, "", "name", spec.name);
    r.string(doc, "", "description", spec.description);
    r.vec3(doc, "", "gravity", spec.gravity);
    // Check the counts before reading arrays element by element, so an oversized scene fails fast.
    auto count = [&](const char* key) { auto it = doc.find(key); return it != doc.end() && it->is_array() ? it->size() : 0; };
    if (count("particles") > limits.max_particles)
        throw SceneError("/particles", std::to_string(count("particles")) + " particles exceed the limit of " +
                                             std::to_string(limits.max_particles));
    if (count("springs") > limits.max_springs)
        throw SceneError("/springs", std::to_string(count("springs")) + " springs exceed the limit of " +
                                           std::to_string(limits.max_springs));
    const Defaults d = read_defaults(r, doc);
    read_particles(r, doc, d, spec);
    read_springs(r, doc, d, spec);
    read_planes(r, doc, spec);
    read_integrator(r, doc, spec);
    read_roles(r, doc, spec);
    // Semantic checks run on whatever could be read, so one pass reports every problem; an element
    // the reader already reported (e.g. an unresolved spring end) is not checked again.
    auto element = [](const std::string& p) {
        const auto second = p.find('/', 1);
        return second == std::string::npos ? p : p.substr(0, p.find('/', second + 1));
    };
    std::vector<Issue> all = r.issues;
    for (auto& issue : detail::check_spec(spec, limits)) {
        bool seen = false;
        for (const auto& prior : r.issues) seen = seen || element(prior.pointer) == element(issue.pointer);
        if (!seen) all.push_back(std::move(issue));
    }
    if (!all.empty()) throw SceneError(std::move(all));
    return spec;
}

SceneSpec parse_scene(std::string_view text, const Limits& limits) {
    json doc;
    try {
        doc = parse_json_guarded(text, json_no_size_limit);
    } catch (const JsonInputError& guard) {
        if (guard.code != "bad_json") throw SceneError("", guard.code + ": " + guard.what());
        try {
            doc = json::parse(text.begin(), text.end());  // fails the same way; for its exception
        } catch (const json::exception& e) {
            // Name the value the parser was reading (e.g. a number that overflows to infinity).
            std::string pointer, message = e.what();
            detail::locate_json_error(text, pointer, message);
            if (auto close = message.find("] "); message.rfind("[json.exception.", 0) == 0 && close != std::string::npos)
                message = message.substr(close + 2);
            if (message.find("number overflow") != std::string::npos)
                throw SceneError(pointer, "must be a finite number (" + message + ")");
            throw SceneError(pointer, "not valid JSON: " + message);
        }
    }
    return parse_scene_json(doc, limits);
}

std::vector<Issue> validate_scene(std::string_view text, const Limits& limits) {
    try {
        parse_scene(text, limits);
        return {};
    } catch (const SceneError& e) {
        return e.issues();
    }
}

}  // namespace hooke
