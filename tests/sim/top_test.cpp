// The spinning top against the exact symmetric-top solution (PHYSICS.md section 6).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "hooke/observables.hpp"
#include "hooke/theory.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {
constexpr double kDeg = std::numbers::pi / 180;
}  // namespace

TEST_CASE("theory: the exact symmetric top reproduces the PHYSICS.md table") {
    // M = 1, r = 0.5, h = 1: I1 = M r^2/4 + 3 M h^2/4, I3 = M r^2 / 2, M g l = 3/4 M g h.
    const double I1 = 0.25 * 0.25 + 0.75, I3 = 0.5 * 0.25, mgl = 0.75 * 9.81;
    CHECK(I1 == doctest::Approx(0.8125));
    const auto m100 = theory::symmetric_top(I1, I3, mgl, 30 * kDeg, 100, 0);
    CHECK(m100.nutation_period == doctest::Approx(0.437860).epsilon(2e-6));
    CHECK(m100.mean_precession == doctest::Approx(0.608948).epsilon(2e-6));
    CHECK(m100.theta_min / kDeg == doctest::Approx(30).epsilon(1e-12));
    CHECK(m100.theta_max / kDeg == doctest::Approx(32.433).epsilon(2e-5));
    const auto m50 = theory::symmetric_top(I1, I3, mgl, 30 * kDeg, 50, 0);
    CHECK(m50.nutation_period == doctest::Approx(1.113939).epsilon(2e-6));
    CHECK(m50.mean_precession == doctest::Approx(1.348011).epsilon(2e-6));
    CHECK(m50.theta_max / kDeg == doctest::Approx(44.148).epsilon(2e-5));
    const auto m20 = theory::symmetric_top(I1, I3, mgl, 30 * kDeg, 20, 0);
    CHECK(m20.nutation_period == doctest::Approx(1.886203).epsilon(2e-6));
    CHECK(m20.mean_precession == doctest::Approx(1.971700).epsilon(2e-6));
    CHECK(m20.theta_max / kDeg == doctest::Approx(121.549).epsilon(2e-5));
}

TEST_CASE("flexible top, omega = 100, delta = 30 deg, k = 1e6, RK4 dt = 2.5e-4, 4 s") {
    TopParams p;  // the lesson's parameters are the defaults
    const LessonReport r = analyze_lesson(make_top(p), "top", 4.0);
    REQUIRE(r.status == "ok");
    const Observable* nut = r.find("nutation_period");
    const Observable* prec = r.find("mean_precession");
    const Observable* tilt = r.find("max_tilt");
    // The theory column is the exact solution for this particle set; it equals the table.
    CHECK(nut->theory == doctest::Approx(0.437860).epsilon(1e-5));
    CHECK(std::fabs(nut->value - 0.437860) / 0.437860 < 5e-4);
    CHECK(std::fabs(prec->value - 0.608948) / 0.608948 < 2e-4);
    CHECK(std::fabs(tilt->value - 32.433) < 0.01);
    CHECK(r.find("lz_drift_rel")->value < 1e-5);
}

TEST_CASE("elongated top with reversed initial precession follows the exact solution too") {
    const LessonReport r = analyze_lesson(test::lesson_scene("03-elongated-top"), "top", 6.0);
    REQUIRE(r.status == "ok");
    CHECK(r.find("nutation_period")->error() < 5e-4);
    CHECK(r.find("mean_precession")->error() < 2e-4);
    CHECK(std::fabs(r.find("max_tilt")->value - r.find("max_tilt")->theory) < 0.01);
    // started against its own precession, on average it still precesses forwards
    CHECK(r.find("mean_precession")->value > 0);
}

TEST_CASE("unbalanced top: E + W and L_z are still conserved") {
    TopParams p;
    p.unbalance = 2;
    Simulation sim(make_top(p));
    const Diagnostics d0 = sim.diagnostics();
    sim.run_until(2.0);
    const Diagnostics d = sim.diagnostics();
    REQUIRE(sim.status() == RunStatus::ok);
    const double spin_L = 0.125 * 100;  // I3 omega scale
    CHECK(std::fabs(d.angular_momentum[2] - d0.angular_momentum[2]) < 1e-5 * spin_L);
    // RK4 dissipates a little of the stiff vibration energy near its limit; bounded by 1e-3 of E.
    CHECK(std::fabs(d.total - d0.total) < 1e-3 * d0.kinetic);
}
