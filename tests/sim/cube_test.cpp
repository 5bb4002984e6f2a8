// Cube pendulum against rigid-body theory (PHYSICS.md section 6).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "hooke/observables.hpp"
#include "hooke/theory.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {
SceneSpec cube(double k, double dt) {
    CubeParams p;
    p.k = k;
    p.dt = dt;
    return make_cube(p);
}
}  // namespace

TEST_CASE("theory: cube inertia and the rigid periods of the PHYSICS.md table") {
    // I about the vertex = M b^2 [[1, -1/4, -1/4], ...]; pivot axis through p0 perpendicular to the
    // diagonal plane: I_p = I_c + M d^2 = 5/4 M b^2 with d = b sqrt(3) / 2.
    Simulation sim(cube(1e5, 5e-4));
    const theory::RigidParams rp = theory::rigid_params(sim.model(), sim.state());
    CHECK(rp.inertia_pivot[0] == doctest::Approx(1.0).epsilon(1e-14));
    CHECK(rp.inertia_pivot[1] == doctest::Approx(-0.25).epsilon(1e-14));
    const Mat3 Ic = sim.diagnostics().inertia;  // isotropic: M b^2 / 2
    CHECK(Ic[0] == doctest::Approx(0.5).epsilon(1e-14));
    CHECK(Ic[4] == doctest::Approx(0.5).epsilon(1e-14));
    CHECK(std::fabs(Ic[1]) < 1e-15);
    const double g = 9.81, d = std::sqrt(3.0) / 2, Ip = 1.25;
    CHECK(theory::pendulum_period(Ip, g * d, 1e-9) == doctest::Approx(2.410100).epsilon(5e-7));
    CHECK(theory::pendulum_period(Ip, g * d, 5 * std::numbers::pi / 180) == doctest::Approx(2.411248).epsilon(5e-7));
    CHECK(theory::pendulum_period(Ip, g * d, 20 * std::numbers::pi / 180) == doctest::Approx(2.428583).epsilon(5e-7));
    CHECK(theory::pendulum_period(Ip, g * d, std::acos(1 / std::sqrt(3.0))) == doctest::Approx(2.555220).epsilon(5e-7));
}

TEST_CASE("cube pendulum, k = 1e5, dt = 5e-4: period within 5e-5 of the rigid 2.555220 s") {
    const LessonReport r = analyze_lesson(cube(1e5, 5e-4), "pendulum", 6.0);
    REQUIRE(r.status == "ok");
    const Observable* T = r.find("period");
    REQUIRE(T != nullptr);
    CHECK(T->theory == doctest::Approx(2.555220).epsilon(5e-7));
    CHECK(std::fabs(T->value - 2.555220) / 2.555220 < 5e-5);
    // Vertical angular momentum about the pivot is conserved by the equations (central forces).
    CHECK(r.find("lz_drift")->value < 1e-10);
}

TEST_CASE("cube pendulum, k = 1e4: the period error is 0.5x .. 2x of the predicted 1.3e-4 (model error ~ 1/k)") {
    const LessonReport r = analyze_lesson(cube(1e4, 5e-4), "pendulum", 6.0);
    const double err = (r.find("period")->value - 2.555220) / 2.555220;
    CHECK(err > 0.5 * 1.3e-4);
    CHECK(err < 2.0 * 1.3e-4);
}

TEST_CASE("cube pendulum: |E + W - E0| < 2e-5 J over one period (RK4, k = 1e5, dt = 5e-4)") {
    Simulation sim(cube(1e5, 5e-4));
    const double e0 = sim.diagnostics().total;
    double worst = 0;
    while (sim.state().t < 2.555220) {
        sim.step(1);
        worst = std::max(worst, std::fabs(sim.diagnostics().total - e0));
    }
    CHECK(sim.status() == RunStatus::ok);
    CHECK(worst < 2e-5);
    // and the dampers really did dissipate something (W is accounted, not zero)
    CHECK(sim.diagnostics().dissipated > 0);
}
