// hooke::Controller (docs/protocol.md) in process: messages, errors with JSON pointers, real-time
// stepping with bounded catch-up, frames bit-identical to a Simulation stepped the same number of
// steps, live edits, class roles, snapshots, blow-ups.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/generators.hpp"
#include "hooke/integrator.hpp"
#include "hooke/json_guard.hpp"
#include "hooke/run_csv.hpp"

using namespace hooke;
using nlohmann::json;

namespace {

std::string cube_json() {
    CubeParams p;  // PHYSICS.md 5: 8 corners, k = 1e5, c = 10, dt = 5e-4
    return scene_to_json_text(make_cube(p));
}

/// The top at the paper's dt = 5e-4 with k = 1e6: unstable for RK4 (PHYSICS.md 3).
std::string unstable_top_json() {
    TopParams p;
    p.dt = 5e-4;
    return scene_to_json_text(make_top(p));
}

/// Events as a client receives them: serialised by the transport, read back.
std::vector<json> events_of(const std::vector<json>& events) {
    std::vector<json> out;
    for (const auto& e : events) out.push_back(json::parse(event_text(e)));
    return out;
}

/// The first event of this type among reply and broadcast, or null.
json find_event(const Reply& r, const std::string& type) {
    for (const auto* list : {&r.reply, &r.broadcast})
        for (const auto& t : *list) {
            if (t["type"] == type) return t;
        }
    return nullptr;
}

Reply send(Controller& c, const json& msg, Role role = Role::solo) { return c.handle(msg.dump(), role); }

Reply load_cube(Controller& c) {
    return send(c, {{"type", "load"}, {"scene", json::parse(cube_json())}});
}

FrameView decode(Controller& c) {
    auto bytes = c.frame(123.0, true);
    auto f = decode_frame(bytes.data(), bytes.size());
    REQUIRE(f.has_value());
    return *f;
}

/// Frame contents equal the simulation's state bit for bit (positions rounded to float32).
void check_frame_matches(const FrameView& f, const Simulation& sim) {
    const State& s = sim.state();
    REQUIRE(f.positions.size() == s.x.size());
    for (std::size_t i = 0; i < s.x.size(); ++i) CHECK(f.positions[i] == static_cast<float>(s.x[i]));
    CHECK(f.hash == sim.hash());
    CHECK(f.t == s.t);
    const Diagnostics d = sim.diagnostics();
    CHECK(f.diagnostics[0] == d.t);
    CHECK(f.diagnostics[1] == d.kinetic);
    CHECK(f.diagnostics[2] == d.spring);
    CHECK(f.diagnostics[6] == d.total);
    CHECK(f.diagnostics[12] == d.angular_momentum[2]);
    CHECK(f.diagnostics[16] == d.max_strain);
    CHECK(f.diagnostics[22] == static_cast<double>(sim.steps_taken()));
}

}  // namespace

TEST_CASE("load a scene: loaded, status, advisor events and a frame") {
    Controller c;
    CHECK(c.status() == SessionStatus::empty);
    Reply r = load_cube(c);
    CHECK(r.reply.empty());
    CHECK(r.frame);
    json loaded = find_event(r, "loaded");
    REQUIRE(loaded.is_object());
    CHECK(loaded["ids"].size() == 8);
    CHECK(loaded["springs"].size() == 28);
    CHECK(loaded["pinned"].size() == 8);
    CHECK(loaded["mass"][0].get<double>() == doctest::Approx(0.125));
    // Model order: free particles first, the pinned p0 last.
    CHECK(loaded["pinned"][7] == true);
    CHECK(loaded["pinned"][0] == false);
    CHECK(find_event(r, "status")["status"] == "paused");
    json adv = find_event(r, "advisor");
    // PHYSICS.md 3: cube omega_max = 2444 rad/s; RK4 at dt = 5e-4 has margin 2.4, so level ok.
    CHECK(adv["omega_max"].get<double>() == doctest::Approx(2444).epsilon(0.02));
    CHECK(adv["level"] == "ok");
    CHECK(c.status() == SessionStatus::paused);
    FrameView f = decode(c);
    CHECK(f.n == 8);
    CHECK(f.springs == 28);
    CHECK(f.strains.size() == 28);
    CHECK(f.diagnostics.size() == frame_format::diagnostic_names().size());
    CHECK(f.send_ms == 123.0);
}

TEST_CASE("errors name the field and leave the session unchanged") {
    Controller c;
    load_cube(c);
    const std::uint64_t hash0 = c.simulation()->hash();
    auto err = [&](const std::string& text, Role role = Role::solo) {
        Reply r = c.handle(text, role);
        REQUIRE(r.reply.size() == 1);
        CHECK(r.broadcast.empty());
        CHECK_FALSE(r.frame);
        json e = r.reply[0];
        CHECK(e["type"] == "error");
        return e;
    };
    CHECK(err("{not json")["code"] == "bad_json");
    CHECK(err("[1,2]")["code"] == "bad_json");
    CHECK(err(R"({"type":"fly"})")["code"] == "unknown_type");
    CHECK(err(R"({"type":"fly"})")["pointer"] == "/type");
    CHECK(err(R"({"type":5})")["pointer"] == "/type");
    CHECK(err(R"({"type":"play","speed":3})")["pointer"] == "/speed");
    json e = err(R"({"type":"edit","edit":{"op":"set_spring","index":3,"k":-5},"req":"e1"})");
    CHECK(e["code"] == "invalid");
    CHECK(e["pointer"] == "/edit/k");
    CHECK(e["req"] == "e1");
    CHECK(e["message"].get<std::string>().find("/edit/k") == 0);
    CHECK(err(R"({"type":"edit","edit":[{"op":"set_dt","dt":1e-4},{"op":"set_spring","index":99,"k":1}]})")["pointer"]
              .get<std::string>()
              .rfind("/edit/1", 0) == 0);
    CHECK(c.simulation()->dt() == 5e-4);  // the array edit was all-or-nothing
    CHECK(err(R"({"type":"set_rate","rate":0})")["pointer"] == "/rate");
    CHECK(err(R"({"type":"set_rate","rate":1e9})")["pointer"] == "/rate");
    CHECK(err(R"({"type":"step","n":0})")["pointer"] == "/n");
    CHECK(err(R"({"type":"step","n":1.5})")["pointer"] == "/n");
    CHECK(err(R"({"type":"subscribe","rate_hz":-1})")["pointer"] == "/rate_hz");
    CHECK(err(R"({"type":"set_dt","dt":-1})")["pointer"] == "/dt");
    CHECK(err(R"({"type":"restore","name":"nope"})")["code"] == "not_found");
    CHECK(err(R"({"type":"load","lesson":"02-top"})")["code"] == "not_found");
    e = err(R"({"type":"load","scene":{"particles":[{"id":"a","m":-1}]}})");
    CHECK(e["pointer"].get<std::string>().rfind("/scene/particles/0", 0) == 0);
    CHECK(err(R"({"type":"host","class":"ABC"})")["code"] == "unsupported");
    CHECK(c.simulation()->hash() == hash0);
    CHECK(c.status() == SessionStatus::paused);

    ControllerLimits small;
    small.max_message_bytes = 100;
    Controller tiny(small);
    Reply r = tiny.handle(std::string(200, ' '));
    CHECK(r.reply.at(0)["code"] == "too_large");
}

TEST_CASE("limits on particles and springs give the limit code") {
    ControllerLimits lim;
    lim.scene.max_particles = 4;
    Controller c(lim);
    Reply r = load_cube(c);
    json e = r.reply.at(0);
    CHECK(e["code"] == "limit");
    CHECK(e["pointer"] == "/scene/particles");
    CHECK_FALSE(c.loaded());
    lim = {};
    lim.scene.max_springs = 27;
    Controller d(lim);
    e = load_cube(d).reply.at(0);
    CHECK(e["code"] == "limit");
    CHECK(e["pointer"] == "/scene/springs");
}

TEST_CASE("frames are bit-identical to a Simulation stepped the same number of steps") {
    Controller c;
    load_cube(c);
    Simulation ref = Simulation::from_json_text(cube_json());
    check_frame_matches(decode(c), ref);

    send(c, {{"type", "step"}, {"n", 1000}});
    ref.step(1000);
    check_frame_matches(decode(c), ref);

    // Real-time play: whatever number of steps advance() took, the state is that of a plain run.
    send(c, {{"type", "play"}});
    for (int i = 0; i < 20; ++i) c.advance(1.0 / 60.0);
    const FrameView f = decode(c);
    const auto steps = static_cast<std::size_t>(f.diagnostics[22]);
    CHECK(steps > 1000);
    ref.step(steps - 1000);
    check_frame_matches(f, ref);
}

TEST_CASE("advance steps in real time at rate x dt with bounded catch-up") {
    ControllerLimits lim;
    lim.max_catchup_s = 0.25;
    Controller c(lim);
    load_cube(c);
    c.advance(0.1);  // paused: nothing happens
    CHECK(c.simulation()->steps_taken() == 0);
    send(c, {{"type", "play"}});
    for (int i = 0; i < 10; ++i) c.advance(0.01);
    // 0.1 s of wall time at dt = 5e-4 is 200 steps (fractions carry over between calls).
    CHECK(c.simulation()->steps_taken() >= 199);
    CHECK(c.simulation()->steps_taken() <= 200);
    CHECK_FALSE(c.behind());

    Reply r = send(c, {{"type", "set_rate"}, {"rate", 0.5}});
    CHECK(find_event(r, "status")["rate"] == 0.5);
    const auto s0 = c.simulation()->steps_taken();
    for (int i = 0; i < 10; ++i) c.advance(0.01);
    CHECK(c.simulation()->steps_taken() - s0 >= 99);
    CHECK(c.simulation()->steps_taken() - s0 <= 100);

    // A 10 s stall is made up only to max_catchup_s: 0.25 s * 0.5 / 5e-4 = 250 steps.
    const auto s1 = c.simulation()->steps_taken();
    r = c.advance(10.0);
    CHECK(c.simulation()->steps_taken() - s1 >= 249);
    CHECK(c.simulation()->steps_taken() - s1 <= 250);
    CHECK(c.behind());
    CHECK(find_event(r, "status")["behind"] == true);

    ControllerLimits few;
    few.max_steps_per_advance = 50;
    Controller d(few);
    load_cube(d);
    send(d, {{"type", "play"}});
    d.advance(0.1);
    CHECK(d.simulation()->steps_taken() == 50);
    CHECK(d.behind());
}

TEST_CASE("steps a step cap leaves out stay owed, up to max_catchup_s of wall time") {
    ControllerLimits lim;
    lim.max_catchup_s = 0.25;
    Controller c(lim);
    load_cube(c);  // dt = 5e-4 s
    send(c, {{"type", "play"}});
    // 0.01 s owes 20 steps; a cap of 5 takes 5 and sets behind; the next uncapped call makes up the
    // 15 left out with its own 20: 40 steps for 0.02 s, as if nothing had been cut.
    Reply r = c.advance(0.01, 5);
    CHECK(c.simulation()->steps_taken() == 5);
    CHECK(c.behind());
    CHECK(find_event(r, "status")["behind"] == true);
    c.advance(0.01, 0);
    CHECK(c.simulation()->steps_taken() >= 39);
    CHECK(c.simulation()->steps_taken() <= 40);
    // What is owed is bounded by max_catchup_s: two calls of 0.25 s capped at 10 steps owe
    // 0.25 + 0.25 - 20 dt = 0.49 s, of which 0.25 s (500 steps) is kept; a call of 1 ms then takes
    // those 500 and its own 2.
    const auto s0 = c.simulation()->steps_taken();
    c.advance(0.25, 10);
    c.advance(0.25, 10);
    CHECK(c.simulation()->steps_taken() - s0 == 20);
    c.advance(0.001, 0);
    CHECK(c.simulation()->steps_taken() - s0 >= 20 + 501);
    CHECK(c.simulation()->steps_taken() - s0 <= 20 + 502);
}

TEST_CASE("a live edit changes the dynamics and is broadcast") {
    Controller a, b;
    load_cube(a);
    load_cube(b);
    Reply r = send(b, {{"type", "edit"}, {"edit", {{"op", "set_spring"}, {"index", 0}, {"k", 2e4}}}, {"req", 7}});
    json edited = find_event(r, "edited");
    REQUIRE(edited.is_object());
    CHECK(edited["edits"][0]["k"] == 2e4);
    CHECK(r.frame);
    CHECK(b.simulation()->model().spring_k[0] == 2e4);
    CHECK(b.simulation()->revision() > a.simulation()->revision());
    send(a, {{"type", "step"}, {"n", 400}});
    send(b, {{"type", "step"}, {"n", 400}});
    CHECK(a.simulation()->hash() != b.simulation()->hash());
    CHECK(b.simulation()->diagnostics().kinetic != a.simulation()->diagnostics().kinetic);

    // Structural edits re-send the model.
    r = send(b, {{"type", "edit"}, {"edit", {{"op", "remove_spring"}, {"index", 0}}}});
    json loaded = find_event(r, "loaded");
    REQUIRE(loaded.is_object());
    CHECK(loaded["springs"].size() == 27);
    CHECK(loaded["reason"] == "edit");

    r = send(b, {{"type", "set_integrator"}, {"name", "verlet"}});
    CHECK(find_event(r, "edited").is_object());
    CHECK(b.simulation()->spec().integrator.name == "verlet");
}

TEST_CASE("class viewers are read-only") {
    Controller c;
    load_cube(c);
    const auto hash0 = c.simulation()->hash();
    for (const char* text : {R"({"type":"play"})", R"({"type":"step"})", R"({"type":"reset"})",
                             R"({"type":"edit","edit":{"op":"set_dt","dt":1e-4}})", R"({"type":"load","lesson":"x"})",
                             R"({"type":"set_rate","rate":2})", R"({"type":"snapshot"})"}) {
        Reply r = c.handle(text, Role::viewer);
        REQUIRE(r.reply.size() == 1);
        CHECK(r.reply[0]["code"] == "read_only");
        CHECK(r.broadcast.empty());
    }
    CHECK(c.simulation()->hash() == hash0);
    CHECK(c.status() == SessionStatus::paused);
    Reply r = c.handle(R"({"type":"subscribe","rate_hz":10,"strains":true})", Role::viewer);
    REQUIRE(r.subscribe.has_value());
    CHECK(r.subscribe->rate_hz == 10);
    CHECK(r.subscribe->strains);
    CHECK(find_event(c.handle(R"({"type":"get_scene"})", Role::viewer), "scene")["scene"]["particles"].size() == 8);
    CHECK(find_event(c.handle(R"({"type":"step"})", Role::teacher), "status").is_null());
    CHECK(c.simulation()->steps_taken() == 1);
}

TEST_CASE("snapshot, restore and reset") {
    Controller c;
    load_cube(c);
    send(c, {{"type", "step"}, {"n", 100}});
    const auto h100 = c.simulation()->hash();
    Reply r = send(c, {{"type", "snapshot"}, {"name", "a"}});
    CHECK(find_event(r, "snapshot")["name"] == "a");
    send(c, {{"type", "step"}, {"n", 100}});
    CHECK(c.simulation()->hash() != h100);
    r = send(c, {{"type", "restore"}, {"name", "a"}});
    CHECK(find_event(r, "loaded")["reason"] == "restore");
    CHECK(c.simulation()->hash() == h100);
    r = send(c, {{"type", "reset"}});
    CHECK(find_event(r, "loaded")["reason"] == "reset");
    CHECK(c.simulation()->state().t == 0);
    CHECK(c.simulation()->hash() == Simulation::from_json_text(cube_json()).hash());
}

TEST_CASE("a blow-up is reported with the stable dt, and a dt edit recovers") {
    Controller c;
    Reply r = send(c, {{"type", "load"}, {"scene", unstable_top_json()}});
    CHECK(find_event(r, "advisor")["level"] == "unstable");
    r = send(c, {{"type", "step"}, {"n", 2000}});
    json b = find_event(r, "blowup");
    REQUIRE(b.is_object());
    // PHYSICS.md 3: the top (M = 1, k = 1e6) needs h < 3.07e-4 with RK4.
    CHECK(b["stable_dt"].get<double>() == doctest::Approx(3.07e-4).epsilon(0.1));
    CHECK(c.status() == SessionStatus::unstable);
    CHECK(std::isfinite(c.simulation()->diagnostics().total));
    FrameView f = decode(c);
    CHECK(f.status == static_cast<std::uint32_t>(SessionStatus::unstable));
    for (float x : f.positions) CHECK(std::isfinite(x));
    r = send(c, {{"type", "play"}});
    CHECK(r.reply.at(0)["type"] == "error");
    r = send(c, {{"type", "set_dt"}, {"dt", b["stable_dt"].get<double>() * 0.8}});
    CHECK(find_event(r, "status")["status"] == "paused");
    CHECK(find_event(r, "advisor")["level"] != "unstable");
    CHECK(find_event(send(c, {{"type", "play"}}), "status")["status"] == "playing");
}

TEST_CASE("lessons come from the resolver") {
    Controller c(ControllerLimits{}, [](const std::string& id) -> std::optional<LessonFiles> {
        if (id != "01-cube") return std::nullopt;
        // the title comes from lesson.json, not from the markdown
        return LessonFiles{id, cube_json(), "# Heading of the text\ntext", "",
                           R"({"id": "01-cube", "title": "Cube pendulum", "topic": "oscillations", "order": 1,
                               "level": "school", "minutes": 20, "goals": ["a", "b"],
                               "generator": {"preset": "cube"}, "analysis": {"kind": "pendulum", "duration": 1},
                               "hash_steps": 1, "observables": [{"name": "period", "label": "period", "unit": "s"}]})"};
    });
    Reply r = send(c, {{"type", "load"}, {"lesson", "01-cube"}, {"play", true}});
    json loaded = find_event(r, "loaded");
    CHECK(loaded["source"]["lesson"] == "01-cube");
    CHECK(loaded["title"] == "Cube pendulum");
    CHECK(c.status() == SessionStatus::playing);
    CHECK(send(c, {{"type", "load"}, {"lesson", "99-none"}}).reply.at(0)["code"] == "not_found");
    CHECK(c.lesson() == "01-cube");
}

TEST_CASE("hello and describe") {
    Controller c(ControllerLimits{}, {}, "worker");
    json h = c.hello(Role::viewer);
    CHECK(h["transport"] == "worker");
    CHECK(h["role"] == "viewer");
    CHECK(h["frame"]["header_bytes"] == frame_format::header_bytes);
    CHECK(h["frame"]["diagnostics"].size() == frame_format::diagnostic_names().size());
    CHECK(c.describe().size() == 1);
    load_cube(c);
    auto d = events_of(c.describe());
    REQUIRE(d.size() == 3);
    CHECK(d[0]["type"] == "loaded");
    // An empty session still encodes a valid frame.
    Controller e;
    auto bytes = e.frame(0);
    auto f = decode_frame(bytes.data(), bytes.size());
    REQUIRE(f);
    CHECK(f->n == 0);
    CHECK(f->status == 0);
    CHECK_FALSE(decode_frame(bytes.data(), bytes.size() - 1));
}

TEST_CASE("run CSV: header, %.17g rows, tracked particles") {
    Simulation sim = Simulation::from_json_text(cube_json());
    RunCsvOptions o;
    o.duration = 0.01;
    o.every = 0.005;
    o.track = {"p6"};
    RunCsvResult r = run_csv(sim, o);
    CHECK(r.status == "ok");
    const std::string header = r.csv.substr(0, r.csv.find('\n'));
    CHECK(header == "t,kinetic,spring,gravity,contact,dissipated,total,px,py,pz,Lx,Ly,Lz,comx,comy,comz,max_strain,"
                    "x_p6,y_p6,z_p6");
    CHECK(r.rows == 3);  // t = 0, 0.005, 0.01
    CHECK(r.steps == 20);
    // The last row holds the final state exactly (%.17g round-trips doubles).
    const std::string last = r.csv.substr(r.csv.rfind('\n', r.csv.size() - 2) + 1);
    CHECK(std::strtod(last.c_str(), nullptr) == sim.state().t);
    const long i = sim.model().index_of("p6");
    const std::string z = last.substr(last.rfind(',') + 1);
    CHECK(std::strtod(z.c_str(), nullptr) == sim.state().x[3 * i + 2]);
    Simulation bad = Simulation::from_json_text(cube_json());
    o.track = {"nope"};
    CHECK_THROWS_AS(run_csv(bad, o), std::invalid_argument);
}

TEST_CASE("parse_json_guarded: 64 levels are read, 65 are too_deep, size and syntax are named") {
    auto nested = [](std::size_t n) { return std::string(n, '[') + std::string(n, ']'); };
    CHECK(json_depth(parse_json_guarded(nested(64), 1 << 20)) == 64);
    CHECK(json_depth(parse_json_guarded("{\"a\":[{\"b\":1}]}", 100)) == 3);
    CHECK(json_depth(parse_json_guarded("5", 100)) == 0);
    auto code_of = [](const std::string& text, std::size_t max) {
        try {
            parse_json_guarded(text, max);
            return std::string("ok");
        } catch (const JsonInputError& e) {
            return e.code;
        }
    };
    CHECK(code_of(nested(65), 1 << 20) == "too_deep");
    CHECK(code_of(nested(200000), 1 << 20) == "too_deep");
    CHECK(code_of("{\"a\":" + nested(64) + "}", 1 << 20) == "too_deep");  // the object is a level too
    CHECK(code_of(std::string(101, ' ') + "1", 100) == "too_large");
    CHECK(code_of("[1,", 100) == "bad_json");
    CHECK(code_of("1e400", 100) == "bad_json");
    try {
        parse_json_guarded("[1, }", 100);
    } catch (const JsonInputError& e) {
        CHECK(e.offset == 5);  // nlohmann's byte count: the '}' is the 5th byte
    }
    // Scene files go through the same guard.
    const auto issues = validate_scene("{\"particles\":" + nested(100000) + "}");
    REQUIRE(issues.size() == 1);
    CHECK(issues[0].message.rfind("too_deep", 0) == 0);
}

TEST_CASE("a deeply nested message is refused by the controller and changes nothing") {
    Controller c;
    load_cube(c);
    const std::uint64_t before = c.simulation()->hash();
    Reply r = c.handle("{\"type\":\"edit\",\"edit\":" + std::string(70, '[') + std::string(70, ']') + "}");
    REQUIRE(r.reply.size() == 1);
    CHECK(r.reply[0]["code"] == "too_deep");
    CHECK(r.broadcast.empty());
    CHECK(c.simulation()->hash() == before);
}

TEST_CASE("deferred steps: taken by advance within its cap, bit-identical to stepping at once") {
    ControllerLimits lim;
    lim.defer_steps = true;
    Controller c(lim);
    load_cube(c);
    Reply r = send(c, {{"type", "step"}, {"n", 100}});
    CHECK_FALSE(r.frame);                 // nothing stepped inside the message
    CHECK(c.pending_steps() == 100);
    CHECK(c.simulation()->steps_taken() == 0);
    int calls = 0;
    bool framed = false;
    while (c.pending_steps() > 0 && calls < 10) {
        Reply a = c.advance(0.0, 30);     // paused: wall time is irrelevant, the cap is not
        ++calls;
        framed = a.frame;
        CHECK(c.simulation()->steps_taken() == std::min<std::uint64_t>(100, 30u * static_cast<unsigned>(calls)));
    }
    CHECK(calls == 4);                    // 30 + 30 + 30 + 10
    CHECK(framed);                        // the frame follows the last step
    Simulation ref = Simulation::from_json_text(cube_json());
    ref.step(100);
    CHECK(c.simulation()->hash() == ref.hash());
    // pause cancels what is left
    send(c, {{"type", "step"}, {"n", 50}});
    send(c, {{"type", "pause"}});
    CHECK(c.pending_steps() == 0);
    c.advance(0.0, 30);
    CHECK(c.simulation()->steps_taken() == 100);
}

TEST_CASE("hello lists every integrator of the registry with its stability limit and kind") {
    Controller c;
    const json h = c.hello(Role::solo);
    const json& list = h.at("integrators");
    REQUIRE(list.size() == integrator_names().size());
    for (std::size_t i = 0; i < list.size(); ++i) CHECK(list[i]["name"] == integrator_names()[i]);
    auto row = [&](const std::string& name) {
        for (const auto& r : list)
            if (r["name"] == name) return r;
        FAIL("no integrator " << name);
        return json();
    };
    // PHYSICS.md 3, undamped mode: symplectic Euler and Verlet 2, RK4 2 sqrt(2) = 2.83, explicit
    // Euler never (0), the implicit methods unconditionally (null).
    CHECK(row("symplectic_euler")["limit"].get<double>() == doctest::Approx(2.0).epsilon(1e-6));
    CHECK(row("verlet")["limit"].get<double>() == doctest::Approx(2.0).epsilon(1e-6));
    CHECK(row("rk4")["limit"].get<double>() == doctest::Approx(2 * std::sqrt(2.0)).epsilon(1e-6));
    CHECK(row("explicit_euler")["limit"].get<double>() == 0.0);
    CHECK(row("implicit_euler")["limit"].is_null());
    CHECK(row("implicit_midpoint")["limit"].is_null());
    for (const char* n : {"rk45", "dop853"}) CHECK(row(n)["adaptive"] == true);
    for (const char* n : {"explicit_euler", "symplectic_euler", "verlet", "rk4", "implicit_euler", "implicit_midpoint"})
        CHECK(row(n)["adaptive"] == false);
    for (const char* n : {"implicit_euler", "implicit_midpoint"}) CHECK(row(n)["implicit"] == true);
    for (const char* n : {"explicit_euler", "symplectic_euler", "verlet", "rk4", "rk45", "dop853"})
        CHECK(row(n)["implicit"] == false);
    CHECK(row("rk4")["label"] == "RK4");
}

TEST_CASE("hello gives the frame's diagnostics layout with units; the order is the frame's") {
    Controller c;
    const json f = c.hello(Role::solo)["frame"];
    const json& names = f.at("diagnostics");
    const json& units = f.at("diagnostic_units");
    REQUIRE(names.size() == 48);  // docs/protocol.md "Diagnostics order": 0 .. 47
    REQUIRE(units.size() == names.size());
    CHECK(names[33] == "vibration");
    CHECK(names[34] == "tilt");
    CHECK(units[34] == "rad");
    CHECK(names[35] == "precession");
    CHECK(names[36] == "ratio");
    CHECK(names[37] == "level");
    CHECK(names[38] == "drag");
    CHECK(names[39] == "work");
    CHECK(names[40] == "period");
    CHECK(names[41] == "nutation_period");
    CHECK(names[42] == "precession_rate");
    CHECK(units[42] == "rad/s");
    CHECK(names[43] == "history_t0");
    CHECK(names[44] == "history_t1");
    CHECK(names[45] == "spin");
    CHECK(units[45] == "rad/s");
    CHECK(names[46] == "strobe_t");
    CHECK(names[47] == "strobe_period");
    CHECK(units[47] == "s");
    CHECK(frame_format::diagnostic_index("vibration") == 33);
    CHECK(frame_format::diagnostic_index("limit") == 21);
    CHECK(frame_format::diagnostic_index("force_evals") == 23);
    CHECK_THROWS_AS(frame_format::diagnostic_index("nope"), std::out_of_range);
    CHECK(names[0] == "t");
    CHECK(units[0] == "s");
    CHECK(units[frame_format::diagnostic_index("Lz")] == "kg m^2/s");
    CHECK(units[frame_format::diagnostic_index("Izz")] == "kg m^2");
    // The values at those names are the simulation's: steps and force evaluations of RK4 (4 per step).
    load_cube(c);
    send(c, {{"type", "step"}, {"n", 10}});
    FrameView v = decode(c);
    CHECK(v.diagnostics[frame_format::diagnostic_index("steps")] == 10);
    CHECK(v.diagnostics[frame_format::diagnostic_index("force_evals")] == c.simulation()->force_evals());
    CHECK(v.diagnostics[frame_format::diagnostic_index("dt")] == 5e-4);
}

TEST_CASE("the message table: one row per type, roles, fields and the req rule in one place") {
    const auto& types = Controller::message_types();
    auto find = [&](std::string_view t) -> const MessageType* {
        for (const auto& m : types)
            if (m.type == t) return &m;
        return nullptr;
    };
    // docs/protocol.md: students may send only hello, subscribe, get_scene, ping and leave (plus
    // the transport's class messages: join/host move them to another class, resume back to their own
    // resumed session, handin hands in, and the hub itself checks that class_mode, class_show,
    // class_pause, class_push come from the teacher).
    for (const auto& m : types) {
        const bool viewer = (m.roles & role_bit(Role::viewer)) != 0;
        const bool expect = m.type == "hello" || m.type == "subscribe" || m.type == "get_scene" || m.type == "ping" ||
                            m.type == "leave" || m.type == "join" || m.type == "host" || m.transport;
        CHECK_MESSAGE(viewer == expect, m.type);
        CHECK((m.roles & role_bit(Role::solo)) != 0);
        CHECK((m.roles & role_bit(Role::teacher)) != 0);
    }
    REQUIRE(find("host"));
    CHECK(find("host")->transport);
    REQUIRE(find("resume"));
    CHECK(find("resume")->transport);
    CHECK_FALSE(find("load")->transport);
    CHECK_FALSE(find("load")->cheap);
    CHECK(find("step")->cheap);
    CHECK_FALSE(find("hello")->needs_session);
    // The checks a transport relies on, before any handler runs.
    Message m = Controller::read_message(R"({"type":"join","class":"AB","extra":1,"req":"r"})", Role::solo, 4096);
    CHECK_FALSE(m.ok());
    CHECK(m.error["pointer"] == "/extra");
    CHECK(m.error["req"] == "r");
    m = Controller::read_message(R"({"type":"host","class":"AB","token":"t"})", Role::viewer, 4096);
    REQUIRE(m.ok());
    CHECK(m.kind->type == "host");
    m = Controller::read_message(R"({"type":"play"})", Role::viewer, 4096);
    CHECK(m.error["code"] == "read_only");
    std::string long_req(65, 'x');  // a JSON string of 65 characters
    long_req.front() = long_req.back() = '"';
    m = Controller::read_message(R"({"type":"ping","req":)" + long_req + "}", Role::solo, 4096);
    CHECK(m.error["pointer"] == "/req");
    CHECK_FALSE(m.error.contains("req"));
    m = Controller::read_message(R"({"type":"ping","req":")" + std::string(62, 'x') + "\"}", Role::solo, 4096);  // 64
    CHECK(m.ok());
    m = Controller::read_message(std::string(5000, ' '), Role::solo, 4096);
    CHECK(m.error["code"] == "too_large");
    // A Controller alone answers the class messages with "unsupported".
    Controller w(ControllerLimits{}, {}, "worker");
    Reply r = w.handle(R"({"type":"leave","req":7})");
    REQUIRE(r.reply.size() == 1);
    CHECK(r.reply[0]["code"] == "unsupported");
    CHECK(r.reply[0]["req"] == 7);
}

TEST_CASE("event_text never throws: text cut inside a UTF-8 character is replaced") {
    json e = {{"type", "error"}, {"message", std::string("\xc3", 1)}};
    CHECK_THROWS(e.dump());
    const std::string text = event_text(e);
    CHECK(json::parse(text)["type"] == "error");
}
