// Particle roles in the scene format (docs/scene-format.md, "Roles"): parsed, validated with JSON
// pointers, written back, resolved to model indices, defaulted for files without roles, and used
// by the top observables and the `loaded` event instead of particle ids.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/observables.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using nlohmann::json;

namespace {

/// A pinned vertex "tip" (scene index 0), a free axis end "end" and a free ring particle.
json small_top(json roles) {
    json doc = {{"particles", json::array({{{"id", "tip"}, {"x", {0, 0, 0}}, {"pinned", true}},
                                           {{"id", "end"}, {"x", {0, 0, 1}}},
                                           {{"id", "r0"}, {"x", {0.5, 0, 1}}}})},
                {"springs", json::array({{{"a", "tip"}, {"b", "end"}, {"k", 1e3}},
                                         {{"a", "end"}, {"b", "r0"}, {"k", 1e3}},
                                         {{"a", "r0"}, {"b", "tip"}, {"k", 1e3}}})}};
    if (!roles.is_null()) doc["roles"] = std::move(roles);
    return doc;
}

std::vector<std::string> problems(const json& doc) {
    std::vector<std::string> out;
    for (const auto& i : validate_scene(doc.dump())) out.push_back(i.to_string());
    return out;
}

/// An event of a Reply as JSON (replies carry text or JSON values).
template <class T>
json as_json(const T& e) {
    if constexpr (std::is_same_v<std::decay_t<T>, json>) return e;
    else return json::parse(e);
}

/// The lesson scene with its particles renamed (vertex -> "apex", axis particle -> "crown").
SceneSpec renamed(SceneSpec s) {
    for (auto& p : s.particles) {
        if (p.id == s.roles.at("pivot")) p.id = "apex";
        else if (p.id == s.roles.at("axis")) p.id = "crown";
    }
    s.roles = {{"pivot", "apex"}, {"axis", "crown"}};
    return s;
}

}  // namespace

TEST_CASE("roles: parsed, resolved to model indices (pinned particles go last), written back") {
    const SceneSpec s = parse_scene(small_top({{"pivot", "tip"}, {"axis", "end"}}).dump());
    CHECK(s.roles == Roles{{"pivot", "tip"}, {"axis", "end"}});
    const Model m = compile(s);
    // model order: free particles first (end, r0), then the pinned tip
    CHECK(m.role_pivot == 2);
    CHECK(m.role_axis == 0);
    CHECK(m.ids[std::size_t(m.role_pivot)] == "tip");
    const json written = scene_to_json(s);
    CHECK(written["roles"] == json{{"pivot", "tip"}, {"axis", "end"}});
    CHECK(parse_scene(written.dump()).roles == s.roles);
    // a scene without roles has none, and writes none
    const SceneSpec plain = parse_scene(small_top(nullptr).dump());
    CHECK(plain.roles.empty());
    CHECK(compile(plain).role_pivot == -1);
    CHECK_FALSE(scene_to_json(plain).contains("roles"));
}

TEST_CASE("roles: each problem is reported with its JSON pointer") {
    CHECK(problems(small_top({{"tip", "tip"}})) ==
          std::vector<std::string>{"/roles/tip: unknown role 'tip' (known: pivot, axis)"});
    CHECK(problems(small_top({{"pivot", "tip"}, {"axis", "zz"}})) ==
          std::vector<std::string>{"/roles/axis: no particle with id 'zz'"});
    CHECK(problems(small_top({{"pivot", 3}})) == std::vector<std::string>{"/roles/pivot: must be a string, got number"});
    const auto not_object = problems(small_top(json::array({"tip"})));
    REQUIRE(not_object.size() == 1);
    CHECK(not_object[0].rfind("/roles: must be an object", 0) == 0);
    // every problem at once, other scene errors included
    json doc = small_top({{"pivot", "nobody"}, {"spin", "end"}});
    doc["springs"][0]["k"] = -1;
    CHECK(problems(doc) == std::vector<std::string>{"/springs/0/k: must be > 0, got -1",
                                                    "/roles/pivot: no particle with id 'nobody'",
                                                    "/roles/spin: unknown role 'spin' (known: pivot, axis)"});
}

TEST_CASE("roles: a file without \"roles\" whose top particles have the legacy ids gets the default roles") {
    // the scene files from before roles existed (kept bit-identical in tests/golden/legacy)
    const SceneSpec legacy = parse_scene(test::read_text(test::source_dir() + "/tests/golden/legacy/02-top/scene.json"));
    CHECK(legacy.roles == legacy_roles());
    const Model m = compile(legacy);
    CHECK(m.ids[std::size_t(m.role_pivot)] == legacy_roles().at("pivot"));
    CHECK(m.ids[std::size_t(m.role_axis)] == legacy_roles().at("axis"));
    // only one of the two legacy ids: no default roles
    json half = small_top(nullptr);
    half["particles"][0]["id"] = legacy_roles().at("pivot");
    half["springs"][0]["a"] = legacy_roles().at("pivot");
    half["springs"][2]["b"] = legacy_roles().at("pivot");
    CHECK(parse_scene(half.dump()).roles.empty());
    // an explicit (even empty) "roles" is taken as written
    json explicit_none = small_top(json::object());
    explicit_none["particles"][0]["id"] = legacy_roles().at("pivot");
    explicit_none["particles"][1]["id"] = legacy_roles().at("axis");
    explicit_none["springs"] = json::array();
    CHECK(parse_scene(explicit_none.dump()).roles.empty());
}

TEST_CASE("roles: the generated tops and every top lesson file name them") {
    const SceneSpec top = make_top(TopParams{});
    REQUIRE(top.roles.count("pivot"));
    REQUIRE(top.roles.count("axis"));
    CHECK(top.particles[*top.find(top.roles.at("pivot"))].x == Vec3{0, 0, 0});  // the vertex
    for (const char* id : {"02-top", "03-elongated-top", "04-unbalanced-top", "06-free-top", "08-stability"}) {
        CAPTURE(id);
        const json doc = json::parse(test::read_text(test::source_dir() + "/lessons/" + id + "/scene.json"));
        CHECK(doc["roles"] == json{{"pivot", top.roles.at("pivot")}, {"axis", top.roles.at("axis")}});
    }
}

TEST_CASE("roles: the top observables follow the roles, not the particle ids") {
    const SceneSpec lesson = test::lesson_scene("02-top");
    const LessonReport a = analyze_lesson(lesson, "top", 0.5);
    const LessonReport b = analyze_lesson(renamed(lesson), "top", 0.5);
    REQUIRE(a.observables.size() == b.observables.size());
    for (std::size_t i = 0; i < a.observables.size(); ++i) {
        CAPTURE(a.observables[i].key);
        // ids are not physics: the same run, bit for bit (NaN where a quantity has no value yet)
        const double x = a.observables[i].value, y = b.observables[i].value;
        CHECK((x == y || (std::isnan(x) && std::isnan(y))));
    }
    CHECK(a.find("max_tilt") != nullptr);
    SceneSpec no_roles = lesson;
    no_roles.roles.clear();
    std::string why;
    try {
        analyze_lesson(no_roles, "top", 0.1);
    } catch (const std::invalid_argument& e) {
        why = e.what();
    }
    CHECK(why.find("needs the roles 'pivot' and 'axis'") != std::string::npos);
}

TEST_CASE("roles: removing a particle that has a role removes the role with it") {
    Simulation sim(parse_scene(small_top({{"pivot", "tip"}, {"axis", "end"}}).dump()));
    sim.remove_particle("end");
    CHECK(sim.spec().roles == Roles{{"pivot", "tip"}});
    CHECK(sim.model().role_axis == -1);
    CHECK(sim.model().ids[std::size_t(sim.model().role_pivot)] == "tip");
}

TEST_CASE("roles: the loaded event gives their model indices (and \"tracked\" by id, as before)") {
    Controller c;
    SceneSpec s = renamed(test::lesson_scene("02-top"));
    const Reply r = c.handle(json{{"type", "load"}, {"scene", scene_to_json(s)}}.dump());
    json loaded;
    for (const auto& e : r.broadcast)
        if (json j = as_json(e); j["type"] == "loaded") loaded = j;
    REQUIRE(loaded.is_object());
    const Model m = compile(s);
    CHECK(loaded["roles"] == json{{"pivot", m.index_of("apex")}, {"axis", m.index_of("crown")}});
    CHECK(loaded["tracked"] == json{{"apex", m.index_of("apex")}, {"crown", m.index_of("crown")}});
}
