// Bad input: a catalogue of invalid scenes, each rejected with an error naming its JSON pointer.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "hooke/simulation.hpp"

using namespace hooke;
using nlohmann::json;

namespace {

/// A small valid scene to break one field at a time.
json base() {
    return json::parse(R"({
      "name": "two masses", "gravity": [0, 0, -9.81],
      "particles": [{"id": "a", "x": [0, 0, 1], "m": 1, "pinned": true},
                    {"id": "b", "x": [1, 0, 1], "m": 2},
                    {"id": "c", "x": [0, 1, 1], "m": 2}],
      "springs": [{"a": "a", "b": "b", "k": 100, "c": 1}, {"a": 1, "b": 2, "k": 100}],
      "planes": [{"point": [0, 0, 0], "normal": [0, 0, 1], "reach": 0.05, "strength": 0.001}],
      "integrator": {"name": "rk4", "dt": 0.001}
    })");
}

/// The issues of a scene text (empty when valid).
std::vector<Issue> issues_of(const std::string& text, const Limits& limits = {}) { return validate_scene(text, limits); }

bool has(const std::vector<Issue>& issues, const std::string& pointer, const std::string& fragment) {
    for (const auto& i : issues)
        if (i.pointer == pointer && i.message.find(fragment) != std::string::npos) return true;
    return false;
}

struct Case {
    const char* what;
    std::function<void(json&)> damage;
    const char* pointer;
    const char* fragment;
};

}  // namespace

TEST_CASE("the base scene is valid and round-trips through the scene format") {
    REQUIRE(issues_of(base().dump()).empty());
    const SceneSpec spec = parse_scene(base().dump());
    const SceneSpec again = parse_scene(scene_to_json_text(spec));
    CHECK(again.particles.size() == 3);
    CHECK(again.springs[1].a == 1);
    CHECK(again.springs[0].c == 1);
    CHECK(again.springs[1].c == 0);
    CHECK(scene_to_json_text(again) == scene_to_json_text(spec));
}

TEST_CASE("catalogue of invalid scenes: each names its JSON pointer and the reason") {
    const std::vector<Case> cases = {
        {"negative stiffness", [](json& j) { j["springs"][1]["k"] = -5; }, "/springs/1/k", "must be > 0, got -5"},
        {"zero stiffness", [](json& j) { j["springs"][0]["k"] = 0; }, "/springs/0/k", "must be > 0"},
        {"negative damping", [](json& j) { j["springs"][0]["c"] = -1; }, "/springs/0/c", "must be >= 0"},
        {"zero mass", [](json& j) { j["particles"][1]["m"] = 0; }, "/particles/1/m", "must be > 0"},
        {"negative mass", [](json& j) { j["particles"][2]["m"] = -3; }, "/particles/2/m", "must be > 0, got -3"},
        {"null coordinate", [](json& j) { j["particles"][1]["x"][0] = nullptr; }, "/particles/1/x/0", "must be a number"},
        {"position not a vector", [](json& j) { j["particles"][1]["x"] = json::array({1, 2}); }, "/particles/1/x", "3 numbers"},
        {"mass is a string", [](json& j) { j["particles"][1]["m"] = "heavy"; }, "/particles/1/m", "must be a number"},
        {"unknown particle field", [](json& j) { j["particles"][0]["mass"] = 1; }, "/particles/0/mass", "unknown field"},
        {"unknown top-level field", [](json& j) { j["colour"] = "red"; }, "/colour", "unknown field"},
        {"unknown spring field", [](json& j) { j["springs"][0]["stiffness"] = 1; }, "/springs/0/stiffness", "unknown field"},
        {"spring to itself", [](json& j) { j["springs"][0]["b"] = "a"; }, "/springs/0/b", "to itself"},
        {"spring to a missing id", [](json& j) { j["springs"][0]["b"] = "zz"; }, "/springs/0/b", "no particle with id 'zz'"},
        {"spring index out of range", [](json& j) { j["springs"][1]["b"] = 7; }, "/springs/1/b", "out of range"},
        {"duplicate ids", [](json& j) { j["particles"][2]["id"] = "b"; }, "/particles/2/id", "duplicate id 'b'"},
        {"coincident spring ends", [](json& j) { j["particles"][2]["x"] = json::array({1, 0, 1}); }, "/springs/1", "coincide"},
        {"zero normal", [](json& j) { j["planes"][0]["normal"] = json::array({0, 0, 0}); }, "/planes/0/normal", "zero vector"},
        {"zero reach", [](json& j) { j["planes"][0]["reach"] = 0; }, "/planes/0/reach", "must be > 0"},
        {"negative friction", [](json& j) { j["planes"][0]["friction"] = -0.1; }, "/planes/0/friction", "must be >= 0"},
        {"particle inside the floor barrier", [](json& j) { j["particles"][1]["x"][2] = 0.001; }, "/particles/1/x", "barrier"},
        {"unknown integrator", [](json& j) { j["integrator"]["name"] = "leapfrog"; }, "/integrator/name", "unknown integrator"},
        {"negative dt", [](json& j) { j["integrator"]["dt"] = -1e-3; }, "/integrator/dt", "must be > 0"},
        {"pinned particle with a velocity", [](json& j) { j["particles"][0]["v"] = json::array({1, 0, 0}); }, "/particles/0/v", "pinned"},
        {"no particles", [](json& j) { j["particles"] = json::array(); j["springs"] = json::array(); }, "/particles", "at least one"},
        {"springs not an array", [](json& j) { j["springs"] = 3; }, "/springs", "must be an array"},
        {"missing position", [](json& j) { j["particles"][1].erase("x"); }, "/particles/1/x", "missing"},
        {"negative rest length", [](json& j) { j["springs"][0]["rest"] = -1; }, "/springs/0/rest", "must be > 0"},
    };
    CHECK(cases.size() >= 20);
    for (const auto& c : cases) {
        json j = base();
        c.damage(j);
        const auto issues = issues_of(j.dump());
        CAPTURE(c.what);
        CAPTURE(issues.empty() ? std::string("(accepted)") : issues.front().to_string());
        CHECK(has(issues, c.pointer, c.fragment));
        CHECK_THROWS_AS(parse_scene(j.dump()), SceneError);
    }
}

TEST_CASE("non-finite numbers are rejected (JSON text 1e400 parses to infinity)") {
    std::string text = base().dump();
    const std::string marker = "\"strength\":0.001";
    REQUIRE(text.find(marker) != std::string::npos);
    text.replace(text.find(marker), marker.size(), "\"strength\":1e400");
    CHECK(has(issues_of(text), "/planes/0/strength", "finite"));
    std::string huge = base().dump();
    huge.replace(huge.find("\"m\":2"), 5, "\"m\":-1e999");
    CHECK(has(issues_of(huge), "/particles/1/m", "finite"));
}

TEST_CASE("several problems are reported together, and malformed JSON names the position") {
    json j = base();
    j["springs"][0]["k"] = -5;
    j["particles"][1]["m"] = 0;
    const auto issues = issues_of(j.dump());
    CHECK(has(issues, "/springs/0/k", "must be > 0, got -5"));
    CHECK(has(issues, "/particles/1/m", "must be > 0"));
    const auto bad = issues_of("{\"particles\": [");
    REQUIRE(bad.size() == 1);
    CHECK(bad[0].message.find("not valid JSON") != std::string::npos);
}

TEST_CASE("limits on particles and springs are enforced with a clear message") {
    Limits small;
    small.max_particles = 2;
    CHECK(has(issues_of(base().dump(), small), "/particles", "3 particles exceed the limit of 2"));
    small = Limits{};
    small.max_springs = 1;
    CHECK(has(issues_of(base().dump(), small), "/springs", "2 springs exceed the limit of 1"));
}

TEST_CASE("defaults block fills k, c and m") {
    json j = base();
    j["defaults"] = {{"k", 500}, {"c", 2}, {"m", 3}};
    j["springs"][1].erase("k");
    j["particles"][2].erase("m");
    const SceneSpec s = parse_scene(j.dump());
    CHECK(s.springs[1].k == 500);
    CHECK(s.springs[1].c == 2);
    CHECK(s.springs[0].k == 100);  // explicit values win
    CHECK(s.particles[2].m == 3);
    json missing = base();
    missing["springs"][1].erase("k");
    CHECK(has(issues_of(missing.dump()), "/springs/1/k", "missing"));
}
