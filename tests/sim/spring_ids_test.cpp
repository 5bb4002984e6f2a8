// Stable spring ids (docs/scene-format.md "Springs", "Live edits"): optional in the scene and
// generated when absent, not physics (state hashes do not see them), and the address of every
// spring edit, so undoing a deleted spring puts the same spring back at the same place.
#include <doctest/doctest.h>

#include <tuple>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using nlohmann::json;

namespace {

/// Four particles on a line, joined by five springs of different stiffness (easy to tell apart).
json chain(json ids = nullptr) {
    json doc = {{"gravity", {0, 0, -9.81}},
                {"particles", json::array({{{"id", "a"}, {"x", {0, 0, 0}}, {"pinned", true}},
                                           {{"id", "b"}, {"x", {1, 0, 0}}},
                                           {{"id", "c"}, {"x", {2, 0, 0}}},
                                           {{"id", "d"}, {"x", {3, 0, 0}}}})},
                {"springs", json::array({{{"a", "a"}, {"b", "b"}, {"k", 1000}},
                                         {{"a", "b"}, {"b", "c"}, {"k", 2000}},
                                         {{"a", "c"}, {"b", "d"}, {"k", 3000}},
                                         {{"a", "a"}, {"b", "c"}, {"k", 4000}},
                                         {{"a", "b"}, {"b", "d"}, {"k", 5000}}})}};
    if (ids.is_array())
        for (std::size_t i = 0; i < ids.size(); ++i)
            if (!ids[i].is_null()) doc["springs"][i]["id"] = ids[i];
    return doc;
}

std::vector<std::string> problems(const json& doc) {
    std::vector<std::string> out;
    for (const auto& i : validate_scene(doc.dump())) out.push_back(i.to_string());
    return out;
}

std::string rejection(Simulation& sim, const json& edit) {
    try {
        sim.apply_edit(edit);
    } catch (const SceneError& e) {
        return e.issues().front().to_string();
    }
    return "(accepted)";
}

/// The springs as (id, first end, second end, k) in scene order.
std::vector<std::tuple<std::string, std::string, std::string, double>> springs(const Simulation& sim) {
    std::vector<std::tuple<std::string, std::string, std::string, double>> out;
    const Model& m = sim.model();
    for (std::size_t s = 0; s < m.n_springs(); ++s)
        out.emplace_back(m.spring_ids[s], m.ids[m.spring_a[s]], m.ids[m.spring_b[s]], m.spring_k[s]);
    return out;
}

template <class T>
json as_json(const T& e) {
    if constexpr (std::is_same_v<std::decay_t<T>, json>) return e;
    else return json::parse(e);
}

std::vector<json> events(const Reply& r) {
    std::vector<json> out;
    for (const auto& e : r.broadcast) out.push_back(as_json(e));
    return out;
}

}  // namespace

TEST_CASE("spring ids: generated as s<index> when absent, kept when given, never duplicated") {
    const SceneSpec plain = parse_scene(chain().dump());
    for (std::size_t s = 0; s < plain.springs.size(); ++s) CHECK(plain.springs[s].id == "s" + std::to_string(s));
    // a named spring that takes "s1" pushes the generated id of spring 1 to the next free one
    const SceneSpec named = parse_scene(chain({"brace", nullptr, nullptr, "s1", nullptr}).dump());
    std::vector<std::string> ids;
    for (const auto& sp : named.springs) ids.push_back(sp.id);
    CHECK(ids == std::vector<std::string>{"brace", "s5", "s2", "s1", "s4"});
    CHECK(compile(named).spring_ids == ids);
    // written: only the ids a reader would not generate; read back: the same ids
    const json written = scene_to_json(named);
    CHECK(written["springs"][0]["id"] == "brace");
    CHECK(written["springs"][1]["id"] == "s5");
    CHECK_FALSE(written["springs"][2].contains("id"));
    std::vector<std::string> again;
    for (const auto& sp : parse_scene(written.dump()).springs) again.push_back(sp.id);
    CHECK(again == ids);
    CHECK_FALSE(scene_to_json(plain)["springs"][0].contains("id"));
}

TEST_CASE("spring ids: problems are reported with their JSON pointer") {
    CHECK(problems(chain({"x", nullptr, "x"})) == std::vector<std::string>{"/springs/2/id: duplicate spring id 'x'"});
    CHECK(problems(chain({""})) == std::vector<std::string>{"/springs/0/id: must not be empty"});
    CHECK(problems(chain({7})) == std::vector<std::string>{"/springs/0/id: must be a string, got number"});
}

TEST_CASE("spring ids are not physics: the state hash does not see them") {
    Simulation plain(parse_scene(chain().dump()));
    Simulation named(parse_scene(chain({"one", "two", "three", "four", "five"}).dump()));
    plain.step(500);
    named.step(500);
    CHECK(plain.hash() == named.hash());
    CHECK(plain.state().t > 0);
}

TEST_CASE("spring edits address a spring by id or by index; errors name the field") {
    Simulation sim(parse_scene(chain().dump()));
    sim.apply_edit({{"op", "set_spring"}, {"id", "s3"}, {"k", 4500}});
    CHECK(sim.model().spring_k[3] == 4500);
    sim.apply_edit({{"op", "set_spring"}, {"index", 2}, {"k", 3500}});
    CHECK(sim.model().spring_k[2] == 3500);
    CHECK(rejection(sim, {{"op", "set_spring"}, {"id", "zz"}, {"k", 1}}) == "/id: no spring with id 'zz'");
    CHECK(rejection(sim, {{"op", "set_spring"}, {"id", "s1"}, {"index", 1}, {"k", 1}}) ==
          "/id: give the spring's id or its index, not both");
    CHECK(rejection(sim, {{"op", "remove_spring"}}) == "/index: missing");
    CHECK(rejection(sim, {{"op", "remove_spring"}, {"id", 4}}) == "/id: must be a string, got number");
    CHECK(rejection(sim, {{"op", "add_spring"}, {"id", "s0"}, {"a", "a"}, {"b", "d"}, {"k", 1}}) ==
          "/id: duplicate spring id 's0'");
    CHECK(rejection(sim, {{"op", "add_spring"}, {"a", "a"}, {"b", "d"}, {"k", 1}, {"index", 6}}) ==
          "/index: spring index 6 out of range (0 to 5)");
    CHECK(sim.model().n_springs() == 5);
    // an added spring without an id gets a free one
    sim.apply_edit({{"op", "add_spring"}, {"a", "a"}, {"b", "d"}, {"k", 6000}});
    CHECK(sim.model().spring_ids.back() == "s5");
    sim.apply_edit({{"op", "remove_spring"}, {"id", "s0"}});
    sim.apply_edit({{"op", "add_spring"}, {"a", "a"}, {"b", "d"}, {"k", 7000}});
    CHECK(sim.model().spring_ids.back() == "s6");  // "s5" is taken; ids are never reused while in use
}

// The page's undo/redo of a deleted spring, as its inspector used to send it: delete by index, undo
// by re-adding the spring (which appends it at the end), redo by deleting the same index again.
// The redo then removes a different spring. This is what index addressing does; the test after
// this one replays the id-addressed pair that the inspector sends now.
TEST_CASE("undo/redo of a deleted spring by index: the undo appends it, the redo removes another spring") {
    Simulation sim(parse_scene(chain().dump()));
    const auto original = springs(sim);
    sim.apply_edit({{"op", "remove_spring"}, {"index", 1}});  // b-c, k 2000
    const auto after_delete = springs(sim);
    sim.apply_edit({{"op", "add_spring"}, {"a", "b"}, {"b", "c"}, {"k", 2000}, {"c", 0}, {"rest", 1}});
    CHECK(springs(sim) != original);  // back, but at the end (and with a new id)
    CHECK(std::get<1>(springs(sim).back()) == "b");
    sim.apply_edit({{"op", "remove_spring"}, {"index", 1}});  // redo
    CHECK(springs(sim) != after_delete);
    CHECK(std::get<3>(springs(sim)[1]) == 4000);  // c-d (3000) went: a different spring
}

TEST_CASE("undo/redo of a deleted spring by id: the same spring comes back at the same place with the same id") {
    Simulation sim(parse_scene(chain().dump()));
    Simulation untouched(parse_scene(chain().dump()));
    sim.step(100);
    untouched.step(100);
    const auto original = springs(sim);
    const Model& m = sim.model();
    const std::size_t s = 1;
    const json redo = {{"op", "remove_spring"}, {"id", m.spring_ids[s]}};
    const json undo = {{"op", "add_spring"}, {"id", m.spring_ids[s]}, {"index", s}, {"a", m.ids[m.spring_a[s]]},
                       {"b", m.ids[m.spring_b[s]]}, {"k", m.spring_k[s]}, {"c", m.spring_c[s]}, {"rest", m.spring_rest[s]}};
    sim.apply_edit(redo);
    const auto after_delete = springs(sim);
    CHECK(after_delete.size() == original.size() - 1);
    sim.apply_edit(undo);
    CHECK(springs(sim) == original);
    CHECK(sim.model().spring_rest == untouched.model().spring_rest);
    // the restored model runs exactly as the one that was never edited
    sim.step(200);
    untouched.step(200);
    CHECK(sim.hash() == untouched.hash());
    sim.apply_edit(redo);
    CHECK(springs(sim) == after_delete);
    sim.apply_edit(undo);
    CHECK(springs(sim) == original);
}

TEST_CASE("controller: loaded carries the spring ids; edited carries the values the core now has") {
    Controller c;
    Reply r = c.handle(json{{"type", "load"}, {"scene", chain({"brace"})}}.dump());
    json loaded;
    for (const auto& e : events(r))
        if (e["type"] == "loaded") loaded = e;
    REQUIRE(loaded.is_object());
    CHECK(loaded["spring_ids"] == json{"brace", "s1", "s2", "s3", "s4"});

    r = c.handle(json{{"type", "edit"}, {"edit", json::array({{{"op", "set_spring"}, {"id", "s2"}, {"k", 3300}},
                                                              {{"op", "set_particle"}, {"id", "c"}, {"m", 2.5}},
                                                              {{"op", "set_dt"}, {"dt", 1e-4}}})}}.dump());
    json edited;
    bool reloaded = false;
    for (const auto& e : events(r)) {
        if (e["type"] == "edited") edited = e;
        reloaded = reloaded || e["type"] == "loaded";
    }
    REQUIRE(edited.is_object());
    CHECK_FALSE(reloaded);  // nothing structural
    const json v = edited["values"];
    CHECK(v["dt"] == 1e-4);
    CHECK(v["integrator"] == "rk4");
    REQUIRE(v["springs"].size() == 1);
    CHECK(v["springs"][0]["index"] == 2);
    CHECK(v["springs"][0]["id"] == "s2");
    CHECK(v["springs"][0]["k"] == 3300);
    CHECK(v["springs"][0]["rest"] == 1);  // the rest length it was compiled with (c to d)
    REQUIRE(v["particles"].size() == 1);
    CHECK(v["particles"][0]["id"] == "c");
    CHECK(v["particles"][0]["m"] == 2.5);

    // removing one spring and adding another keeps the count but changes the spring order: a new model
    r = c.handle(json{{"type", "edit"}, {"edit", json::array({{{"op", "remove_spring"}, {"id", "s1"}},
                                                              {{"op", "add_spring"}, {"id", "tie"}, {"a", "a"}, {"b", "d"}, {"k", 10}}})}}.dump());
    loaded = nullptr;
    for (const auto& e : events(r))
        if (e["type"] == "loaded") loaded = e;
    REQUIRE(loaded.is_object());
    CHECK(loaded["spring_ids"] == json{"brace", "s2", "s3", "s4", "tie"});
}
