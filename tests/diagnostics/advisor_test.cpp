// The stability advisor against measured thresholds, and the monitor on the stability lesson.
#include <doctest/doctest.h>

#include <cmath>

#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

/// True when a 1 s run at step h blows up (non-finite, or E + W above E0: the monitor's test).
bool blows_up(SceneSpec spec, const std::string& integrator, double h) {
    spec.integrator.name = integrator;
    spec.integrator.dt = h;
    Simulation sim(spec);
    sim.run_until(1.0);
    return sim.status() == RunStatus::unstable;
}

/// Bisection for the smallest unstable step in [lo, hi] (stable at lo, unstable at hi).
double measured_threshold(const SceneSpec& spec, const std::string& integrator, double lo, double hi) {
    REQUIRE_FALSE(blows_up(spec, integrator, lo));
    REQUIRE(blows_up(spec, integrator, hi));
    for (int i = 0; i < 14; ++i) {
        const double mid = std::sqrt(lo * hi);
        (blows_up(spec, integrator, mid) ? hi : lo) = mid;
    }
    return std::sqrt(lo * hi);
}

void check_advisor(const SceneSpec& spec, const char* integrator) {
    Simulation sim(spec);
    const double predicted = sim.advisor().find(integrator)->stable_dt;
    const double measured = measured_threshold(spec, integrator, 0.5 * predicted, 2.0 * predicted);
    CAPTURE(integrator);
    CAPTURE(predicted);
    CAPTURE(measured);
    CHECK(std::fabs(predicted - measured) / measured < 0.10);
}

}  // namespace

TEST_CASE("omega_max of the presets matches PHYSICS.md section 3") {
    CHECK(Simulation(make_cube(CubeParams{})).advisor().omega_max == doctest::Approx(2444).epsilon(1e-3));
    CHECK(Simulation(make_top(TopParams{})).advisor().omega_max == doctest::Approx(9464).epsilon(1e-3));
    CubeParams stiff;
    stiff.k = 1e6;
    const StabilityReport stiff_report = Simulation(make_cube(stiff)).advisor();
    const auto* rk4 = stiff_report.find("rk4");
    CHECK(rk4->stable_dt < 3.9e-4);  // PHYSICS.md: at k = 1e6 RK4 needs h < 3.75e-4
    CHECK(rk4->stable_dt > 3.6e-4);
}

TEST_CASE("advisor: predicted stable dt within 10 % of the measured threshold (cube)") {
    check_advisor(make_cube(CubeParams{}), "rk4");
    check_advisor(make_cube(CubeParams{}), "verlet");
}

TEST_CASE("advisor: predicted stable dt within 10 % of the measured threshold (top)") {
    check_advisor(make_top(TopParams{}), "rk4");
    check_advisor(make_top(TopParams{}), "verlet");
}

TEST_CASE("the stability lesson blows up, is caught at the last good state and explained; no NaN") {
    Simulation sim(test::lesson_scene("08-stability"));
    CHECK(sim.dt() == 5e-4);
    sim.run_until(0.1);
    REQUIRE(sim.status() == RunStatus::unstable);
    const BlowUp& b = *sim.blowup();
    CHECK(b.t_detected < 0.01);  // PHYSICS.md: blows up within 0.01 s
    CHECK(b.t_good <= b.t_detected);
    CHECK(sim.state().t == b.t_good);
    // omega_step = omega_max + the 100 rad/s spin (advisor: a mode in the rotating body is seen at omega + spin)
    CHECK(b.stable_dt == doctest::Approx(2.83 / (9464 + 100)).epsilon(0.002));
    CHECK(b.message.find("unstable at t = ") == 0);
    CHECK(b.message.find("exceeds RK4's limit 2.83; stable for dt <= 2.96e-04") != std::string::npos);
    for (double x : sim.state().x) REQUIRE(std::isfinite(x));
    for (double v : sim.state().v) REQUIRE(std::isfinite(v));
    const Diagnostics d = sim.diagnostics();
    CHECK(std::isfinite(d.total));
    CHECK(std::isfinite(d.kinetic));
    // A stopped run does not step again until the user acts ...
    const double t = sim.state().t;
    CHECK(sim.step(10) == RunStatus::unstable);
    CHECK(sim.state().t == t);
    // ... and with the advised step it runs on.
    sim.set_dt(0.9 * b.stable_dt);
    CHECK(sim.status() == RunStatus::ok);
    sim.run_until(0.2);
    CHECK(sim.status() == RunStatus::ok);
}

TEST_CASE("an integrator that cannot take a step stops the run with its reason instead of throwing") {
    CubeParams p;
    p.k = 1e9;
    SceneSpec spec = make_cube(p);
    spec.integrator = {"rk45", 1e-3, {{"rtol", 1e-10}, {"atol", 1e-12}, {"min_step", 1e-4}}, {}};
    Simulation sim(spec);
    const std::uint64_t h0 = sim.hash();
    CHECK(sim.step(10) == RunStatus::unstable);
    REQUIRE(sim.blowup());
    CHECK(sim.blowup()->message.find("step failed at t = 0: step size underflow at t = 0") == 0);
    CHECK(sim.hash() == h0);  // still the last good state
}

TEST_CASE("advisor: omega_max of a compressed spring is its axial mode, not the buckling mode") {
    // Two free 1 kg particles on a 1 m spring of rest length 4 m (k = 100 N/m, no gravity). In the
    // relative coordinate M^-1/2 K M^-1/2 has the axial eigenvalue 2k/m = 200 and, from the
    // geometric stiffness k (1 - L0/L) = -3k, the transverse pair 2k (1 - L0/L)/m = -600 (the
    // largest in magnitude). omega_max is the largest eigenfrequency, sqrt(200) rad/s.
    SceneSpec spec;
    spec.gravity = {0, 0, 0};
    spec.particles = {ParticleSpec{"a", {0, 0, 0}, {0, 0, 0}, 1.0, false},
                      ParticleSpec{"b", {1, 0, 0}, {0, 0, 0}, 1.0, false}};
    SpringSpec s;
    s.a = 0;
    s.b = 1;
    s.k = 100;
    s.rest = 4.0;
    spec.springs = {s};
    const StabilityReport r = Simulation(spec).advisor();
    CHECK(r.omega_max == doctest::Approx(std::sqrt(200.0)).epsilon(1e-6));
    CHECK(r.max_strain == doctest::Approx(0.75));
}
