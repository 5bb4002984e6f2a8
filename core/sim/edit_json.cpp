// Simulation::apply_edit: one live edit as JSON (docs/scene-format.md, "Live edits"), dispatched to
// the typed edit methods. Field errors name the pointer inside the edit message ("/k: must be > 0").
#include <nlohmann/json.hpp>

#include "hooke/simulation.hpp"
#include "scenes/json_reader.hpp"

namespace hooke {

using nlohmann::json;

namespace {

struct EditReader {
    const json& e;
    detail::JsonReader r;

    void done() {
        if (!r.issues.empty()) throw SceneError(std::move(r.issues));
    }
    std::optional<double> num(const char* key) {
        double x = 0;
        if (r.number(e, "", key, x)) return x;
        return std::nullopt;
    }
    std::optional<Vec3> vec(const char* key) {
        Vec3 a{};
        if (r.vec3(e, "", key, a)) return a;
        return std::nullopt;
    }
    std::string str(const char* key) {
        std::string s;
        if (!e.contains(key)) r.fail(std::string("/") + key, "missing");
        else r.string(e, "", key, s);
        return s;
    }
    std::size_t index(const char* key) {
        auto it = e.find(key);
        if (it == e.end()) {
            r.fail(std::string("/") + key, "missing");
            return 0;
        }
        if (!it->is_number_integer() || it->get<long long>() < 0) {
            r.fail(std::string("/") + key, "must be an integer >= 0");
            return 0;
        }
        return std::size_t(it->get<long long>());
    }
    /// The spring an edit addresses: by "id" (a spring id) or by "index" (scene order), one of them.
    std::size_t spring(const Simulation& sim) {
        const bool by_id = e.contains("id"), by_index = e.contains("index");
        if (by_id && by_index) {
            r.fail("/id", "give the spring's id or its index, not both");
            return 0;
        }
        if (!by_id) return index("index");  // reports "/index: missing" when neither is there
        std::string id;
        if (!r.string(e, "", "id", id)) return 0;
        done();  // field errors first; then a missing spring is the one problem
        return sim.spring_index(id);
    }
};

}  // namespace

void Simulation::apply_edit(const json& e) {
    if (!e.is_object()) throw SceneError("", "an edit must be a JSON object with an \"op\"");
    auto op_it = e.find("op");
    if (op_it == e.end() || !op_it->is_string()) throw SceneError("/op", "missing (one of set_particle, add_particle, "
                                                                           "remove_particle, set_spring, add_spring, remove_spring, "
                                                                           "set_gravity, set_integrator, set_dt, set_springs, set_particles, set_plane)");
    const std::string op = op_it->get<std::string>();
    EditReader in{e, {}};
    if (op == "set_particle") {
        in.r.only(e, "", {"op", "id", "m", "x", "v", "pinned"});
        const std::string id = in.str("id");
        auto m = in.num("m");
        auto x = in.vec("x");
        auto v = in.vec("v");
        bool pinned = false;
        const bool has_pinned = in.r.boolean(e, "", "pinned", pinned);
        in.done();
        // All-or-nothing: several fields are applied one by one; a later rejection rolls back.
        const Snapshot before = snapshot();
        const auto blown = blowup_;
        const std::uint64_t revision = revision_;
        try {
            if (m) set_particle_mass(id, *m);
            if (has_pinned) set_particle_pinned(id, pinned);
            if (x) set_particle_position(id, *x);
            if (v) set_particle_velocity(id, *v);
        } catch (...) {
            if (revision_ != revision) {  // an earlier field was applied: take it back
                restore(before);
                revision_ = revision;
            }
            blowup_ = blown;
            throw;
        }
    } else if (op == "add_particle") {
        in.r.only(e, "", {"op", "id", "m", "x", "v", "pinned"});
        ParticleSpec p;
        if (e.contains("id")) p.id = in.str("id");
        if (!e.contains("x")) in.r.fail("/x", "missing (position [x, y, z] in m)");
        if (auto x = in.vec("x")) p.x = *x;
        if (auto v = in.vec("v")) p.v = *v;
        if (auto m = in.num("m")) p.m = *m;
        in.r.boolean(e, "", "pinned", p.pinned);
        in.done();
        add_particle(p);
    } else if (op == "remove_particle") {
        in.r.only(e, "", {"op", "id"});
        const std::string id = in.str("id");
        in.done();
        remove_particle(id);
    } else if (op == "set_spring") {
        in.r.only(e, "", {"op", "id", "index", "k", "c", "rest"});
        const std::size_t index = in.spring(*this);
        auto k = in.num("k");
        auto c = in.num("c");
        auto rest = in.num("rest");
        in.done();
        set_spring(index, k, c, rest);
    } else if (op == "add_spring") {
        in.r.only(e, "", {"op", "id", "a", "b", "k", "c", "rest", "index"});
        const std::string a = in.str("a"), b = in.str("b");
        auto k = in.num("k");
        auto c = in.num("c");
        auto rest = in.num("rest");
        if (!k) in.r.fail("/k", "missing (stiffness in N/m)");
        std::string id;
        if (in.r.string(e, "", "id", id) && id.empty()) in.r.fail("/id", "must not be empty");
        std::optional<std::size_t> at;
        if (e.contains("index")) at = in.index("index");
        in.done();
        add_spring(a, b, *k, c.value_or(0.0), rest, id, at);
    } else if (op == "remove_spring") {
        in.r.only(e, "", {"op", "id", "index"});
        const std::size_t index = in.spring(*this);
        in.done();
        remove_spring(index);
    } else if (op == "set_gravity") {
        in.r.only(e, "", {"op", "g"});
        auto g = in.vec("g");
        if (!g && !e.contains("g")) in.r.fail("/g", "missing (gravity [x, y, z] in m/s^2)");
        in.done();
        set_gravity(*g);
    } else if (op == "set_integrator") {
        in.r.only(e, "", {"op", "name"});
        const std::string name = in.str("name");
        in.done();
        set_integrator(name);
    } else if (op == "set_dt") {
        in.r.only(e, "", {"op", "dt"});
        auto dt = in.num("dt");
        if (!dt && !e.contains("dt")) in.r.fail("/dt", "missing (time step in s)");
        in.done();
        set_dt(*dt);
    } else if (op == "set_springs") {
        in.r.only(e, "", {"op", "ids", "k", "c", "scale_k", "scale_c"});
        std::vector<std::size_t> indices;
        auto ids = e.find("ids");
        if (ids == e.end()) in.r.fail("/ids", "missing (\"all\" or a list of spring ids or indices)");
        else if (ids->is_string() && *ids == "all") {
            for (std::size_t i = 0; i < spec_.springs.size(); ++i) indices.push_back(i);
        } else if (ids->is_array() && !ids->empty()) {
            for (std::size_t i = 0; i < ids->size(); ++i) {
                const json& v = (*ids)[i];
                const std::string ptr = "/ids/" + std::to_string(i);
                if (v.is_string()) {
                    if (auto at = spec_.find_spring(v.get<std::string>())) indices.push_back(*at);
                    else in.r.fail(ptr, "no spring with id '" + v.get<std::string>() + "'");
                } else if (v.is_number_integer() && v.get<long long>() >= 0) {
                    indices.push_back(std::size_t(v.get<long long>()));
                } else {
                    in.r.fail(ptr, "must be a spring id (string) or index (integer >= 0)");
                }
            }
        } else {
            in.r.fail("/ids", "must be \"all\" or a non-empty list of spring ids or indices");
        }
        auto k = in.num("k");
        auto c = in.num("c");
        auto scale_k = in.num("scale_k");
        auto scale_c = in.num("scale_c");
        in.done();
        set_springs(indices, k, c, scale_k, scale_c);
    } else if (op == "set_particles") {
        in.r.only(e, "", {"op", "ids", "m", "scale_m", "pinned"});
        std::vector<std::string> list;
        auto ids = e.find("ids");
        if (ids == e.end()) in.r.fail("/ids", "missing (\"all\" or a list of particle ids)");
        else if (ids->is_string() && *ids == "all") {
            for (const auto& p : spec_.particles) list.push_back(p.id);
        } else if (ids->is_array() && !ids->empty()) {
            for (std::size_t i = 0; i < ids->size(); ++i) {
                if ((*ids)[i].is_string()) list.push_back((*ids)[i].get<std::string>());
                else in.r.fail("/ids/" + std::to_string(i), "must be a particle id (string)");
            }
        } else {
            in.r.fail("/ids", "must be \"all\" or a non-empty list of particle ids");
        }
        auto m = in.num("m");
        auto scale_m = in.num("scale_m");
        bool pinned = false;
        const bool has_pinned = in.r.boolean(e, "", "pinned", pinned);
        in.done();
        set_particles(list, m, scale_m, has_pinned ? std::optional<bool>(pinned) : std::nullopt);
    } else if (op == "set_plane") {
        in.r.only(e, "", {"op", "index", "friction", "strength", "damping", "reach", "normal", "point"});
        const std::size_t index = in.index("index");
        PlaneEdit pe;
        pe.friction = in.num("friction");
        pe.strength = in.num("strength");
        pe.damping = in.num("damping");
        pe.reach = in.num("reach");
        pe.normal = in.vec("normal");
        pe.point = in.vec("point");
        in.done();
        if (!pe.friction && !pe.strength && !pe.damping && !pe.reach && !pe.normal && !pe.point)
            throw SceneError("", "nothing to set: give friction, strength, damping, reach, normal or point");
        set_plane(index, pe);
    } else {
        throw SceneError("/op", "unknown edit '" + op + "'");
    }
}

json Simulation::edited_values(const json& edits) const {
    json springs = json::array(), particles = json::array();
    std::vector<bool> spring_seen(model_.n_springs(), false), particle_seen(model_.n, false);
    auto each = [&](const json& e) {
        if (!e.is_object()) return;
        const auto op = e.value("op", std::string());
        long s = -1;
        if (op == "set_spring" || op == "add_spring") {
            if (auto id = e.find("id"); id != e.end() && id->is_string()) {
                if (auto i = spec_.find_spring(id->get<std::string>())) s = long(*i);
            } else if (auto ix = e.find("index"); ix != e.end() && ix->is_number_integer() && op == "set_spring") {
                s = ix->get<long long>() < long(model_.n_springs()) ? long(ix->get<long long>()) : -1;
            }
        }
        if (op == "set_springs") {  // every spring it named (the list of ids or indices, or all)
            auto ids = e.find("ids");
            std::vector<long> list;
            if (ids != e.end() && ids->is_string()) for (std::size_t i = 0; i < model_.n_springs(); ++i) list.push_back(long(i));
            else if (ids != e.end() && ids->is_array())
                for (const auto& v : *ids) {
                    if (v.is_string()) { if (auto i = spec_.find_spring(v.get<std::string>())) list.push_back(long(*i)); }
                    else if (v.is_number_integer() && v.get<long long>() >= 0 && v.get<long long>() < long(model_.n_springs())) list.push_back(long(v.get<long long>()));
                }
            for (long q : list)
                if (!spring_seen[std::size_t(q)]) {
                    spring_seen[std::size_t(q)] = true;
                    springs.push_back({{"index", q}, {"id", model_.spring_ids[std::size_t(q)]}, {"k", model_.spring_k[std::size_t(q)]},
                                       {"c", model_.spring_c[std::size_t(q)]}, {"rest", model_.spring_rest[std::size_t(q)]}});
                }
        }
        if (op == "set_particles") {
            auto ids = e.find("ids");
            std::vector<long> list;
            if (ids != e.end() && ids->is_string()) for (std::size_t i = 0; i < model_.n; ++i) list.push_back(long(i));
            else if (ids != e.end() && ids->is_array())
                for (const auto& v : *ids)
                    if (v.is_string()) list.push_back(model_.index_of(v.get<std::string>()));
            for (long p : list)
                if (p >= 0 && !particle_seen[std::size_t(p)]) {
                    particle_seen[std::size_t(p)] = true;
                    particles.push_back({{"index", p}, {"id", model_.ids[std::size_t(p)]}, {"m", model_.mass[std::size_t(p)]},
                                         {"pinned", std::size_t(p) >= model_.n_free}});
                }
        }
        if (s >= 0 && !spring_seen[std::size_t(s)]) {
            const auto k = std::size_t(s);
            spring_seen[k] = true;
            springs.push_back({{"index", k}, {"id", model_.spring_ids[k]}, {"k", model_.spring_k[k]},
                               {"c", model_.spring_c[k]}, {"rest", model_.spring_rest[k]}});
        }
        if (op == "set_particle" || op == "add_particle") {
            auto id = e.find("id");
            const long p = id != e.end() && id->is_string() ? model_.index_of(id->get<std::string>()) : -1;
            if (p >= 0 && !particle_seen[std::size_t(p)]) {
                particle_seen[std::size_t(p)] = true;
                particles.push_back({{"index", p}, {"id", model_.ids[std::size_t(p)]}, {"m", model_.mass[std::size_t(p)]},
                                     {"pinned", std::size_t(p) >= model_.n_free}});
            }
        }
    };
    if (edits.is_array())
        for (const auto& e : edits) each(e);
    else
        each(edits);
    return json{{"dt", spec_.integrator.dt}, {"integrator", spec_.integrator.name}, {"springs", springs}, {"particles", particles}};
}

}  // namespace hooke
