// The physics that the page shows and the core computes once: the top's tilt and continuous
// precession angle (top_axis, AngleUnwrap, TopTrace, frame diagnostics 34-35), the stability
// ratio and level (advisor event, frame diagnostics 36-37), spring strain and mechanical energy.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "forces/forces.hpp"
#include "hooke/controller.hpp"
#include "hooke/observables.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using nlohmann::json;

namespace {
constexpr double kPi = std::numbers::pi;

template <class T>
json as_json(const T& e) {
    if constexpr (std::is_same_v<std::decay_t<T>, json>) return e;
    else return json::parse(e);
}

double diag(const FrameView& f, const char* name) {
    const auto& names = frame_format::diagnostic_names();
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return f.diagnostics[i];
    FAIL("no diagnostic " << name);
    return 0;
}
}  // namespace

TEST_CASE("top_axis: the generated top's axis is tilted by the tilt it was built with, in the x-z plane") {
    for (double tilt_deg : {0.0, 20.0, 30.0, 60.0}) {
        CAPTURE(tilt_deg);
        TopParams p;
        p.tilt_deg = tilt_deg;
        const SceneSpec s = make_top(p);
        const Model m = compile(s);
        const State x = initial_state(s, m);
        const auto u = top_axis(m, x.x.data());
        REQUIRE(u.has_value());
        // built upright along +z, then rotated by the tilt about +y: the axis leans towards +x
        CHECK(u->tilt == doctest::Approx(tilt_deg * kPi / 180).epsilon(1e-14));
        if (tilt_deg > 0) CHECK(u->azimuth == doctest::Approx(0.0).scale(1.0).epsilon(1e-14));
    }
    // no roles: no axis
    SceneSpec s = make_top(TopParams{});
    s.roles.clear();
    const Model m = compile(s);
    CHECK_FALSE(top_axis(m, initial_state(s, m).x.data()).has_value());
}

TEST_CASE("AngleUnwrap: an azimuth wrapped into (-pi, pi] comes back as the continuous angle") {
    AngleUnwrap up, down;
    for (int k = 0; k < 40; ++k) {
        const double phi = 0.7 * k;  // 28 rad: four and a half turns
        CAPTURE(k);
        CHECK(up.next(std::atan2(std::sin(phi), std::cos(phi))) == doctest::Approx(phi).epsilon(1e-12));
        CHECK(down.next(std::atan2(std::sin(-phi), std::cos(-phi))) == doctest::Approx(-phi).epsilon(1e-12));
    }
    up.reset();
    CHECK(up.next(3.0) == 3.0);  // a fresh start: no turns added
}

TEST_CASE("TopTrace restarts the precession angle when the time goes back") {
    Simulation sim(test::lesson_scene("02-top"));
    TopTrace trace;
    const auto first = trace.sample(sim.model(), sim.state());
    double last = first[1];
    while (sim.state().t < 1.0) {
        sim.step(100);
        last = trace.sample(sim.model(), sim.state())[1];
    }
    // about 1 s at the lesson's mean precession, 0.6085 rad/s (README; the nutation moves the
    // angle by up to ~0.04 rad about the mean motion): the angle has grown by about that much
    CHECK(last - first[1] == doctest::Approx(0.6085 * sim.state().t).epsilon(0.15));
    sim.reset();
    const auto again = trace.sample(sim.model(), sim.state());
    CHECK(again[0] == first[0]);
    CHECK(again[1] == first[1]);
}

TEST_CASE("frames carry the top's tilt and precession and the stability ratio and level, as the core computes them") {
    Controller c;
    const SceneSpec s = test::lesson_scene("02-top");
    const Reply r = c.handle(json{{"type", "load"}, {"scene", scene_to_json(s)}}.dump());
    json advisor;
    for (const auto& e : r.broadcast)
        if (json j = as_json(e); j["type"] == "advisor") advisor = j;
    REQUIRE(advisor.is_object());
    const auto bytes = c.frame(0.0, false);
    const auto f = decode_frame(bytes.data(), bytes.size());
    REQUIRE(f.has_value());
    Simulation sim(s);
    const auto u = top_axis(sim.model(), sim.state().x.data());
    CHECK(diag(*f, "tilt") == u->tilt);
    CHECK(diag(*f, "precession") == u->azimuth);
    CHECK(diag(*f, "ratio") == doctest::Approx(advisor["ratio"].get<double>()).epsilon(1e-12));
    const char* names[] = {"ok", "warning", "unstable"};
    CHECK(names[int(diag(*f, "level"))] == advisor["level"].get<std::string>());
    // the cube is not a top
    Controller cube;
    cube.handle(json{{"type", "load"}, {"scene", scene_to_json(make_cube(CubeParams{}))}}.dump());
    const auto cb = cube.frame(0.0, false);
    const auto cf = decode_frame(cb.data(), cb.size());
    REQUIRE(cf.has_value());
    CHECK(std::isnan(diag(*cf, "tilt")));
    CHECK(std::isnan(diag(*cf, "precession")));
}

TEST_CASE("stability ratio and level: the gauge's thresholds (0.8 warning, 1 unstable)") {
    CHECK(stability_ratio(1.0, 2.0) == 0.5);
    CHECK(stability_ratio(5.0, INFINITY) == 0.0);  // unconditionally stable
    CHECK(std::isinf(stability_ratio(1e-3, 0.0)));  // no step is stable (explicit Euler, undamped)
    CHECK(stability_level(0.8) == StabilityLevel::ok);
    CHECK(stability_level(0.81) == StabilityLevel::warning);
    CHECK(stability_level(1.0) == StabilityLevel::warning);
    CHECK(stability_level(1.01) == StabilityLevel::unstable);
    CHECK(std::string(stability_level_name(stability_level(INFINITY))) == "unstable");
    CHECK(std::string(stability_level_name(StabilityLevel::ok)) == "ok");
}

TEST_CASE("spring strain (L - L0) / L0 and mechanical energy: one function each") {
    // one spring of rest length 1 stretched to 1.01, k = 100: strain 0.01, energy k x^2 / 2 = 5e-3 J
    SceneSpec s = test::spring_mass(100, 2, 0.01, 1e-3);
    s.particles[1].v = {0, 3, 0};
    const Model m = compile(s);
    const State st = initial_state(s, m);
    CHECK(spring_strain(m, st.x.data(), 0) == doctest::Approx(0.01).epsilon(1e-12));
    const Diagnostics d = compute_diagnostics(m, st);
    CHECK(d.max_strain == std::fabs(spring_strain(m, st.x.data(), 0)));
    // E = m v^2 / 2 + k x^2 / 2 (no gravity) = 9 + 5e-3 J
    double scale = 0;
    const double e = mechanical_energy(m, st.x.data(), st.v.data(), &scale);
    CHECK(e == doctest::Approx(9.005).epsilon(1e-12));
    CHECK(mechanical_energy(m, st) == e);  // the State overload is the same function
    CHECK(e == doctest::Approx(d.total - d.dissipated).epsilon(1e-15));
    CHECK(scale == doctest::Approx(9.005).epsilon(1e-12));  // all terms positive here
}
