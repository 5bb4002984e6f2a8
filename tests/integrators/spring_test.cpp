// Analytic checks on a single spring-mass (ARCHITECTURE tests 2): convergence order of each
// integrator and its measured stability threshold against theory (PHYSICS.md sections 3 and 4).
#include <doctest/doctest.h>

#include <cmath>

#include "hooke/diagnostics.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

constexpr double kK = 100, kM = 1, kX0 = 0.1;  // omega = 10 rad/s
const double kOmega = std::sqrt(kK / kM);

/// Largest |x(t) - exact| over [0, 1 s] with step h (h divides 1 s): the global error.
/// The bare integrator (advance()) is used: explicit Euler's steady energy growth is an integration
/// error to measure here, not a blow-up for the monitor to stop.
double error_at_T(const std::string& integrator, double h) {
    const SceneSpec spec = test::spring_mass(kK, kM, kX0, h, integrator);
    const Model model = compile(spec);
    State s = initial_state(spec, model);
    Workspace ws;
    auto integ = make_integrator(integrator);
    const auto n = static_cast<std::size_t>(std::llround(1.0 / h));
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
        advance(model, s, ws, *integ, h);
        worst = std::max(worst, std::fabs(s.x[0] - (1 + kX0 * std::cos(kOmega * s.t))));  // free particle first
    }
    return worst;
}

double observed_order(const std::string& integrator, double h) {
    return std::log2(error_at_T(integrator, h) / error_at_T(integrator, h / 2));
}

/// Largest amplitude |x - 1| over `steps` steps of h (the monitor is bypassed: advance() directly).
double max_amplitude(const std::string& integrator, double h, int steps) {
    const SceneSpec spec = test::spring_mass(kK, kM, kX0, h, integrator);
    const Model model = compile(spec);
    State s = initial_state(spec, model);
    Workspace ws;
    auto integ = make_integrator(integrator);
    double amp = 0;
    for (int i = 0; i < steps; ++i) {
        advance(model, s, ws, *integ, h);
        const double a = std::fabs(s.x[0] - 1);  // the free particle is first in model order
        if (!std::isfinite(a)) return INFINITY;
        amp = std::max(amp, a);
    }
    return amp;
}

/// Bisection on h for the first h at which the amplitude grows tenfold within 2000 steps.
double measured_threshold(const std::string& integrator) {
    double lo = 0.5 / kOmega, hi = 4.0 / kOmega;
    for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (max_amplitude(integrator, mid, 2000) > 10 * kX0 ? hi : lo) = mid;
    }
    return lo * kOmega;
}

}  // namespace

TEST_CASE("observed convergence order on the spring-mass") {
    // Halving h divides the error by 2^p. Step sizes keep h omega small and errors above round-off.
    CHECK(observed_order("rk4", 0.01) == doctest::Approx(4).epsilon(0.5 / 4));
    CHECK(observed_order("verlet", 0.005) == doctest::Approx(2).epsilon(0.5 / 2));
    CHECK(observed_order("symplectic_euler", 0.001) == doctest::Approx(1).epsilon(0.5));
    CHECK(observed_order("explicit_euler", 0.0005) == doctest::Approx(1).epsilon(0.5));
    const double p_rk4 = observed_order("rk4", 0.01);
    CHECK(p_rk4 > 3.5);
    CHECK(p_rk4 < 4.5);
}

TEST_CASE("measured stability threshold h*omega on an undamped spring matches theory within 5 %") {
    const double two_sqrt2 = 2 * std::sqrt(2.0);  // RK4 on the imaginary axis: |R(iy)| = 1 at y = 2 sqrt(2)
    CHECK(measured_threshold("rk4") == doctest::Approx(two_sqrt2).epsilon(0.05));
    CHECK(measured_threshold("verlet") == doctest::Approx(2).epsilon(0.05));
    CHECK(measured_threshold("symplectic_euler") == doctest::Approx(2).epsilon(0.05));
    // The advisor's limits (from each method's amplification matrix) agree with the same theory.
    CHECK(stability_limit("rk4", 0) == doctest::Approx(two_sqrt2).epsilon(1e-6));
    CHECK(stability_limit("verlet", 0) == doctest::Approx(2).epsilon(1e-6));
    CHECK(stability_limit("symplectic_euler", 0) == doctest::Approx(2).epsilon(1e-6));
    CHECK(stability_limit("explicit_euler", 0) == 0);
}

TEST_CASE("explicit Euler grows at every step size on an undamped spring") {
    for (double hw : {0.001, 0.01, 0.1, 0.5, 1.0}) {
        const double h = hw / kOmega;
        const SceneSpec spec = test::spring_mass(kK, kM, kX0, h, "explicit_euler");
        const Model model = compile(spec);
        State s = initial_state(spec, model);
        Workspace ws;
        auto integ = make_integrator("explicit_euler");
        auto energy = [&] { return mechanical_energy(model, s); };
        double e = energy();
        // while the particle stays on its side of the anchor the spring force is exactly linear
        for (int i = 0; i < 200 && std::fabs(s.x[0] - 1) < 0.5; ++i) {
            advance(model, s, ws, *integ, h);
            const double next = energy();
            // E_{n+1} = (1 + h^2 omega^2) E_n exactly for this method.
            CHECK(next == doctest::Approx(e * (1 + hw * hw)).epsilon(1e-9));
            CHECK(next > e);
            e = next;
        }
    }
}

TEST_CASE("damped spring: explicit Euler is stable below h omega = 2 zeta, as the advisor says") {
    const double zeta = 0.05, c = 2 * zeta * std::sqrt(kK * kM);
    const double limit = stability_limit("explicit_euler", zeta);
    CHECK(limit == doctest::Approx(2 * zeta).epsilon(1e-3));
    for (double f : {0.8, 1.2}) {
        const double h = f * limit / kOmega;
        const SceneSpec spec = test::spring_mass(kK, kM, kX0, h, "explicit_euler", c);
        const Model model = compile(spec);
        State s = initial_state(spec, model);
        Workspace ws;
        auto integ = make_integrator("explicit_euler");
        for (int i = 0; i < 20000; ++i) advance(model, s, ws, *integ, h);
        const double amp = std::fabs(s.x[0] - 1) + std::fabs(s.v[0]) / kOmega;
        if (f < 1) CHECK(amp < kX0);
        else CHECK(amp > kX0);
    }
}

TEST_CASE("dissipated work W balances the dashpot: E + W stays at E0") {
    const SceneSpec spec = test::spring_mass(kK, kM, kX0, 1e-3, "rk4", 0.5);
    Simulation sim(spec);
    const double e0 = sim.diagnostics().total;
    sim.step(3000);
    const Diagnostics d = sim.diagnostics();
    CHECK(d.dissipated > 0.1 * e0);  // a good part of the energy went into the damper
    CHECK(std::fabs(d.total - e0) < 1e-9 * e0);
}
