// Generic ODE solvers (hooke/ode.hpp): accuracy, order by tolerance, rejection, underflow.
#include <cmath>
#include <doctest/doctest.h>

#include "hooke/ode.hpp"

using namespace hooke;

namespace {
// Harmonic oscillator y'' = -w^2 y: exact y = cos(w t), y' = -w sin(w t).
ode::Rhs oscillator(double w) {
    return [w](double, const double* y, double* d) {
        d[0] = y[1];
        d[1] = -w * w * y[0];
    };
}
double oscillator_error(ode::Method m, double tol, double T, ode::Stats* st = nullptr) {
    const double w = 3.0;
    std::vector<double> y = {1.0, 0.0};
    ode::Options o;
    o.rtol = o.atol = tol;
    const ode::Stats s = ode::integrate(m, oscillator(w), 0.0, y, T, o);
    if (st) *st = s;
    return std::hypot(y[0] - std::cos(w * T), (y[1] + w * std::sin(w * T)) / w);
}
}  // namespace

TEST_CASE("dopri5 and dop853 reach the oscillator's exact solution within a few tolerances") {
    for (auto m : {ode::Method::dopri5, ode::Method::dop853}) {
        CAPTURE(ode::method_name(m));
        for (double tol : {1e-6, 1e-9, 1e-12}) {
            CAPTURE(tol);
            const double err = oscillator_error(m, tol, 10.0);
            CHECK(err < 300 * tol);  // global error ~ tol * (number of periods) for these methods
            CHECK(err > 0);
        }
    }
}

TEST_CASE("observed order by tolerance: cost grows like tol^(-1/p)") {
    // For a method of order p, steps ~ tol^(-1/p): a 1e4 drop in tolerance costs 10^(4/p) steps.
    for (auto mp : {std::pair{ode::Method::dopri5, 5.0}, std::pair{ode::Method::dop853, 8.0}}) {
        const ode::Method m = mp.first;  // named: CAPTURE's lambda captures it
        const double p = mp.second;
        CAPTURE(ode::method_name(m));
        ode::Stats a, b;
        oscillator_error(m, 1e-5, 20.0, &a);
        oscillator_error(m, 1e-9, 20.0, &b);
        const double observed = 4.0 / std::log10(double(b.accepted) / double(a.accepted));
        CHECK(observed == doctest::Approx(p).epsilon(0.25));
    }
}

TEST_CASE("dop853 at 1e-12 is far more accurate than dopri5 at the same cost") {
    ode::Stats s5, s8;
    const double e5 = oscillator_error(ode::Method::dopri5, 1e-10, 10.0, &s5);
    const double e8 = oscillator_error(ode::Method::dop853, 1e-12, 10.0, &s8);
    CHECK(e8 < e5);
    CHECK(s8.evals < s5.evals);
}

TEST_CASE("samples are observed exactly at their times and the end time is hit exactly") {
    std::vector<double> y = {1.0, 0.0};
    std::vector<double> samples = {0.0, 0.1, 0.25, 1.0 / 3.0, 2.0};
    std::vector<double> seen;
    ode::Options o;
    o.rtol = o.atol = 1e-12;
    ode::integrate(ode::Method::dop853, oscillator(3.0), 0.0, y, 2.0, o, samples,
                   [&](double t, const std::vector<double>& yy) {
                       seen.push_back(t);
                       CHECK(yy[0] == doctest::Approx(std::cos(3 * t)).epsilon(1e-10));
                   });
    CHECK(seen == samples);
}

TEST_CASE("steps are rejected on a sudden stiff phase, max_step is respected") {
    // y' = -lambda(t) (y - cos t) with lambda jumping from 1 to 1e3 at t = 1.
    auto f = [](double t, const double* y, double* d) {
        const double lam = t < 1 ? 1.0 : 1e3;
        d[0] = -lam * (y[0] - std::cos(t));
    };
    std::vector<double> y = {0.0};
    ode::Options o;
    o.rtol = o.atol = 1e-8;
    o.max_step = 0.05;
    ode::EmbeddedStepper st(ode::Method::dopri5, 1, o);
    double t = 0;
    double hmax = 0;
    while (t < 2) hmax = std::max(hmax, st.step(f, t, y.data(), 2 - t));
    CHECK(hmax <= 0.05);
    CHECK(st.stats().rejected > 0);
    CHECK(y[0] == doctest::Approx(std::cos(2.0)).epsilon(1e-3));
}

TEST_CASE("a singularity stops the solver with a clear underflow error instead of hanging") {
    // y' = y^2, y(0) = 1 blows up at t = 1.
    auto f = [](double, const double* y, double* d) { d[0] = y[0] * y[0]; };
    for (auto m : {ode::Method::dopri5, ode::Method::dop853}) {
        std::vector<double> y = {1.0};
        ode::Options o;
        o.rtol = o.atol = 1e-8;
        bool thrown = false;
        try {
            ode::integrate(m, f, 0.0, y, 2.0, o);
        } catch (const ode::OdeError& e) {
            thrown = true;
            const std::string what = e.what();
            CHECK(what.find("step size underflow at t = ") == 0);
            CHECK(e.t() == doctest::Approx(1.0).epsilon(1e-3));
        }
        CHECK(thrown);
    }
}

TEST_CASE("the step budget ends a run that would take too long") {
    std::vector<double> y = {1.0, 0.0};
    ode::Options o;
    o.rtol = o.atol = 1e-12;
    o.max_steps = 50;
    CHECK_THROWS_WITH_AS(ode::integrate(ode::Method::dopri5, oscillator(100.0), 0.0, y, 100.0, o),
                         doctest::Contains("step budget of 50 steps exhausted at t = "), ode::OdeError);
}

TEST_CASE("bad arguments are rejected") {
    std::vector<double> y = {1.0, 0.0};
    CHECK_THROWS_AS(ode::integrate(ode::Method::dopri5, oscillator(1.0), 1.0, y, 0.0), std::invalid_argument);
    CHECK_THROWS_AS(ode::integrate(ode::Method::dopri5, oscillator(1.0), 0.0, y, 1.0, {}, {0.5, 0.2}),
                    std::invalid_argument);
}
