// The advisor's work budget: a lattice whose implicit pilots cost more than the budget gets its
// advice within it, says so, and that advice still runs; a lesson stays inside it.
#include <doctest/doctest.h>

#include <cmath>

#include "forces/forces.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/integrator.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

struct Advised {
    Model model;
    State state;
    StabilityReport report;
};

Advised advised(const SceneSpec& spec) {
    Advised a{compile(spec, Limits{}), {}, {}};
    a.state = initial_state(spec, a.model);
    AdviseOptions o;
    o.pilot = true;
    a.report = advise(a.model, a.state, o);
    return a;
}

}  // namespace

TEST_CASE("a lattice whose implicit pilots exceed the work budget: bound advice within the budget, and it runs") {
    // 27 particles (26 free), 158 springs: its implicit_midpoint ladder and checks cost more than
    // the budget (1.5e8 spring evaluations; measured 2.5e8 without it).
    const Advised a = advised(generate("cube", {{"lattice", "2"}}));
    const StabilityReport& r = a.report;
    REQUIRE(r.work_budget > 0);
    // Within the budget, up to the one pilot step that crossed it (a few solves of 1.2e4
    // spring evaluations each, and the force evaluations of that step).
    const double one_solve = double(a.model.n_springs()) + 1e4;
    CHECK(r.work <= r.work_budget + 100 * one_solve);
    const auto* mid = r.find("implicit_midpoint");
    REQUIRE(mid);
    CHECK(mid->work_limited);
    CHECK(mid->basis == "bound");
    CHECK(mid->h_omega <= 2);
    CHECK(mid->h_omega > 0);
    // The methods before it were checked in full.
    for (const char* name : {"explicit_euler", "symplectic_euler", "verlet", "rk4", "implicit_euler"}) {
        CAPTURE(name);
        REQUIRE(r.find(name));
        CHECK_FALSE(r.find(name)->work_limited);
    }

    // The bound is a step implicit_midpoint takes: 300 steps at it keep E + W within the
    // advisor's own 1 % of the energy scale (two-sided: the midpoint rule does not damp).
    const double h = mid->stable_dt;
    REQUIRE(std::isfinite(h));
    State s = a.state;
    Workspace ws;
    auto integ = make_integrator("implicit_midpoint");
    const Diagnostics d0 = compute_diagnostics(a.model, s);
    const double scale = d0.kinetic + d0.spring + std::fabs(d0.gravity) + d0.contact;
    const double e0 = mechanical_energy(a.model, s.x.data(), s.v.data()) + s.dissipated;
    double worst = 0;
    for (int i = 0; i < 300; ++i) {
        advance(a.model, s, ws, *integ, h);
        const double e = mechanical_energy(a.model, s.x.data(), s.v.data()) + s.dissipated;
        REQUIRE(std::isfinite(e));
        worst = std::max(worst, std::fabs(e - e0));
    }
    CAPTURE(worst);
    CAPTURE(scale);
    CHECK(worst <= 1e-2 * scale);
}

TEST_CASE("the most expensive lesson's advice stays inside the work budget") {
    // Lesson 05 (the irregular object dropped on the floor: its checks run through the impact)
    // needs 1.04e8 of the 1.5e8; no method of it is cut short.
    const Advised a = advised(test::lesson_scene("05-irregular-object"));
    CHECK(a.report.work > 0);
    CHECK(a.report.work < a.report.work_budget);
    for (const auto& l : a.report.limits) {
        CAPTURE(l.integrator);
        CHECK_FALSE(l.work_limited);
    }
}
