// The accuracy dial with measure "observable" (hooke/auto_select.hpp): the pilots compare the
// scene's observable (a period, a top's nutation period and precession rate) with the DOP853
// reference's as a relative error. The choice is checked here against the reference by the
// lesson analysis (core/diagnostics/observables.cpp over the lesson's own duration), not against
// the dial's own pilot.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "hooke/auto_select.hpp"
#include "hooke/observables.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {
AutoOptions observable_options(double target) {
    AutoOptions o;
    o.measure = "observable";
    o.target = target;
    return o;
}

/// The lesson analysis of `spec` run with `integ` over `duration`: observable `key`.
double analysed(SceneSpec spec, const IntegratorSpec& integ, const std::string& kind, double duration, const char* key) {
    spec.integrator = integ;
    const LessonReport r = analyze_lesson(spec, kind, duration);
    REQUIRE(r.status == "ok");
    const Observable* o = r.find(key);
    REQUIRE(o != nullptr);
    return o->value;
}

IntegratorSpec reference_spec(const SceneSpec& spec) {
    IntegratorSpec r;
    r.name = "dop853";
    r.dt = spec.integrator.dt;
    r.options = {{"rtol", 1e-12}, {"atol", 1e-12}};
    return r;
}
}  // namespace

TEST_CASE("observable measure: the reference's period of a mass on a spring is 2 pi sqrt(m/k)") {
    // k = 100 N/m, m = 1 kg: T = 2 pi / 10 s. The readout counts 3 whole cycles of the centre of mass.
    const SceneSpec spec = test::spring_mass(100, 1, 0.1, 1e-3);
    AutoOptions o = observable_options(1e-6);
    o.candidates = {"verlet", "rk4"};
    const AutoChoice c = choose_integrator(spec, o);
    MESSAGE(c.summary());
    REQUIRE(c.observables == std::vector<std::string>{"period"});
    REQUIRE(c.reference_values.size() == 1);
    const double T = 2 * std::numbers::pi / 10;
    CHECK(std::fabs(c.reference_values[0] - T) / T < 1e-9);
    // The horizon rule. Released from rest at its turning point, the coordinate's first counted
    // upward crossing comes after it turned at a minimum (T/2) and a maximum (T): at 1.75 T; the
    // third whole cycle ends at 4.75 T, read at the end of the reference's step that passes it (DOP853
    // takes steps of a few hundredths of a second here), and the pilots run to 1.1 times that.
    CHECK(c.horizon >= 1.1 * 4.75 * T);
    CHECK(c.horizon <= 1.1 * (4.75 * T + T / 20));
    REQUIRE(c.met);
    CHECK(c.predicted_error <= 1e-6);
    // Verlet's period error is (h omega)^2 / 24 (PHYSICS.md): the chosen step keeps it below the target
    const double w = 10;
    if (c.spec.name == "verlet") CHECK(std::pow(c.spec.dt * w, 2) / 24 <= 1e-6 * 1.5);
}

TEST_CASE("observable measure on lesson 01: the cube pendulum's period within the target against the reference") {
    const SceneSpec spec = test::lesson_scene("01-cube-pendulum");
    const double target = 1e-4;  // the lesson's period tolerance (lesson.json)
    const AutoChoice c = choose_integrator(spec, observable_options(target));
    MESSAGE(c.summary());
    REQUIRE(c.met);
    CHECK(c.measure == "observable");
    CHECK(c.observables == std::vector<std::string>{"period"});
    CHECK(c.predicted_error <= target);
    // the lesson's own analysis over its duration (6 s), the choice against DOP853
    const double ref = analysed(spec, reference_spec(spec), "pendulum", 6, "period");
    const double got = analysed(spec, c.spec, "pendulum", 6, "period");
    MESSAGE("period: reference " << ref << " s, " << c.spec.name << " " << got << " s");
    CHECK(std::fabs(got - ref) / ref <= target);
}

TEST_CASE("observable measure on lesson 02: the top's nutation period and precession rate against the reference") {
    const SceneSpec spec = test::lesson_scene("02-top");
    const double target = 1e-4;  // the lesson's precession tolerance (lesson.json; nutation: 5e-4)
    const AutoChoice c = choose_integrator(spec, observable_options(target));
    MESSAGE(c.summary());
    REQUIRE(c.met);
    CHECK(c.observables == std::vector<std::string>{"nutation_period", "precession_rate"});
    CHECK(c.predicted_error <= target);
    const IntegratorSpec rs = reference_spec(spec);
    for (const char* key : {"nutation_period", "mean_precession"}) {
        const double ref = analysed(spec, rs, "top", 4, key);
        const double got = analysed(spec, c.spec, "top", 4, key);
        MESSAGE(std::string(key) << ": reference " << ref << ", " << c.spec.name << " " << got);
        CHECK(std::fabs(got - ref) / std::fabs(ref) <= target);
    }
}

TEST_CASE("observable measure: a target no candidate meets is reported as not met") {
    const SceneSpec spec = test::lesson_scene("01-cube-pendulum");
    AutoOptions o = observable_options(1e-14);  // below what the readout's crossing times resolve
    o.candidates = {"rk4", "rattle"};
    const AutoChoice c = choose_integrator(spec, o);
    MESSAGE(c.summary());
    CHECK_FALSE(c.met);
    CHECK(c.predicted_error > 1e-14);
    CHECK(c.summary().find("not met") != std::string::npos);
}

TEST_CASE("observable measure: bad options are refused with their pointer") {
    auto scene_text = [](const std::string& options) {
        std::string t = test::lesson_file("01-cube-pendulum", "scene.json");
        nlohmann::json j = nlohmann::json::parse(t);
        j["integrator"]["name"] = "auto";
        j["integrator"]["options"] = nlohmann::json::parse(options);
        return j.dump();
    };
    auto refused = [&](const std::string& options, const std::string& pointer, const std::string& words) {
        CAPTURE(options);
        try {
            Simulation bad = Simulation::from_json_text(scene_text(options));
            FAIL("accepted");
        } catch (const SceneError& e) {
            REQUIRE(!e.issues().empty());
            CHECK(e.issues()[0].pointer == pointer);
            CHECK(e.issues()[0].message.find(words) != std::string::npos);
        }
    };
    refused(R"({"target": 1e-4, "measure": "speed"})", "/integrator/options/measure", "must be \"position\"");
    refused(R"({"target": 1e-4, "measure": 3})", "/integrator/options/measure", "must be \"position\"");
    refused(R"({"target": 1e-4, "measure": "observable", "horizon": 1})", "/integrator/options/measure",
            "'horizon' does not go with measure \"observable\"");
    refused(R"({"target": 1e-4, "measure": "observable", "cycles": 0})", "/integrator/options/cycles",
            "'cycles' must be a whole number in [1, 20]");
    refused(R"({"target": 1e-4, "cycles": 3})", "/integrator/options/cycles", "goes with measure \"observable\" only");
    // a named integrator has no measure
    {
        nlohmann::json j = nlohmann::json::parse(test::lesson_file("01-cube-pendulum", "scene.json"));
        j["integrator"]["options"] = {{"measure", "observable"}};
        try {
            (void)parse_scene(j.dump());
            FAIL("accepted");
        } catch (const SceneError& e) {
            CHECK(e.issues()[0].pointer == "/integrator/options/measure");
            CHECK(e.issues()[0].message.find("only the integrator \"auto\"") != std::string::npos);
        }
    }
    // a scene whose observable never turns (a mass at rest on its spring): no cycle to count
    SceneSpec still = test::spring_mass(100, 1, 0, 1e-3);
    still.integrator.name = "auto";
    still.integrator.options = {{"target", 1e-4}};
    still.integrator.text_options = {{"measure", "observable"}};
    try {
        Simulation bad(still);
        FAIL("accepted");
    } catch (const SceneError& e) {
        CHECK(e.issues()[0].pointer == "/integrator/options/measure");
        CHECK(e.issues()[0].message.find("counted 0 whole cycles of the period") != std::string::npos);
    }
    // the measure survives a write and a parse of the scene
    SceneSpec spec = test::lesson_scene("01-cube-pendulum");
    spec.integrator.name = "auto";
    spec.integrator.options = {{"target", 1e-4}};
    spec.integrator.text_options = {{"measure", "observable"}};
    const SceneSpec back = parse_scene(scene_to_json(spec).dump());
    CHECK(back.integrator.text_options == spec.integrator.text_options);
}
