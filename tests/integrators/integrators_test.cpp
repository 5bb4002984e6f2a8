// The adaptive and implicit integrators on the single spring: registration, observed order, statistics.
#include <cmath>
#include <doctest/doctest.h>

#include "support/accuracy.hpp"
#include "forces/forces.hpp"
#include "hooke/generators.hpp"
#include "hooke/integrator.hpp"

using namespace hooke;

namespace {
// A mass m on a spring k pinned at the origin, displaced by A along x: x(t) = L0 + A cos(omega t).
struct Spring {
    Model model;
    State state;
    double omega, L0 = 1, A = 0.1;
};
Spring single_spring(double k = 100, double m = 1, double c = 0) {
    SceneSpec spec;
    spec.gravity = {0, 0, 0};
    spec.particles = {ParticleSpec{"anchor", {0, 0, 0}, {}, 1, true}, ParticleSpec{"m", {1.1, 0, 0}, {}, m, false}};
    spec.springs = {SpringSpec{0, 1, k, c, 1.0, {}}};
    auto cc = hooke::test::compiled(spec);
    return {cc.model, cc.state, std::sqrt(k / m)};
}
// |x(T) - exact| after integrating to T with fixed step h (or tolerance for adaptive ones).
double spring_error(const std::string& name, double h, double T, IntegratorSpec spec = {}, StepStats* total = nullptr) {
    Spring s = single_spring();
    auto integ = make_integrator(name, spec);
    Workspace ws;
    StepStats sum;
    while (s.state.t < T - 1e-12) {
        const StepStats st = advance(s.model, s.state, ws, *integ, std::min(h, T - s.state.t));
        sum.force_evals += st.force_evals;
        sum.accepted += st.accepted;
        sum.rejected += st.rejected;
        sum.solver_iterations += st.solver_iterations;
    }
    if (total) *total = sum;
    const long im = s.model.index_of("m");
    const double exact = s.L0 + s.A * std::cos(s.omega * s.state.t);
    return std::fabs(s.state.x[3 * im] - exact);
}
}  // namespace

TEST_CASE("the new integrators are registered by name") {
    for (const char* n : {"rk45", "dop853", "implicit_euler", "implicit_midpoint"}) {
        CAPTURE(n);
        CHECK(is_integrator(n));
        CHECK(make_integrator(n)->name() == n);
    }
    CHECK(make_integrator("rk45")->adaptive());
    CHECK_FALSE(make_integrator("implicit_euler")->adaptive());
    IntegratorSpec bad;
    bad.options["rtol"] = -1;
    CHECK_THROWS_WITH_AS(make_integrator("rk45", bad), doctest::Contains("rtol"), std::invalid_argument);
    IntegratorSpec unknown;
    unknown.options["tolerance"] = 1e-3;
    CHECK_THROWS_WITH_AS(make_integrator("implicit_euler", unknown), doctest::Contains("unknown option 'tolerance'"),
                         std::invalid_argument);
    IntegratorSpec bad_guard;
    bad_guard.options["energy_tol"] = 0;
    CHECK_THROWS_WITH_AS(make_integrator("implicit_midpoint", bad_guard), doctest::Contains("option 'energy_tol' must be > 0"),
                         std::invalid_argument);
}

TEST_CASE("observed order on the single spring: implicit Euler 1, implicit midpoint 2") {
    for (auto np : {std::pair{"implicit_euler", 1.0}, std::pair{"implicit_midpoint", 2.0}}) {
        const char* name = np.first;  // named: CAPTURE's lambda captures it
        const double p = np.second;
        CAPTURE(name);
        const double e1 = spring_error(name, 2e-3, 1.0), e2 = spring_error(name, 1e-3, 1.0);
        CHECK(std::log2(e1 / e2) == doctest::Approx(p).epsilon(0.25));
    }
}

TEST_CASE("observed order by tolerance on the single spring: rk45 5, dop853 8") {
    for (auto np : {std::pair{"rk45", 5.0}, std::pair{"dop853", 8.0}}) {
        const char* name = np.first;  // named: CAPTURE's lambda captures it
        const double p = np.second;
        CAPTURE(name);
        IntegratorSpec loose, tight;
        loose.options["rtol"] = loose.options["atol"] = 1e-5;
        tight.options["rtol"] = tight.options["atol"] = 1e-9;
        StepStats a, b;
        const double ea = spring_error(name, 1.0, 4.0, loose, &a);
        const double eb = spring_error(name, 1.0, 4.0, tight, &b);
        CHECK(eb < ea);
        CHECK(ea < 1e-3);
        // steps ~ tol^(-1/p): four decades of tolerance cost 10^(4/p) more steps
        CHECK(4.0 / std::log10(double(b.accepted) / double(a.accepted)) == doctest::Approx(p).epsilon(0.3));
    }
}

TEST_CASE("adaptive steps are never longer than the requested h and report their evaluations") {
    Spring s = single_spring();
    auto integ = make_integrator("rk45");
    Workspace ws;
    const StepStats first = advance(s.model, s.state, ws, *integ, 0.05);
    CHECK(first.h <= 0.05);
    CHECK(first.force_evals >= 6);
    const StepStats second = advance(s.model, s.state, ws, *integ, 0.05);
    CHECK(second.force_evals == 6 * (1 + second.rejected));  // FSAL: 6 new evaluations per trial
    CHECK(second.error_estimate <= 1.0);
}

TEST_CASE("pinned particles never move and implicit solvers report iterations") {
    for (const char* n : {"rk45", "dop853", "implicit_euler", "implicit_midpoint"}) {
        CAPTURE(n);
        auto c = hooke::test::compiled(make_cube({}));
        auto integ = make_integrator(n);
        Workspace ws;
        const std::vector<double> pinned(c.state.x.begin() + long(3 * c.model.n_free), c.state.x.end());
        StepStats sum;
        for (int i = 0; i < 20; ++i) sum.solver_iterations += advance(c.model, c.state, ws, *integ, 5e-4).solver_iterations;
        CHECK(std::equal(pinned.begin(), pinned.end(), c.state.x.begin() + long(3 * c.model.n_free)));
        if (std::string(n).starts_with("implicit")) CHECK(sum.solver_iterations >= 20);
        // dissipated work is accumulated (the cube has dampers c = 10)
        CHECK(c.state.dissipated > 0);
    }
}

namespace {
// Damped single spring, released at rest from L0 + A: x = L0 + A e^{-gamma t} (cos w_d t + gamma/w_d sin w_d t),
// gamma = c / (2m), w_d = sqrt(omega^2 - gamma^2).
double damped_spring_error(const std::string& name, double h, double T, double c) {
    Spring s = single_spring(100, 1, c);
    auto integ = make_integrator(name);
    Workspace ws;
    const long steps = std::lround(T / h);
    for (long i = 0; i < steps; ++i) advance(s.model, s.state, ws, *integ, h);
    const double gamma = c / 2, wd = std::sqrt(s.omega * s.omega - gamma * gamma), t = s.state.t;
    const double exact = s.L0 + s.A * std::exp(-gamma * t) * (std::cos(wd * t) + gamma / wd * std::sin(wd * t));
    return std::fabs(s.state.x[3 * s.model.index_of("m")] - exact);
}
}  // namespace

TEST_CASE("velocity Verlet is second order with dampers (end force at the predicted end velocity)") {
    // c = 2 kg/s: zeta = 0.1. With the half-step velocity in the end force the fit was 1.0 here.
    for (double c : {0.0, 2.0}) {
        CAPTURE(c);
        const double e1 = damped_spring_error("verlet", 4e-3, 1.0, c), e2 = damped_spring_error("verlet", 2e-3, 1.0, c);
        CHECK(std::log2(e1 / e2) == doctest::Approx(2).epsilon(0.1));
    }
}

TEST_CASE("velocity Verlet without velocity-dependent forces: bit-identical to the textbook loop, one evaluation per step") {
    CubeParams p;
    p.c = 0;
    auto c = hooke::test::compiled(make_cube(p));
    auto integ = make_integrator("verlet");
    Workspace ws;
    State s = c.state;
    std::vector<double> x = c.state.x, v = c.state.v, a(x.size());
    const double h = 5e-4;
    const std::size_t e = 3 * c.model.n_free;
    eval_accel(c.model, x.data(), v.data(), h, a.data());
    int evals = 0;
    for (int i = 0; i < 200; ++i) {
        evals += advance(c.model, s, ws, *integ, h).force_evals;
        for (std::size_t k = 0; k < e; ++k) {
            v[k] += 0.5 * h * a[k];
            x[k] += h * v[k];
        }
        eval_accel(c.model, x.data(), v.data(), h, a.data());
        for (std::size_t k = 0; k < e; ++k) v[k] += 0.5 * h * a[k];
    }
    CHECK(s.x == x);
    CHECK(s.v == v);
    CHECK(evals == 201);  // one per step, plus the first step's start force
}
