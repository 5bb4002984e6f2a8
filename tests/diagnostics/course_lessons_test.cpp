// The course lessons' closed forms (core/diagnostics/theory.cpp) against independent values, and
// their analyses (core/diagnostics/observables.cpp) on the generator presets against the closed
// forms, including the cases the lessons' own scenes do not run (sticking on the incline, other
// damping ratios, the chain's highest mode).
#include <doctest/doctest.h>

#include <cmath>

#include "hooke/generators.hpp"
#include "hooke/observables.hpp"
#include "hooke/theory.hpp"

using namespace hooke;

namespace {
constexpr double kPi = 3.14159265358979323846;

double value(const LessonReport& r, const char* key) {
    const Observable* o = r.find(key);
    REQUIRE_MESSAGE(o, "no observable " << key);
    return o->value;
}
double rel_error(const LessonReport& r, const char* key) {
    const Observable* o = r.find(key);
    REQUIRE_MESSAGE(o, "no observable " << key);
    REQUIRE(std::isfinite(o->theory));
    return o->error();
}
}  // namespace

TEST_CASE("closed forms: damped oscillator") {
    // Undamped: the period is 2 pi / omega0; damping lengthens it by 1 / sqrt(1 - zeta^2).
    CHECK(theory::damped_period(10, 0) == doctest::Approx(2 * kPi / 10).epsilon(1e-15));
    CHECK(theory::damped_period(10, 0.6) == doctest::Approx(2 * kPi / 8).epsilon(1e-14));
    // The release from rest: x(0) = 1 and, by a centred difference, x'(0) = 0 for every regime.
    for (double zeta : {0.0, 0.3, 1.0, 2.0}) {
        CAPTURE(zeta);
        CHECK(theory::damped_release(10, zeta, 0) == doctest::Approx(1).epsilon(1e-15));
        const double h = 1e-6;
        CHECK(std::fabs(theory::damped_release(10, zeta, h) - theory::damped_release(10, zeta, -h)) / (2 * h) < 1e-6);
        // and m x'' + c x' + k x = 0 (m = 1, k = 100) by second differences
        const double t = 0.137, e = 1e-4;
        const double x0 = theory::damped_release(10, zeta, t), xp = theory::damped_release(10, zeta, t + e),
                     xm = theory::damped_release(10, zeta, t - e);
        const double acc = (xp - 2 * x0 + xm) / (e * e), vel = (xp - xm) / (2 * e);
        CHECK(std::fabs(acc + 2 * zeta * 10 * vel + 100 * x0) < 1e-4);
    }
    // Critical: the continuous limit of the two neighbouring regimes.
    CHECK(theory::damped_release(10, 1 + 1e-7, 0.3) == doctest::Approx(theory::damped_release(10, 1, 0.3)).epsilon(1e-6));
    CHECK(theory::damped_release(10, 1 - 1e-7, 0.3) == doctest::Approx(theory::damped_release(10, 1, 0.3)).epsilon(1e-6));
    // Settling to 1 %: (1 + w t) exp(-w t) = 0.01 at w t = 6.6383520679...
    const double ts = theory::damped_settle_time(10, 1, 0.01);
    CHECK((1 + 10 * ts) * std::exp(-10 * ts) == doctest::Approx(0.01).epsilon(1e-12));
    CHECK(10 * ts == doctest::Approx(6.638352067993813).epsilon(1e-9));
    // More damping than critical returns more slowly.
    CHECK(theory::damped_settle_time(10, 2, 0.01) > ts);
    CHECK_THROWS_AS(theory::damped_settle_time(10, 0.5, 0.01), std::invalid_argument);
}

TEST_CASE("closed forms: pendulum, Euler, chain, free body, incline") {
    // K(1/2) = 1.854074677301372 (Abramowitz and Stegun, table 17.1): the 90 degree pendulum.
    CHECK(theory::simple_pendulum_period(1, 9.81, kPi / 2) == doctest::Approx(4 * std::sqrt(1 / 9.81) * 1.854074677301372).epsilon(1e-14));
    // Small amplitude: T = 2 pi sqrt(L/g) (1 + theta0^2 / 16 + ...).
    const double th = 0.01;
    CHECK(theory::simple_pendulum_period(2, 9.81, th) ==
          doctest::Approx(2 * kPi * std::sqrt(2 / 9.81) * (1 + th * th / 16 + 11 * std::pow(th, 4) / 3072)).epsilon(1e-13));
    CHECK(theory::explicit_euler_growth(1e-3, 10) == doctest::Approx(1e-4).epsilon(1e-12));
    CHECK(theory::verlet_max_deviation(1e-3, 10) == doctest::Approx(2.5e-5).epsilon(1e-12));
    CHECK(theory::symplectic_euler_max_deviation(1e-3, 10) == doctest::Approx(0.005 / 0.995).epsilon(1e-12));
    // One mass between two springs: sqrt(2 k / m); N masses: the highest mode stays below 2 sqrt(k/m).
    CHECK(theory::chain_mode_frequency(10, 0.1, 1, 1) == doctest::Approx(std::sqrt(2 * 10 / 0.1)).epsilon(1e-14));
    CHECK(theory::chain_mode_frequency(10, 0.1, 24, 24) < 2 * std::sqrt(10 / 0.1));
    // Moments 1, 2, 3: lambda = omega / sqrt 3; wobbles omega sqrt(2/6) and omega sqrt(2/2).
    CHECK(theory::spin_perturbation_rate(1, 2, 3, 6, 2) == doctest::Approx(6 / std::sqrt(3.0)).epsilon(1e-14));
    CHECK(theory::spin_perturbation_rate(1, 2, 3, 6, 1) == doctest::Approx(6 / std::sqrt(3.0)).epsilon(1e-14));
    CHECK(theory::spin_perturbation_rate(1, 2, 3, 6, 3) == doctest::Approx(6.0).epsilon(1e-14));
    CHECK_THROWS_AS(theory::spin_perturbation_rate(2, 1, 3, 6, 2), std::invalid_argument);
    // At tan(theta) = mu the slope force and the largest friction balance.
    CHECK(std::fabs(theory::incline_acceleration(9.81, std::atan(0.4), 0.4)) < 1e-15);
}
