// Bulk edits (set_springs, set_particles) and plane edits (set_plane): one all-or-nothing edit in
// core, errors with pointers into the edit, and the advisor's omega_max scaling as sqrt(k).
#include <doctest/doctest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "hooke/generators.hpp"
#include "hooke/simulation.hpp"

using namespace hooke;
using nlohmann::json;

namespace {
std::string pointer_of(Simulation& sim, const json& edit) {
    try {
        sim.apply_edit(edit);
    } catch (const SceneError& e) {
        return e.issues().front().pointer;
    }
    return "(accepted)";
}
SceneSpec floor_drop() {
    SceneSpec s;
    s.name = "drop";
    s.gravity = {0, 0, -9.81};
    s.particles.push_back({"a", {0, 0, 0.5}, {0, 0, 0}, 1.0, false});
    s.particles.push_back({"b", {0.3, 0, 0.5}, {0, 0, 0}, 1.0, false});
    s.springs.push_back({0, 1, 1e4, 0, std::nullopt, {}});
    PlaneSpec floor;
    s.planes.push_back(floor);
    return s;
}
}  // namespace

TEST_CASE("set_springs: k x 4 on every spring of the cube doubles the advisor's omega_max (sqrt of the factor)") {
    Simulation sim(make_cube(CubeParams{}));
    const double w0 = sim.advisor().omega_max;
    const auto rev = sim.revision();
    sim.apply_edit(json{{"op", "set_springs"}, {"ids", "all"}, {"scale_k", 4.0}});
    CHECK(sim.revision() == rev + 1);  // one install for all 28 springs
    for (std::size_t s = 0; s < sim.model().n_springs(); ++s) CHECK(sim.model().spring_k[s] == 4 * 1e5);
    const double w1 = sim.advisor().omega_max;
    CHECK(w1 / w0 == doctest::Approx(2.0).epsilon(1e-6));
    // and back: x 1/4, by a list of ids and indices
    json ids = json::array();
    for (std::size_t s = 0; s < sim.model().n_springs(); ++s) ids.push_back(s % 2 ? json(sim.model().spring_ids[s]) : json(s));
    sim.apply_edit(json{{"op", "set_springs"}, {"ids", ids}, {"scale_k", 0.25}});
    CHECK(sim.advisor().omega_max == doctest::Approx(w0).epsilon(1e-6));
}

TEST_CASE("set_springs: all or nothing, errors name the entry") {
    Simulation sim(make_cube(CubeParams{}));
    const auto rev = sim.revision();
    const auto k0 = sim.model().spring_k;
    CHECK(pointer_of(sim, {{"op", "set_springs"}, {"ids", {0, 1, "s999"}}, {"k", 2e5}}) == "/ids/2");
    CHECK(pointer_of(sim, {{"op", "set_springs"}, {"ids", {0, 99}}, {"k", 2e5}}) == "/ids/1");
    CHECK(pointer_of(sim, {{"op", "set_springs"}, {"ids", "all"}, {"k", -1}}) == "/k");
    CHECK(pointer_of(sim, {{"op", "set_springs"}, {"ids", "all"}, {"k", 1}, {"scale_k", 2}}) == "/scale_k");
    CHECK(pointer_of(sim, {{"op", "set_springs"}, {"ids", "all"}}) == "");
    CHECK(pointer_of(sim, {{"op", "set_springs"}, {"ids", json::array()}, {"k", 1}}) == "/ids");
    CHECK(pointer_of(sim, {{"op", "set_springs"}, {"ids", "all"}, {"q", 1}}) == "/q");
    CHECK(sim.revision() == rev);
    CHECK(sim.model().spring_k == k0);
    sim.apply_edit(json{{"op", "set_springs"}, {"ids", {"s0", "s1"}}, {"c", 3.0}});
    CHECK(sim.model().spring_c[0] == 3.0);
    CHECK(sim.model().spring_c[1] == 3.0);
    CHECK(sim.model().spring_c[2] == CubeParams{}.c);  // the others keep theirs
}

TEST_CASE("set_particles: mass and pinned on several particles at once") {
    Simulation sim(make_cube(CubeParams{}));
    const double m0 = sim.model().mass[0];
    sim.apply_edit(json{{"op", "set_particles"}, {"ids", "all"}, {"scale_m", 2.0}});
    for (double m : sim.model().mass) CHECK(m == 2 * m0);
    const std::string a = sim.model().ids[0], b = sim.model().ids[1];
    const std::size_t free0 = sim.model().n_free;
    sim.apply_edit(json{{"op", "set_particles"}, {"ids", {a, b}}, {"pinned", true}, {"m", 3.0}});
    CHECK(sim.model().n_free == free0 - 2);
    CHECK(sim.model().mass[std::size_t(sim.model().index_of(a))] == 3.0);
    const auto rev = sim.revision();
    CHECK(pointer_of(sim, {{"op", "set_particles"}, {"ids", {a, "zz"}}, {"m", 1.0}}) == "/ids/1");
    CHECK(pointer_of(sim, {{"op", "set_particles"}, {"ids", {a}}, {"m", 0.0}}) == "/m");
    CHECK(sim.revision() == rev);
}

TEST_CASE("set_plane: friction, strength, damping, reach, normal and point as live edits, validated") {
    Simulation sim(floor_drop());
    sim.apply_edit(json{{"op", "set_plane"}, {"index", 0}, {"friction", 0.4}, {"damping", 2.0}});
    CHECK(sim.model().planes[0].friction == 0.4);
    CHECK(sim.model().planes[0].damping == 2.0);
    CHECK(sim.model().terms.plane_friction);
    sim.apply_edit(json{{"op", "set_plane"}, {"index", 0}, {"normal", {0, 0, 2}}, {"strength", 2e-3}, {"reach", 0.1}});
    CHECK(sim.model().planes[0].normal[2] == 1.0);  // normalised
    CHECK(sim.model().planes[0].strength == 2e-3);
    CHECK(sim.model().planes[0].reach == 0.1);
    const auto rev = sim.revision();
    CHECK(pointer_of(sim, {{"op", "set_plane"}, {"index", 3}, {"friction", 0.1}}) == "/index");
    CHECK(pointer_of(sim, {{"op", "set_plane"}, {"index", 0}, {"friction", -0.1}}) == "/friction");
    CHECK(pointer_of(sim, {{"op", "set_plane"}, {"index", 0}, {"normal", {0, 0, 0}}}) == "/normal");
    CHECK(pointer_of(sim, {{"op", "set_plane"}, {"index", 0}, {"normal", {0, "x", 0}}}) == "/normal/1");
    CHECK(pointer_of(sim, {{"op", "set_plane"}, {"index", 0}}) == "");
    // moving the floor up to the particles would put them inside its barrier
    CHECK(pointer_of(sim, {{"op", "set_plane"}, {"index", 0}, {"point", {0, 0, 0.495}}}) == "/point");
    CHECK(sim.revision() == rev);
}
