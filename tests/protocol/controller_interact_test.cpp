// The Controller's hands-on messages in process: grab / drag / release (the drag spring's work in
// the frame's energy bookkeeping, the advisor's view of it), bulk edits through "edit", the live
// readouts ("measure" and the frame's period), and the history ring buffer ("history", "seek"):
// a run resumed from a seek is bit-identical to one that never went back; its memory is bounded.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "hooke/generators.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using nlohmann::json;

namespace {
Reply send(Controller& c, const json& msg) { return c.handle(msg.dump(), Role::solo); }
json find_event(const Reply& r, const std::string& type) {
    for (const auto* list : {&r.reply, &r.broadcast})
        for (const auto& e : *list)
            if (e["type"] == type) return json::parse(event_text(e));
    return nullptr;
}
FrameView frame_of(Controller& c) {
    auto bytes = c.frame(0.0);
    auto f = decode_frame(bytes.data(), bytes.size());
    REQUIRE(f.has_value());
    return *f;
}
double diag(const FrameView& f, const char* name) { return f.diagnostics[frame_format::diagnostic_index(name)]; }
json scene_json(const SceneSpec& s) { return json::parse(scene_to_json_text(s)); }
}  // namespace

TEST_CASE("grab, drag, release: the frame carries the drag energy and the user's work; E + W - reference stays small") {
    Controller c;
    send(c, {{"type", "load"}, {"scene", scene_json(test::spring_mass(100, 1, 0, 1e-3))}});
    const double ref0 = diag(frame_of(c), "energy_reference");  // E0
    Reply g = send(c, {{"type", "grab"}, {"particle", "mass"}, {"target", {1.0, 0.3, 0}}});
    const json d = find_event(g, "drag");
    REQUIRE(d.is_object());
    CHECK(d["action"] == "grab");
    CHECK(d["particle"] == "mass");
    CHECK(d["h_omega"].get<double>() <= 0.1 + 1e-12);  // the default stiffness is stable at this dt
    const json a = find_event(g, "advisor");
    REQUIRE(a.contains("drag"));
    // the advisor's step frequency includes the drag spring: omega^2 <= omega_springs^2 + k/m
    const double w_springs = std::sqrt(100.0 / 1.0);
    const double w_drag = d["omega"].get<double>();
    CHECK(a["drag"]["omega_step"].get<double>() == doctest::Approx(std::hypot(w_springs, w_drag)).epsilon(1e-6));
    CHECK(a["h_omega"].get<double>() == doctest::Approx(1e-3 * std::hypot(w_springs, w_drag)).epsilon(1e-6));
    FrameView f = frame_of(c);
    const double kd = d["k"].get<double>();
    CHECK(diag(f, "drag") == doctest::Approx(0.5 * kd * 0.09).epsilon(1e-12));
    CHECK(diag(f, "work") == doctest::Approx(0.5 * kd * 0.09).epsilon(1e-12));
    for (int i = 0; i < 10; ++i) {
        send(c, {{"type", "step"}, {"n", 50}});
        send(c, {{"type", "drag"}, {"target", {1.0 + 0.02 * i, 0.3, 0.01 * i}}});
        CHECK(std::fabs(diag(frame_of(c), "drift")) < 1e-5);  // RK4's own error (drag_test.cpp); a lost work is J
    }
    f = frame_of(c);
    CHECK(diag(f, "energy_reference") == doctest::Approx(ref0 + diag(f, "work")).epsilon(1e-12));  // E0 + the hand's work
    CHECK(test::x_of(*c.simulation(), "mass", 1) > 0.1);  // it was pulled
    Reply r = send(c, {{"type", "release"}});
    CHECK(find_event(r, "drag")["action"] == "release");
    CHECK(!find_event(r, "advisor").contains("drag"));
    const double ref = diag(frame_of(c), "energy_reference");
    send(c, {{"type", "step"}, {"n", 2000}});
    f = frame_of(c);
    CHECK(diag(f, "drag") == 0.0);
    CHECK(diag(f, "energy_reference") == ref);  // no more work: E + W is conserved again
    CHECK(std::fabs(diag(f, "drift")) < 1e-5);
}

TEST_CASE("grab errors: pointers into the message, nothing changes") {
    Controller c;
    CHECK(find_event(send(c, {{"type", "grab"}, {"particle", "mass"}, {"target", {0, 0, 0}}}), "error")["code"] == "not_loaded");
    send(c, {{"type", "load"}, {"scene", scene_json(test::spring_mass(100, 1, 0, 1e-3))}});
    auto ptr = [&](const json& m) { return find_event(send(c, m), "error")["pointer"]; };
    CHECK(ptr({{"type", "grab"}, {"particle", "anchor"}, {"target", {0, 0, 0}}}) == "/particle");
    CHECK(ptr({{"type", "grab"}, {"particle", "mass"}, {"target", {0, "a", 0}}}) == "/target/1");
    CHECK(ptr({{"type", "grab"}, {"particle", "mass"}, {"target", {0, 0}}}) == "/target");
    CHECK(ptr({{"type", "grab"}, {"particle", "mass"}, {"target", {0, 0, 0}}, {"k", 1e9}}) == "/k");
    CHECK(ptr({{"type", "grab"}, {"particle", "mass"}, {"target", {0, 0, 0}}, {"x", 1}}) == "/x");
    CHECK(ptr({{"type", "drag"}, {"target", {0, 0, 0}}}) == "/type");
    CHECK(!c.simulation()->drag());
    CHECK(send(c, {{"type", "release"}}).broadcast.empty());  // nothing held: nothing to do
}

TEST_CASE("edit set_springs all x 4 on the cube: the advisor event's omega_max doubles") {
    Controller c;
    const Reply l = send(c, {{"type", "load"}, {"scene", scene_json(make_cube(CubeParams{}))}});
    const double w0 = find_event(l, "advisor")["omega_max"].get<double>();
    const Reply e = send(c, {{"type", "edit"}, {"edit", {{"op", "set_springs"}, {"ids", "all"}, {"scale_k", 4}}}});
    const json ed = find_event(e, "edited");
    REQUIRE(ed.is_object());
    CHECK(ed["values"]["springs"].size() == 28);
    CHECK(find_event(e, "advisor")["omega_max"].get<double>() / w0 == doctest::Approx(2.0).epsilon(1e-6));
}

TEST_CASE("measure and the frame's period: a mass on a spring reads 2 pi sqrt(m/k)") {
    Controller c;
    const double k = 40, m = 0.25, T = 2 * std::numbers::pi * std::sqrt(m / k);
    send(c, {{"type", "load"}, {"scene", scene_json(test::spring_mass(k, m, 0.05, 1e-3))}});
    CHECK(std::isnan(diag(frame_of(c), "period")));
    const Reply r = send(c, {{"type", "measure"}, {"particle", "mass"}, {"axis", "x"}});
    CHECK(find_event(r, "readouts")["period_source"] == "mass");
    send(c, {{"type", "step"}, {"n", 8000}});
    CHECK(std::fabs(diag(frame_of(c), "period") - T) / T < 1e-4);
    const json ro = find_event(send(c, {{"type", "measure"}}), "readouts");  // back to the centre of mass, auto axis
    CHECK(ro["period_source"] == "com");
    CHECK(find_event(send(c, {{"type", "measure"}, {"axis", "w"}}), "error")["pointer"] == "/axis");
    CHECK(find_event(send(c, {{"type", "measure"}, {"particle", "zz"}}), "error")["pointer"] == "/particle");
}

TEST_CASE("readouts only where asked for: off for a scene without observables, on mid-run by measure, off again") {
    Controller c;
    const double k = 40, m = 0.25, T = 2 * std::numbers::pi * std::sqrt(m / k);
    send(c, {{"type", "load"}, {"scene", scene_json(test::spring_mass(k, m, 0.05, 1e-3))}});
    // a plain scene (no lesson, no request): the oscillation runs 16 periods, nothing is measured
    CHECK_FALSE(c.readouts_on());
    send(c, {{"type", "step"}, {"n", 8000}});
    const FrameView off = frame_of(c);
    CHECK(std::isnan(diag(off, "period")));
    CHECK(std::isnan(diag(off, "nutation_period")));
    CHECK(std::isnan(diag(off, "precession_rate")));
    // turned on mid-run (t = 8 s): nothing yet; the period once the coordinate has turned at a
    // maximum and a minimum and then crossed its mid level upwards twice: within three periods
    const json on = find_event(send(c, {{"type", "measure"}}), "readouts");
    CHECK(on["on"] == true);
    CHECK(on["period"].is_null());
    CHECK(c.readouts_on());
    send(c, {{"type", "step"}, {"n", static_cast<int>(std::ceil(0.5 * T / 1e-3))}});
    CHECK(std::isnan(diag(frame_of(c), "period")));  // half a period: one turning point only
    send(c, {{"type", "step"}, {"n", static_cast<int>(std::ceil(2.5 * T / 1e-3))}});
    CHECK(std::fabs(diag(frame_of(c), "period") - T) / T < 1e-4);
    // a client's request holds across loads
    send(c, {{"type", "load"}, {"scene", scene_json(test::spring_mass(4 * k, m, 0.05, 1e-3))}});
    CHECK(c.readouts_on());
    send(c, {{"type", "step"}, {"n", 3000}});
    CHECK(std::fabs(diag(frame_of(c), "period") - T / 2) / T < 1e-4);
    // and off again: null in the event, NaN in the frame, also after more steps and a new load
    const json no = find_event(send(c, {{"type", "measure"}, {"on", false}}), "readouts");
    CHECK(no["on"] == false);
    CHECK(no["period"].is_null());
    CHECK_FALSE(c.readouts_on());
    send(c, {{"type", "step"}, {"n", 3000}});
    CHECK(std::isnan(diag(frame_of(c), "period")));
    send(c, {{"type", "load"}, {"scene", scene_json(test::spring_mass(k, m, 0.05, 1e-3))}});
    CHECK_FALSE(c.readouts_on());
    CHECK(find_event(send(c, {{"type", "measure"}, {"on", 1}}), "error")["pointer"] == "/on");
}

TEST_CASE("seek: scrub back 5 s, resume; the hash after N more steps equals an uninterrupted run's") {
    const std::string cube = scene_to_json_text(make_cube(CubeParams{}));  // RK4, dt 5e-4
    Controller a;
    send(a, {{"type", "load"}, {"scene", json::parse(cube)}, {"play", true}});
    for (int i = 0; i < 300; ++i) a.advance(1.0 / 30);  // 10 s of wall time at rate 1
    send(a, {{"type", "pause"}});
    const double t_end = a.simulation()->state().t;
    const json h = find_event(send(a, {{"type", "history"}}), "history");
    CHECK(h["count"].get<std::size_t>() >= 290);  // one state per frame (30 per second)
    CHECK(h["t1"].get<double>() == t_end);
    const Reply s = send(a, {{"type", "seek"}, {"t", t_end - 5}});
    CHECK(find_event(s, "status")["status"] == "paused");
    const double t_seek = a.simulation()->state().t;
    CHECK(t_seek <= t_end - 5);
    CHECK(t_seek > t_end - 5.1);
    const std::uint64_t hash_seek = a.simulation()->hash();
    const auto steps_seek = static_cast<std::size_t>(std::llround(t_seek / 5e-4));
    send(a, {{"type", "step"}, {"n", 3000}});
    const std::uint64_t resumed = a.simulation()->hash();
    // the run that never went back
    Controller b;
    send(b, {{"type", "load"}, {"scene", json::parse(cube)}});
    send(b, {{"type", "step"}, {"n", steps_seek}});
    CHECK(b.simulation()->state().t == t_seek);
    CHECK(b.simulation()->hash() == hash_seek);
    send(b, {{"type", "step"}, {"n", 3000}});
    CHECK(b.simulation()->hash() == resumed);
    // the future after the seek was dropped when the run went on from there
    const json h2 = find_event(send(a, {{"type", "history"}}), "history");
    CHECK(h2["t1"].get<double>() == a.simulation()->state().t);
    CHECK(h2["t1"].get<double>() < t_end);
}

TEST_CASE("history: bounded by seconds x rate and by bytes; errors") {
    ControllerLimits lim;
    lim.history_seconds = 1;  // 30 entries
    Controller a(lim);
    CHECK(find_event(send(a, {{"type", "seek"}, {"t", 0}}), "error")["code"] == "not_loaded");
    send(a, {{"type", "load"}, {"scene", scene_json(make_cube(CubeParams{}))}, {"play", true}});
    for (int i = 0; i < 120; ++i) a.advance(1.0 / 30);
    CHECK(find_event(send(a, {{"type", "history"}}), "history")["count"] == 30);
    ControllerLimits tiny;
    tiny.max_history_bytes = 4096;  // a few cube states (8 particles: about 500 bytes each)
    Controller b(tiny);
    send(b, {{"type", "load"}, {"scene", scene_json(make_cube(CubeParams{}))}, {"play", true}});
    for (int i = 0; i < 120; ++i) b.advance(1.0 / 30);
    const json h = find_event(send(b, {{"type", "history"}}), "history");
    CHECK(h["bytes"].get<std::size_t>() <= 4096);
    CHECK(h["count"].get<std::size_t>() >= 2);
    CHECK(h["count"].get<std::size_t>() < 10);
    CHECK(find_event(send(b, {{"type", "seek"}, {"t", "x"}}), "error")["pointer"] == "/t");
    // before the first entry: the first one
    send(b, {{"type", "seek"}, {"t", -1}});
    CHECK(b.simulation()->state().t == h["t0"].get<double>());
}

TEST_CASE("edit set_plane: the loaded event carries the new plane; a refused one changes nothing") {
    Controller c;
    send(c, {{"type", "load"}, {"scene", scene_json(test::lesson_scene("05-irregular-object"))}});
    const Reply e = send(c, {{"type", "edit"}, {"edit", {{"op", "set_plane"}, {"index", 0}, {"friction", 0.7}, {"damping", 3}}}});
    const json l = find_event(e, "loaded");
    REQUIRE(l.is_object());
    CHECK(l["reason"] == "edit");
    CHECK(l["planes"][0]["friction"] == 0.7);
    CHECK(l["planes"][0]["damping"] == 3.0);
    const json err = find_event(send(c, {{"type", "edit"}, {"edit", {{"op", "set_plane"}, {"index", 0}, {"normal", {0, 0, 0}}}}}), "error");
    CHECK(err["pointer"] == "/edit/normal");
    CHECK(c.simulation()->model().planes[0].friction == 0.7);
}
