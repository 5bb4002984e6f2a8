// Controller messages for the page's sliders and plot builder (docs/protocol.md "set_param",
// "watch"): a lesson parameter regenerates the scene with the lesson's generator (or is a live
// edit), and the precession it then shows is the theory's; watched series in the frames are the
// core's state.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/lesson.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using nlohmann::json;

namespace {

std::string lessons_dir() { return test::source_dir() + "/lessons"; }

/// The lessons folder of the source tree, as the server resolves it.
std::optional<LessonFiles> lesson_files(const std::string& id) {
    const std::string dir = lessons_dir() + "/" + id;
    if (!valid_lesson_id(id) || !std::filesystem::is_directory(dir)) return std::nullopt;
    return LessonFiles{id, test::read_text(dir + "/scene.json"), test::read_text(dir + "/lesson.md"),
                       test::read_text(dir + "/expected.json"), test::read_text(dir + "/lesson.json")};
}

Controller lesson_controller() { return Controller(ControllerLimits{}, lesson_files, "worker"); }

Reply send(Controller& c, const json& msg, Role role = Role::solo) { return c.handle(msg.dump(), role); }

json find_event(const Reply& r, const std::string& type) {
    for (const auto* list : {&r.reply, &r.broadcast})
        for (const auto& t : *list)
            if (t["type"] == type) return t;
    return nullptr;
}

FrameView frame_of(Controller& c) {
    auto bytes = c.frame(0.0, false);
    auto f = decode_frame(bytes.data(), bytes.size());
    REQUIRE(f.has_value());
    return *f;
}

/// Mean precession rate between the first and last maxima of the tilt, measured from frames of the
/// controller taken every `every` steps up to `duration`: the maxima are refined by a parabola
/// through the largest sample and its neighbours, the azimuth interpolated linearly between frames.
double measured_precession(Controller& c, double duration, int every) {
    const std::size_t itilt = frame_format::diagnostic_index("tilt"), iprec = frame_format::diagnostic_index("precession");
    std::vector<double> t, tilt, phi;
    for (;;) {
        const FrameView f = frame_of(c);
        t.push_back(f.t);
        tilt.push_back(f.diagnostics[itilt]);
        phi.push_back(f.diagnostics[iprec]);
        if (f.t >= duration) break;
        send(c, {{"type", "step"}, {"n", every}});
    }
    // One maximum per excursion above the mid level (hysteresis of 10 % of the range, so the
    // springs' jitter cannot split an excursion).
    const auto [mn, mx] = std::minmax_element(tilt.begin(), tilt.end());
    const double mid = 0.5 * (*mn + *mx), eps = 0.1 * (*mx - *mn);
    std::vector<double> tmax;
    bool above = tilt[0] > mid, have = false;
    std::size_t best = 0;
    for (std::size_t i = 0; i < tilt.size(); ++i) {
        if (!above && tilt[i] > mid + eps) above = have = true, best = i;
        if (!above) continue;
        if (tilt[i] > tilt[best]) best = i;
        if (tilt[i] < mid - eps) {
            above = false;
            if (have && best > 0 && best + 1 < tilt.size()) {
                const double den = tilt[best - 1] - 2 * tilt[best] + tilt[best + 1];
                const double off = den != 0 ? 0.5 * (tilt[best - 1] - tilt[best + 1]) / den : 0.0;
                tmax.push_back(t[best] + off * (t[best + 1] - t[best]));
            }
            have = false;
        }
    }
    REQUIRE(tmax.size() >= 2);
    auto phi_at = [&](double x) {
        std::size_t i = 1;
        while (i + 1 < t.size() && t[i] < x) ++i;
        return phi[i - 1] + (x - t[i - 1]) / (t[i] - t[i - 1]) * (phi[i] - phi[i - 1]);
    };
    return (phi_at(tmax.back()) - phi_at(tmax.front())) / (tmax.back() - tmax.front());
}

json param_of(const json& loaded, const std::string& name) {
    for (const json& p : loaded.at("parameters"))
        if (p["name"] == name) return p;
    return nullptr;
}

}  // namespace

TEST_CASE("set_param omega on the top: the scene is built again and precesses at the theory's rate") {
    const LessonMeta meta = load_lesson(lessons_dir() + "/02-top");
    const LessonObservable* obs = nullptr;
    for (const auto& o : meta.observables)
        if (o.name == "mean_precession") obs = &o;
    REQUIRE(obs);
    Controller c = lesson_controller();
    const json loaded = find_event(send(c, {{"type", "load"}, {"lesson", "02-top"}}), "loaded");
    REQUIRE(loaded.contains("parameters"));
    const json omega = param_of(loaded, "omega");
    REQUIRE(omega.is_object());
    CHECK(omega["value"] == 100.0);
    CHECK(omega["live"] == false);
    CHECK(omega["unit"] == "rad/s");
    CHECK(param_of(loaded, "k")["live"] == true);
    // The theory at the lesson's own parameters is expected.json's theory value.
    const json expected = json::parse(test::read_text(lessons_dir() + "/02-top/expected.json"));
    const double theory100 = loaded["theory"]["mean_precession"]["value"].get<double>();
    CHECK(theory100 == doctest::Approx(expected["observables"]["mean_precession"]["theory"].get<double>()).epsilon(1e-6));

    Reply r = send(c, {{"type", "set_param"}, {"name", "omega"}, {"value", 50}, {"req", "p1"}});
    const json reloaded = find_event(r, "loaded"), param = find_event(r, "param");
    REQUIRE(reloaded.is_object());
    REQUIRE(param.is_object());
    CHECK(reloaded["reason"] == "param");
    CHECK(reloaded["source"]["lesson"] == "02-top");
    CHECK(param_of(reloaded, "omega")["value"] == 50.0);
    CHECK(param["regenerated"] == true);
    CHECK(c.status() == SessionStatus::paused);
    // The scene is the generator's with omega = 50 and every other argument of lesson.json.
    auto args = generator_params(meta);
    for (auto& [k, v] : args)
        if (k == "omega") v = "50";
    SceneSpec want = generate(meta.preset, args);
    want.name = meta.title;
    CHECK(find_event(send(c, {{"type", "get_scene"}}), "scene")["scene"] == scene_to_json(want));
    CHECK(frame_of(c).hash == Simulation(want).hash());

    // Half the spin: the slow-top estimate M g l / (I3 omega) doubles; the exact theory moves by far
    // more than the tolerance, so the measurement below tells the two apart.
    const double theory50 = param["theory"]["mean_precession"]["value"].get<double>();
    CHECK(theory50 > 1.5 * theory100);
    const double measured = measured_precession(c, meta.analysis_duration, 1);
    CAPTURE(measured);
    CAPTURE(theory50);
    MESSAGE("omega 50: measured mean precession " << measured << " rad/s, theory " << theory50 << ", relative " << std::fabs(measured - theory50) / theory50 << " (tolerance " << obs->tolerance << "); at omega 100 the theory is " << theory100);
    CHECK(std::fabs(measured - theory50) / theory50 <= obs->tolerance);
    CHECK(std::fabs(measured - theory100) / theory100 > 100 * obs->tolerance);

    // A live parameter keeps the regenerated scene and edits it: dt.
    r = send(c, {{"type", "set_param"}, {"name", "dt"}, {"value", 1e-4}});
    CHECK(find_event(r, "param")["regenerated"] == false);
    CHECK(find_event(r, "edited").is_object());
    CHECK(c.simulation()->dt() == 1e-4);
    CHECK(c.simulation()->state().t > 3.9);  // not restarted
    // ... and the next regeneration builds with it (dt is a generator argument too).
    send(c, {{"type", "set_param"}, {"name", "tilt"}, {"value", 20}});
    CHECK(c.simulation()->dt() == 1e-4);
    CHECK(c.simulation()->state().t == 0);
}

TEST_CASE("every generator parameter of every lesson, at its default, rebuilds the lesson's scene exactly") {
    int rebuilt = 0;
    for (const LessonMeta& m : load_lessons(lessons_dir())) {
        CAPTURE(m.id);
        Controller c = lesson_controller();
        send(c, {{"type", "load"}, {"lesson", m.id}});
        const std::uint64_t h0 = frame_of(c).hash;
        const json scene0 = find_event(send(c, {{"type", "get_scene"}}), "scene")["scene"];
        for (const LessonParameter& p : m.parameters) {
            if (p.live) continue;
            CAPTURE(p.name);
            Reply r = send(c, {{"type", "set_param"}, {"name", p.name}, {"value", p.def}});
            REQUIRE(find_event(r, "error").is_null());
            CHECK(find_event(r, "loaded")["reason"] == "param");
            CHECK(frame_of(c).hash == h0);
            CHECK(find_event(send(c, {{"type", "get_scene"}}), "scene")["scene"] == scene0);
            ++rebuilt;
        }
    }
    CHECK(rebuilt >= 6);  // omega and tilt of 02, 04 and 06
}

TEST_CASE("live parameters: k scales every spring, so omega_max by sqrt(factor); m edits the particles it names") {
    Controller c = lesson_controller();
    const json adv0 = find_event(send(c, {{"type", "load"}, {"lesson", "01-cube-pendulum"}}), "advisor");
    Reply r = send(c, {{"type", "set_param"}, {"name", "k"}, {"value", 4e5}});
    REQUIRE(find_event(r, "error").is_null());
    for (double k : c.simulation()->model().spring_k) CHECK(k == 4e5);
    const json adv = find_event(r, "advisor");
    CHECK(adv["omega_max"].get<double>() == doctest::Approx(2 * adv0["omega_max"].get<double>()).epsilon(1e-9));
    CHECK(find_event(r, "param")["values"]["k"] == 4e5);

    // The unbalanced top's "mass of particle r0": r0 only (the one particle whose mass is its default).
    send(c, {{"type", "load"}, {"lesson", "04-unbalanced-top"}});
    const Model before = c.simulation()->model();
    r = send(c, {{"type", "set_param"}, {"name", "m"}, {"value", 0.2}});
    REQUIRE(find_event(r, "error").is_null());
    const Model& after = c.simulation()->model();
    for (std::size_t i = 0; i < after.n; ++i) {
        CAPTURE(after.ids[i]);
        CHECK(after.mass[i] == (after.ids[i] == "r0" ? 0.2 : before.mass[i]));
    }
    // Rebuilt with a new spin, r0 keeps the student's mass.
    send(c, {{"type", "set_param"}, {"name", "omega"}, {"value", 80}});
    CHECK(c.simulation()->model().mass[std::size_t(c.simulation()->model().index_of("r0"))] == 0.2);
}

TEST_CASE("set_param errors name the field and change nothing") {
    Controller c = lesson_controller();
    send(c, {{"type", "load"}, {"lesson", "02-top"}});
    const std::uint64_t h0 = frame_of(c).hash;
    auto error = [&](const json& msg) {
        Reply r = send(c, msg);
        REQUIRE(r.reply.size() == 1);
        CHECK(frame_of(c).hash == h0);
        return r.reply[0];
    };
    json e = error({{"type", "set_param"}, {"name", "spin"}, {"value", 1}});
    CHECK(e["pointer"] == "/name");
    CHECK(e["message"].get<std::string>().find("k, m, dt, omega, tilt") != std::string::npos);
    e = error({{"type", "set_param"}, {"name", "omega"}, {"value", 500}});
    CHECK(e["pointer"] == "/value");
    CHECK(e["message"] == "/value: must be in [20, 200], got 500");
    e = error({{"type", "set_param"}, {"name", "omega"}, {"value", "fast"}});
    CHECK(e["pointer"] == "/value");
    e = error({{"type", "set_param"}, {"name", "omega"}});
    CHECK(e["message"] == "/value: required");
    e = error({{"type", "set_param"}, {"name", "omega"}, {"value", 50}, {"extra", 1}});
    CHECK(e["pointer"] == "/extra");
    // A student watching a class cannot move the teacher's sliders.
    CHECK(send(c, {{"type", "set_param"}, {"name", "omega"}, {"value", 50}}, Role::viewer).reply.at(0)["code"] == "read_only");
    // A scene that did not come from a lesson has no parameters.
    Controller s;
    send(s, {{"type", "load"}, {"scene", json::parse(test::read_text(lessons_dir() + "/02-top/scene.json"))}});
    e = send(s, {{"type", "set_param"}, {"name", "omega"}, {"value", 50}}).reply.at(0);
    CHECK(e["pointer"] == "/name");
    CHECK(e["message"].get<std::string>().find("not loaded from a lesson") != std::string::npos);
}

TEST_CASE("watch: particle coordinates and speeds, spring lengths and strains in every frame") {
    Controller c = lesson_controller();
    send(c, {{"type", "load"}, {"lesson", "01-cube-pendulum"}});
    const Model& m0 = c.simulation()->model();
    const std::string pid = m0.ids[m0.n_free - 1], sid = m0.spring_ids[3];
    Reply r = send(c, {{"type", "watch"},
                       {"series", json::array({{{"particle", pid}, {"q", "z"}},
                                               {{"particle", pid}, {"q", "speed"}},
                                               {{"spring", sid}, {"q", "length"}},
                                               {{"spring", 5}, {"q", "strain"}}})}});
    const json w = find_event(r, "watching");
    REQUIRE(w.is_object());
    REQUIRE(w["series"].size() == 4);
    CHECK(w["series"][0]["key"] == "z:" + pid);
    CHECK(w["series"][0]["unit"] == "m");
    CHECK(w["series"][1]["unit"] == "m/s");
    CHECK(w["series"][3]["spring"] == m0.spring_ids[5]);
    CHECK(w["series"][3]["unit"] == "-");
    send(c, {{"type", "step"}, {"n", 400}});
    const FrameView f = frame_of(c);
    REQUIRE(f.watch.size() == 4);
    const Simulation& sim = *c.simulation();
    const Model& m = sim.model();
    const State& s = sim.state();
    const std::size_t i = std::size_t(m.index_of(pid));
    CHECK(f.watch[0] == s.x[3 * i + 2]);
    CHECK(f.watch[1] == std::sqrt(s.v[3 * i] * s.v[3 * i] + s.v[3 * i + 1] * s.v[3 * i + 1] + s.v[3 * i + 2] * s.v[3 * i + 2]));
    CHECK(f.watch[1] > 0);  // it swings
    const std::size_t a = m.spring_a[3], b = m.spring_b[3];
    const double L = std::sqrt(std::pow(s.x[3 * b] - s.x[3 * a], 2) + std::pow(s.x[3 * b + 1] - s.x[3 * a + 1], 2) +
                               std::pow(s.x[3 * b + 2] - s.x[3 * a + 2], 2));
    CHECK(f.watch[2] == L);
    CHECK(f.watch[3] == spring_strain(m, s.x.data(), 5));
    // The frame without watched series is the plain layout, byte for byte the same otherwise.
    auto with = c.frame(0.0, false);
    send(c, {{"type", "watch"}, {"series", json::array()}});
    auto without = c.frame(0.0, false);
    CHECK(with.size() == without.size() + 8 + 8 * 4);
    // A watched spring that an edit removes becomes a gap (NaN); the others go on.
    send(c, {{"type", "watch"}, {"series", json::array({{{"spring", sid}, {"q", "length"}}, {{"particle", pid}, {"q", "x"}}})}});
    REQUIRE(find_event(send(c, {{"type", "edit"}, {"edit", {{"op", "remove_spring"}, {"id", sid}}}}), "error").is_null());
    const FrameView g = frame_of(c);
    CHECK(std::isnan(g.watch[0]));
    CHECK(g.watch[1] == c.simulation()->state().x[3 * std::size_t(c.simulation()->model().index_of(pid))]);
    // A new scene clears the list, and says so.
    r = send(c, {{"type", "load"}, {"lesson", "02-top"}});
    CHECK(find_event(r, "watching")["series"].empty());
    CHECK(frame_of(c).watch.empty());
}

TEST_CASE("watch errors name the series and the field") {
    Controller c = lesson_controller();
    CHECK(send(c, {{"type", "watch"}, {"series", json::array()}}).reply.at(0)["code"] == "not_loaded");
    send(c, {{"type", "load"}, {"lesson", "02-top"}});
    auto err = [&](const json& series) { return send(c, {{"type", "watch"}, {"series", series}}).reply.at(0); };
    json e = err(json::array({{{"particle", "v"}, {"q", "x"}}, {{"particle", "nope"}, {"q", "x"}}}));
    CHECK(e["pointer"] == "/series/1/particle");
    e = err(json::array({{{"particle", "v"}, {"q", "length"}}}));
    CHECK(e["pointer"] == "/series/0/q");
    CHECK(e["message"].get<std::string>().find("x, y, z, vx, vy, vz, speed") != std::string::npos);
    e = err(json::array({{{"spring", 1000}, {"q", "length"}}}));
    CHECK(e["pointer"] == "/series/0/spring");
    e = err(json::array({{{"spring", "s0"}, {"particle", "v"}, {"q", "length"}}}));
    CHECK(e["pointer"] == "/series/0");
    e = err(json::array({{{"particle", "v"}, {"q", "x"}}, {{"particle", "v"}, {"q", "x"}}}));
    CHECK(e["message"].get<std::string>().find("appears twice") != std::string::npos);
    json many = json::array();
    for (int i = 0; i < 33; ++i) many.push_back({{"spring", i}, {"q", "length"}});
    CHECK(err(many)["code"] == "limit");
    CHECK(send(c, {{"type", "watch"}, {"series", json::array()}}, Role::viewer).reply.at(0)["code"] == "read_only");
    CHECK(frame_of(c).watch.empty());
}

TEST_CASE("the spin diagnostic: the top's rate about its figure axis, as the generator set it") {
    Controller c = lesson_controller();
    const std::size_t ispin = frame_format::diagnostic_index("spin");
    send(c, {{"type", "load"}, {"lesson", "02-top"}});
    // started in rigid rotation at omega = 100 rad/s about the figure axis (lesson.json)
    CHECK(frame_of(c).diagnostics[ispin] == doctest::Approx(100).epsilon(1e-3));
    send(c, {{"type", "set_param"}, {"name", "omega"}, {"value", 150}});
    CHECK(frame_of(c).diagnostics[ispin] == doctest::Approx(150).epsilon(1e-3));
    send(c, {{"type", "step"}, {"n", 4000}});  // 0.5 s: L . e3 and I3 are conserved by the rigid top
    CHECK(frame_of(c).diagnostics[ispin] == doctest::Approx(150).epsilon(1e-3));
    send(c, {{"type", "load"}, {"lesson", "01-cube-pendulum"}});
    CHECK(std::isnan(frame_of(c).diagnostics[ispin]));
}

TEST_CASE("readouts per lesson: on where the lesson's observables name a period, a nutation or a precession") {
    // lesson.json observables (lessons/*/lesson.json): 01 "period", 02 "nutation_period" and
    // "mean_precession", 09 "period_m0"; 05 and 08 have none of them
    for (const auto& lesson_on : std::vector<std::pair<std::string, bool>>{
             {"01-cube-pendulum", true}, {"02-top", true}, {"09-mass-on-a-spring", true},
             {"05-irregular-object", false}, {"08-stability", false}}) {
        const std::string& id = lesson_on.first;  // named: CAPTURE's lambda captures it
        const bool on = lesson_on.second;
        CAPTURE(id);
        Controller c = lesson_controller();
        send(c, {{"type", "load"}, {"lesson", id}});
        CHECK(c.readouts_on() == on);
    }
    // the top's readouts from the load, without a request: its nutation period after 2 s (4.6
    // nutations) against expected.json's theory, to the lesson's tolerance doubled (the lesson
    // measures over 4 s)
    Controller c = lesson_controller();
    send(c, {{"type", "load"}, {"lesson", "02-top"}});
    send(c, {{"type", "step"}, {"n", 16000}});
    const double theory = json::parse(test::read_text(lessons_dir() + "/02-top/expected.json"))["observables"]["nutation_period"]["theory"];
    const double nutation = frame_of(c).diagnostics[frame_format::diagnostic_index("nutation_period")];
    CHECK(std::fabs(nutation - theory) / theory < 1e-3);
    // a rebuilt lesson (a generator parameter) keeps them on
    const LessonMeta meta = load_lesson(lessons_dir() + "/02-top");
    for (const LessonParameter& p : meta.parameters) {
        if (p.live) continue;
        send(c, {{"type", "set_param"}, {"name", p.name}, {"value", p.def}});
        CHECK(c.readouts_on());
        break;
    }
}
