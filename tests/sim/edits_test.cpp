// Live edits: validated like a scene; a rejected edit changes nothing; an accepted one keeps the state.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "support/scenes.hpp"

using namespace hooke;
using nlohmann::json;

namespace {

Simulation running_top() {
    Simulation sim(make_top(TopParams{}));
    sim.step(100);
    return sim;
}

/// Everything observable about a simulation that a rejected edit must leave alone.
struct Fingerprint {
    std::uint64_t hash, revision;
    std::string scene;
    bool operator==(const Fingerprint&) const = default;
};
Fingerprint fingerprint(const Simulation& s) { return {s.hash(), s.revision(), scene_to_json_text(s.spec())}; }

std::string rejection(Simulation& sim, const json& edit) {
    try {
        sim.apply_edit(edit);
    } catch (const SceneError& e) {
        return e.issues().front().to_string();
    }
    return "(accepted)";
}

}  // namespace

TEST_CASE("catalogue of invalid edits: each is rejected with a pointer and leaves the model unchanged") {
    Simulation sim = running_top();
    const Fingerprint before = fingerprint(sim);
    const std::vector<std::pair<json, std::string>> cases = {
        {{{"op", "set_spring"}, {"index", 3}, {"k", -5}}, "/k: must be > 0, got -5"},
        {{{"op", "set_spring"}, {"index", 99}, {"k", 5}}, "/index: no spring 99"},
        {{{"op", "set_spring"}, {"index", 3}, {"c", -1}}, "/c: must be >= 0"},
        {{{"op", "set_spring"}, {"index", 3}, {"rest", 0}}, "/rest: must be > 0"},
        {{{"op", "set_spring"}, {"index", -1}}, "/index: must be an integer >= 0"},
        {{{"op", "set_particle"}, {"id", "r3"}, {"m", 0}}, "/m: must be > 0"},
        {{{"op", "set_particle"}, {"id", "nobody"}, {"m", 1}}, "/id: no particle with id 'nobody'"},
        {{{"op", "set_particle"}, {"id", "v"}, {"v", {1, 0, 0}}}, "/v: particle 'v' is pinned"},
        {{{"op", "set_particle"}, {"id", "r3"}, {"x", {0, 0}}}, "/x: must be an array of 3 numbers"},
        {{{"op", "set_particle"}, {"id", "r3"}, {"m", 2}, {"v", "fast"}}, "/v: must be an array of 3 numbers"},
        {{{"op", "add_spring"}, {"a", "v"}, {"b", "v"}, {"k", 10}}, "/b: a spring cannot join particle 'v' to itself"},
        {{{"op", "add_spring"}, {"a", "v"}, {"b", "zz"}, {"k", 10}}, "/b: no particle with id 'zz'"},
        {{{"op", "add_spring"}, {"a", "v"}, {"b", "p"}}, "/k: missing"},
        {{{"op", "add_particle"}, {"id", "p"}, {"x", {1, 1, 1}}}, "/id: duplicate id 'p'"},
        {{{"op", "add_particle"}, {"id", "q"}}, "/x: missing"},
        {{{"op", "remove_particle"}, {"id", "ghost"}}, "/id: no particle with id 'ghost'"},
        {{{"op", "remove_spring"}, {"index", 37}}, "/index: no spring 37"},
        {{{"op", "set_gravity"}, {"g", {0, 0, "down"}}}, "/g/2: must be a number"},
        {{{"op", "set_integrator"}, {"name", "magic"}}, "/name: unknown integrator 'magic'"},
        {{{"op", "set_dt"}, {"dt", 0}}, "/dt: must be > 0, got 0"},
        {{{"op", "teleport"}}, "/op: unknown edit 'teleport'"},
        {{{"op", "set_dt"}, {"dt", 1e-4}, {"extra", 1}}, "/extra: unknown field"},
        {json::array(), ": an edit must be a JSON object"},
    };
    CHECK(cases.size() >= 20);
    for (const auto& c : cases) {
        const auto& edit = c.first;  // named: CAPTURE's lambda captures it
        const auto& expected = c.second;
        CAPTURE(edit.dump());
        const std::string got = rejection(sim, edit);
        CHECK(got.find(expected) != std::string::npos);
        CHECK(fingerprint(sim) == before);
    }
}

TEST_CASE("a multi-field edit with one bad field changes nothing (all or nothing)") {
    Simulation sim = running_top();
    const Fingerprint before = fingerprint(sim);
    // the mass is fine and is applied first; the position lands on "p", a spring neighbour of r2
    const long ip = sim.model().index_of("p");
    const json xp = {sim.state().x[3 * std::size_t(ip)], sim.state().x[3 * std::size_t(ip) + 1], sim.state().x[3 * std::size_t(ip) + 2]};
    CHECK(rejection(sim, {{"op", "set_particle"}, {"id", "r2"}, {"m", 0.5}, {"x", xp}}).find("/x: would put particle 'r2' on top of 'p'") == 0);
    CHECK(fingerprint(sim).hash == before.hash);
    CHECK(fingerprint(sim).scene == before.scene);
    CHECK(sim.model().mass[std::size_t(sim.model().index_of("r2"))] == 1.0 / 24);
}

TEST_CASE("accepted edits keep the state and change the dynamics") {
    Simulation a = running_top();
    Simulation b = running_top();
    const double t = a.state().t;
    const std::vector<double> x = a.state().x;
    b.apply_edit({{"op", "set_spring"}, {"index", 0}, {"k", 2e5}});
    CHECK(b.state().t == t);
    CHECK(b.state().x == x);  // same state, new model revision
    CHECK(b.model().spring_k[0] == 2e5);
    CHECK(b.revision() > a.revision());
    a.step(200);
    b.step(200);
    CHECK(a.hash() != b.hash());
}

TEST_CASE("removing a particle remaps the state by id and drops its springs") {
    Simulation sim = running_top();
    const long ip = sim.model().index_of("p");
    const Vec3 xp{sim.state().x[3 * std::size_t(ip)], sim.state().x[3 * std::size_t(ip) + 1], sim.state().x[3 * std::size_t(ip) + 2]};
    const std::size_t springs = sim.model().n_springs();
    sim.apply_edit({{"op", "remove_particle"}, {"id", "r0"}});
    CHECK(sim.model().n == 13);
    CHECK(sim.model().n_springs() == springs - 4);  // two ring neighbours, to p, to v
    const long ip2 = sim.model().index_of("p");
    CHECK(sim.state().x[3 * std::size_t(ip2)] == xp[0]);
    CHECK(sim.state().x[3 * std::size_t(ip2) + 2] == xp[2]);
    CHECK(sim.model().index_of("r0") == -1);
}

TEST_CASE("pinning and unpinning moves a particle in and out of the unknowns, keeping its position") {
    Simulation sim = running_top();
    const long i = sim.model().index_of("r5");
    const double x = sim.state().x[3 * std::size_t(i)];
    sim.set_particle_pinned("r5", true);
    CHECK(sim.model().n_free == 12);
    const long j = sim.model().index_of("r5");
    CHECK(std::size_t(j) >= sim.model().n_free);
    CHECK(sim.state().x[3 * std::size_t(j)] == x);
    CHECK(sim.state().v[3 * std::size_t(j)] == 0);
    sim.step(50);
    CHECK(sim.state().x[3 * std::size_t(j)] == x);  // held fixed
    // rest lengths did not change with the pin
    Simulation fresh(make_top(TopParams{}));
    CHECK(sim.model().spring_rest == fresh.model().spring_rest);
    sim.set_particle_pinned("r5", false);
    CHECK(sim.model().n_free == 13);
}

TEST_CASE("add a spring between two particles: rest length is their current distance") {
    Simulation sim = running_top();
    const std::size_t idx = sim.add_spring("r0", "r6", 1e5, 0);
    const auto& m = sim.model();
    const std::size_t a = m.spring_a[idx], b = m.spring_b[idx];
    double d2 = 0;
    for (int c = 0; c < 3; ++c) d2 += std::pow(sim.state().x[3 * b + c] - sim.state().x[3 * a + c], 2);
    CHECK(m.spring_rest[idx] == doctest::Approx(std::sqrt(d2)).epsilon(1e-15));
    sim.remove_spring(idx);
    CHECK(sim.model().n_springs() == 37);
}

TEST_CASE("edits move the energy reference by the work they inject, so the monitor stays quiet") {
    Simulation sim = running_top();
    const double drift = sim.diagnostics().total - sim.energy_reference();  // integration error so far
    const double e_before = sim.diagnostics().total;
    sim.apply_edit({{"op", "set_particle"}, {"id", "r1"}, {"v", {10, 10, 10}}});
    CHECK(std::fabs(sim.diagnostics().total - e_before) > 10);  // the edit changed E by > 10 J
    CHECK(sim.diagnostics().total - sim.energy_reference() == doctest::Approx(drift).epsilon(1e-9));
    sim.step(400);
    CHECK(sim.status() == RunStatus::ok);
}

TEST_CASE("snapshot and restore come back to the same state and model") {
    Simulation sim = running_top();
    const Snapshot snap = sim.snapshot();
    const std::uint64_t h = sim.hash();
    sim.step(100);
    sim.set_spring(2, 3e5, std::nullopt, std::nullopt);
    sim.restore(snap);
    CHECK(sim.hash() == h);
    CHECK(sim.model().spring_k[2] == 1e6);
    sim.reset();
    CHECK(sim.state().t == 0);
}
