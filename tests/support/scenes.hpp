#pragma once
// Small scenes and helpers shared by the core test suites.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "hooke/generators.hpp"
#include "hooke/simulation.hpp"

namespace hooke::test {

/// One free particle of mass m on a spring (stiffness k, damping c, rest length 1) to a pinned
/// anchor at the origin, released from x = 1 + x0 along the x axis; no gravity. Motion stays on the
/// x axis, so it is exactly the linear oscillator x'' = -(k/m) (x - 1) - (c/m) x'.
inline SceneSpec spring_mass(double k, double m, double x0, double dt, const std::string& integrator = "rk4", double c = 0) {
    SceneSpec s;
    s.name = "spring-mass";
    s.gravity = {0, 0, 0};
    s.particles.push_back({"anchor", {0, 0, 0}, {0, 0, 0}, 1.0, true});
    s.particles.push_back({"mass", {1 + x0, 0, 0}, {0, 0, 0}, m, false});
    s.springs.push_back({0, 1, k, c, 1.0, {}});
    s.integrator = {integrator, dt, {}, {}, {}};
    return s;
}

/// Position of particle `id` (x component) in the simulation.
inline double x_of(const Simulation& sim, const char* id, int axis = 0) {
    return sim.state().x[3 * std::size_t(sim.model().index_of(id)) + std::size_t(axis)];
}

inline std::string source_dir() {
    const char* env = std::getenv("HOOKE_SOURCE_DIR");
    return env ? env : HOOKE_SOURCE_DIR;
}

inline std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline SceneSpec lesson_scene(const std::string& id) {
    return parse_scene(read_text(source_dir() + "/lessons/" + id + "/scene.json"));
}

/// A file of a lesson folder: lessons/ID/FILE of the source tree ("" when absent).
inline std::string lesson_file(const std::string& id, const std::string& file) {
    return read_text(source_dir() + "/lessons/" + id + "/" + file);
}

/// A lesson's golden run, stepped here: its scene.json, expected.json, the hash_steps of
/// expected.json, the total energy after them, and whether the state hash after them is
/// expected.json's (the independent reference a server's re-run is compared with).
struct GoldenRun {
    std::string scene;
    nlohmann::json expected;
    std::uint64_t steps = 0;
    double total = 0;
    bool hash_matches = false;
};
inline GoldenRun golden_run(const std::string& id) {
    GoldenRun g;
    g.scene = lesson_file(id, "scene.json");
    g.expected = nlohmann::json::parse(lesson_file(id, "expected.json"));
    g.steps = g.expected["hash_steps"].get<std::uint64_t>();
    Simulation sim = Simulation::from_json_text(g.scene);
    sim.step(g.steps);
    g.hash_matches = hash_hex(sim.hash()) == g.expected["hash"].get<std::string>();
    g.total = sim.diagnostics().total;
    return g;
}

}  // namespace hooke::test
