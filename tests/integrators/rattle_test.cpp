// rattle and rattle4: springs made distance constraints (hooke/constraints.hpp), against the rigid
// reference of the same particles (core/rigid, `hooke run --rigid`) and the closed forms of
// PHYSICS.md section 6. Every tolerance is a solver tolerance, a theory value, or an error bound
// estimated from the method itself (Richardson), never a value the code printed.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "hooke/generators.hpp"
#include "hooke/observables.hpp"
#include "hooke/rigid.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

SceneSpec with(SceneSpec s, const std::string& integrator, double dt) {
    s.integrator.name = integrator;
    s.integrator.dt = dt;
    return s;
}

/// Largest |x_a - x_b|^2 / d^2 - 1 over the springs, divided by 2 (the relative length error), with
/// d the lengths at `start`; and the largest |n . (v_b - v_a)| / max|v|.
struct Residual {
    double position = 0, velocity = 0;
};
Residual residual(const Model& m, const State& start, const State& s) {
    Residual r;
    double vmax = 0;
    for (std::size_t i = 0; i < m.n; ++i)
        vmax = std::max(vmax, std::hypot(s.v[3 * i], s.v[3 * i + 1], s.v[3 * i + 2]));
    for (std::size_t k = 0; k < m.n_springs(); ++k) {
        const std::size_t a = 3 * std::size_t(m.spring_a[k]), b = 3 * std::size_t(m.spring_b[k]);
        double d2 = 0, l2 = 0, rv = 0;
        for (int c = 0; c < 3; ++c) {
            const double u0 = start.x[b + c] - start.x[a + c], u = s.x[b + c] - s.x[a + c];
            d2 += u0 * u0;
            l2 += u * u;
            rv += u * (s.v[b + c] - s.v[a + c]);
        }
        r.position = std::max(r.position, std::fabs(l2 - d2) / (2 * d2));
        if (vmax > 0) r.velocity = std::max(r.velocity, std::fabs(rv) / std::sqrt(l2) / vmax);
    }
    return r;
}

/// Largest particle distance between a constraint run and the rigid reference at time t_end.
double rigid_error(const SceneSpec& spec, double t_end) {
    Simulation sim(spec);
    RigidBody body(sim.model(), sim.state());
    const auto steps = std::size_t(std::llround(t_end / spec.integrator.dt));
    REQUIRE(sim.step(steps) != RunStatus::unstable);
    body.advance_to(sim.state().t);
    std::vector<double> xr(3 * sim.model().n);
    body.positions(xr.data());
    double e = 0;
    for (std::size_t i = 0; i < sim.model().n; ++i)
        e = std::max(e, std::hypot(sim.state().x[3 * i] - xr[3 * i], sim.state().x[3 * i + 1] - xr[3 * i + 1],
                                   sim.state().x[3 * i + 2] - xr[3 * i + 2]));
    return e;
}

SceneSpec cube() { return test::lesson_scene("01-cube-pendulum"); }

}  // namespace

TEST_CASE("rattle, rattle4: every step leaves the constraints within the solver tolerance 1e-12") {
    // The cube at dt = 1e-2, the top (spinning at 100 rad/s) at 4e-3: 0.4 rad per step.
    for (const std::string method : {"rattle", "rattle4"}) {
        for (const std::string lesson : {"01-cube-pendulum", "02-top"}) {
            CAPTURE(method);
            CAPTURE(lesson);
            Simulation sim(with(test::lesson_scene(lesson), method, lesson == "02-top" ? 4e-3 : 1e-2));
            const State start = sim.state();
            double worst_x = 0, worst_v = 0;
            for (int i = 0; i < 300; ++i) {
                REQUIRE(sim.step(1) != RunStatus::unstable);
                const Residual r = residual(sim.model(), start, sim.state());
                worst_x = std::max(worst_x, r.position);
                worst_v = std::max(worst_v, r.velocity);
            }
            CHECK(worst_x <= 1e-12);
            CHECK(worst_v <= 1e-12);
            // What the integrator reports is the same measure.
            CHECK(sim.max_constraint_residual() <= 1e-12);
            CHECK(sim.solver_iterations() > 0);
        }
    }
}

TEST_CASE("rattle is second order and rattle4 fourth order against the rigid reference (cube pendulum)") {
    // Errors at t = 1 s for h, h/2, h/4: the observed order log2(e(h) / e(h/2)).
    auto orders = [](const std::string& method, double h) {
        const double e1 = rigid_error(with(cube(), method, h), 1.0);
        const double e2 = rigid_error(with(cube(), method, h / 2), 1.0);
        const double e3 = rigid_error(with(cube(), method, h / 4), 1.0);
        MESSAGE(method << ": errors " << e1 << ", " << e2 << ", " << e3 << " m");
        return std::vector<double>{std::log2(e1 / e2), std::log2(e2 / e3), e3};
    };
    const auto r2 = orders("rattle", 2e-2);
    CHECK(r2[0] == doctest::Approx(2.0).epsilon(0.1));
    CHECK(r2[1] == doctest::Approx(2.0).epsilon(0.1));
    const auto r4 = orders("rattle4", 4e-2);
    CHECK(r4[0] == doctest::Approx(4.0).epsilon(0.1));
    CHECK(r4[1] == doctest::Approx(4.0).epsilon(0.1));
    CHECK(r4[2] > 1e-10);  // the finest error is still integration error, far above the solver's 1e-12
}

TEST_CASE("rattle on the fully rigid cube equals the rigid reference within its own integration error") {
    // Richardson: with order 2, e(h) ~ 4/3 |x_h - x_h/2|; the distance to the reference must be
    // explained by it (factor 1.5 for the estimate's own error at this h).
    for (double h : {1e-2, 5e-3}) {
        CAPTURE(h);
        Simulation a(with(cube(), "rattle", h)), b(with(cube(), "rattle", h / 2));
        REQUIRE(a.step(std::size_t(std::llround(2.0 / h))) != RunStatus::unstable);
        REQUIRE(b.step(std::size_t(std::llround(4.0 / h))) != RunStatus::unstable);
        double richardson = 0;
        for (std::size_t i = 0; i < 3 * a.model().n; ++i)
            richardson = std::max(richardson, std::fabs(a.state().x[i] - b.state().x[i]));
        richardson *= 4.0 / 3.0;
        const double e = rigid_error(with(cube(), "rattle", h), 2.0);
        CHECK(e <= 1.5 * std::sqrt(3.0) * richardson);
        CHECK(e >= 0.5 * richardson);  // and it is that error, not a different body
    }
}

TEST_CASE("rattle, rattle4: angular momentum about the pivot conserved to round-off without gravity") {
    for (const std::string method : {"rattle", "rattle4"}) {
        CAPTURE(method);
        SceneSpec s = with(test::lesson_scene("02-top"), method, 5e-3);
        s.gravity = {0, 0, 0};
        Simulation sim(s);
        const Vec3 L0 = sim.diagnostics().angular_momentum;
        const double l0 = std::hypot(L0[0], L0[1], L0[2]);
        double worst = 0;
        for (int i = 0; i < 20; ++i) {
            REQUIRE(sim.step(50) != RunStatus::unstable);
            const Vec3 L = sim.diagnostics().angular_momentum;
            worst = std::max(worst, std::hypot(L[0] - L0[0], L[1] - L0[1], L[2] - L0[2]));
        }
        // Each projection is a central pair impulse (no torque); 1000 steps of a few rounding errors
        // of 1.1e-16 each on L of the top's size.
        CHECK(worst <= 1000 * 1e-15 * l0);
    }
}

TEST_CASE("rattle, rattle4: time reversible: 500 steps forward, velocities negated, 500 back recover the start to 1e-9 m") {
    for (const std::string method : {"rattle", "rattle4"}) {
        CAPTURE(method);
        Simulation sim(with(cube(), method, 1e-2));
        const State start = sim.state();
        REQUIRE(sim.step(500) != RunStatus::unstable);
        Snapshot back = sim.snapshot();
        for (double& v : back.state.v) v = -v;
        sim.restore(back);
        REQUIRE(sim.step(500) != RunStatus::unstable);
        double e = 0;
        for (std::size_t i = 0; i < start.x.size(); ++i) e = std::max(e, std::fabs(sim.state().x[i] - start.x[i]));
        MESSAGE(method << ": start recovered to " << e << " m");
        CHECK(e <= 1e-9);
    }
}

TEST_CASE("rattle: energy bounded over 1e5 steps (cube pendulum, dt = 1e-2): no drift") {
    Simulation sim(with(cube(), "rattle", 1e-2));
    const double e0 = sim.diagnostics().total;
    std::vector<double> window_max(10, 0.0);
    for (int w = 0; w < 10; ++w)
        for (int i = 0; i < 100; ++i) {
            REQUIRE(sim.step(100) != RunStatus::unstable);
            window_max[std::size_t(w)] = std::max(window_max[std::size_t(w)], std::fabs(sim.diagnostics().total - e0));
        }
    MESSAGE("max |E - E0| per 1e4 steps: first " << window_max.front() << " J, last " << window_max.back() << " J");
    // A symplectic method's energy error oscillates with an O(h^2) amplitude: the last tenth of the run
    // stays within the first tenth's band (a drift of even 10 % of the band per tenth would exceed it).
    CHECK(window_max.back() <= 1.5 * window_max.front());
    // The band is second order small. Stormer-Verlet on x'' = -omega^2 x keeps p^2 + omega^2 (1 - h^2
    // omega^2 / 4) x^2 exactly, so the energy swings by (h omega)^2 / 4 of the oscillation energy,
    // here M g d (1 - cos theta0) with d = sqrt(3)/2, cos theta0 = 1/sqrt(3) (omega = 2 pi / T,
    // T = 2.555220 s); a factor 2 for the pendulum's anharmonicity at 55 degrees.
    const double omega = 2 * std::numbers::pi / 2.555220, h = 1e-2;
    const double e_osc = 9.81 * std::sqrt(3.0) / 2 * (1 - 1 / std::sqrt(3.0));
    CHECK(window_max.front() <= 2 * (h * omega) * (h * omega) / 4 * e_osc);
}

TEST_CASE("rattle4 at dt = 2e-3: the ideal top nutates and precesses per PHYSICS.md 6 (omega = 100)") {
    // The unstretched top (hooke generate top): the table's rigid values.
    TopParams p;
    SceneSpec s = with(make_top(p), "rattle4", 2e-3);
    const LessonReport r = analyze_lesson(s, "top", 4.0);
    REQUIRE(r.status == "ok");
    const auto* nut = r.find("nutation_period");
    const auto* prec = r.find("mean_precession");
    const auto* tilt = r.find("max_tilt");
    REQUIRE(nut);
    REQUIRE(prec);
    REQUIRE(tilt);
    MESSAGE("nutation " << nut->value << " s, precession " << prec->value << " rad/s, max tilt " << tilt->value << " deg");
    CHECK(std::fabs(nut->value / 0.437860 - 1) < 5e-4);
    CHECK(std::fabs(prec->value / 0.608948 - 1) < 2e-4);
    CHECK(std::fabs(tilt->value - 32.433) < 0.01);
}

TEST_CASE("rattle4 at dt = 2e-3: the lesson top (started stretched) against its own rigid theory") {
    const LessonReport r = analyze_lesson(with(test::lesson_scene("02-top"), "rattle4", 2e-3), "top", 4.0);
    REQUIRE(r.status == "ok");
    for (const char* key : {"nutation_period", "mean_precession"}) {
        const auto* o = r.find(key);
        REQUIRE(o);
        CAPTURE(key);
        CHECK(o->error() < (std::string(key) == "nutation_period" ? 5e-4 : 2e-4));
    }
    const auto* tilt = r.find("max_tilt");
    REQUIRE(tilt);
    CHECK(std::fabs(tilt->value - tilt->theory) < 0.01);
}

TEST_CASE("constraint selection: all, none, k_min, per-spring rigid; soft springs stay force elements") {
    // A two-spring chain: pinned anchor - m1 (stiff) - m2 (soft). With only the stiff spring rigid,
    // m1 moves on a circle and m2 oscillates on the soft spring: the soft spring's force still acts.
    SceneSpec s;
    s.gravity = {0, 0, 0};
    s.particles.push_back({"anchor", {0, 0, 0}, {0, 0, 0}, 1.0, true});
    s.particles.push_back({"m1", {1, 0, 0}, {0, 0, 0}, 1.0, false});
    s.particles.push_back({"m2", {2.1, 0, 0}, {0, 0, 0}, 1.0, false});  // soft spring stretched by 0.1
    s.springs.push_back({0, 1, 1e6, 0, 1.0});
    s.springs.push_back({1, 2, 1.0, 0, 1.0});
    s.integrator = {"rattle", 1e-3, {}, {}};
    s.integrator.constraints.mode = ConstraintSelection::Mode::k_min;
    s.integrator.constraints.k_min = 1e3;
    {
        Simulation sim(s);
        REQUIRE(sim.step(1000) != RunStatus::unstable);
        // m1 is held at distance 1 from the anchor on the x axis (motion stays on it): it cannot move;
        // m2 is a unit mass on a unit spring: x2 = 2 + 0.1 cos(t) at t = 1 s.
        CHECK(std::fabs(test::x_of(sim, "m1") - 1.0) < 1e-12);
        CHECK(std::fabs(test::x_of(sim, "m2") - (2 + 0.1 * std::cos(1.0))) < 1e-7);  // Verlet: h^2/24 relative
    }
    {
        SceneSpec all = s;  // both rigid: nothing moves
        all.integrator.constraints.mode = ConstraintSelection::Mode::all;
        Simulation sim(all);
        REQUIRE(sim.step(100) != RunStatus::unstable);
        CHECK(std::fabs(test::x_of(sim, "m2") - 2.1) < 1e-12);
    }
    {
        SceneSpec marked = s;  // unset selection + one "rigid": true -> only that one
        marked.integrator.constraints = {};
        marked.springs[0].rigid = 1;
        const auto chosen = select_constraints(marked.integrator.constraints, {1e6, 1.0}, {1, -1});
        CHECK(chosen == std::vector<std::uint8_t>{1, 0});
        CHECK(select_constraints({}, {1e6, 1.0}, {}) == std::vector<std::uint8_t>{1, 1});
        ConstraintSelection none;
        none.mode = ConstraintSelection::Mode::none;
        CHECK(select_constraints(none, {1e6, 1.0}, {1, 0}) == std::vector<std::uint8_t>{1, 0});
        ConstraintSelection kmin;
        kmin.mode = ConstraintSelection::Mode::k_min;
        kmin.k_min = 10;
        CHECK(select_constraints(kmin, {1e6, 1.0}, {0, -1}) == std::vector<std::uint8_t>{0, 0});
    }
}

TEST_CASE("scene format: constraints option and rigid springs parse, round-trip, and bad ones are rejected with a pointer") {
    const std::string base = R"({"particles": [{"id": "a", "x": [0,0,0], "pinned": true}, {"id": "b", "x": [1,0,0], "pinned": true},
        {"id": "c", "x": [0,1,0]}], "springs": [{"a": "a", "b": "c", "k": 100, "rigid": true}, {"a": "b", "b": "c", "k": 10}],)";
    const SceneSpec ok = parse_scene(base + R"("integrator": {"name": "rattle", "dt": 0.01, "options": {"constraints": {"k_min": 50}, "tol": 1e-13}}})");
    CHECK(ok.integrator.constraints.mode == ConstraintSelection::Mode::k_min);
    CHECK(ok.integrator.constraints.k_min == 50);
    CHECK(ok.integrator.options.at("tol") == 1e-13);
    CHECK(ok.springs[0].rigid == 1);
    CHECK(ok.springs[1].rigid == -1);
    const SceneSpec again = parse_scene(scene_to_json_text(ok));
    CHECK(again.integrator.constraints == ok.integrator.constraints);
    CHECK(again.springs[0].rigid == 1);

    auto issues_of = [&](const std::string& tail) {
        const auto issues = validate_scene(base + tail);
        std::string all;
        for (const auto& i : issues) all += i.to_string() + "\n";
        return all;
    };
    CHECK(issues_of(R"("integrator": {"name": "rattle", "options": {"constraints": "some"}}})")
              .find("/integrator/options/constraints: must be \"all\"") != std::string::npos);
    CHECK(issues_of(R"("integrator": {"name": "rattle", "options": {"constraints": {"k_min": -1}}}})")
              .find("/integrator/options/constraints/k_min: must be a finite number > 0") != std::string::npos);
    CHECK(issues_of(R"("integrator": {"name": "rattle", "options": {"constraints": {"kmin": 1}}}})")
              .find("/integrator/options/constraints") != std::string::npos);

    // A spring between the two pinned particles: rejected where it would become a constraint.
    const std::string pinned = R"({"particles": [{"id": "a", "x": [0,0,0], "pinned": true}, {"id": "b", "x": [1,0,0], "pinned": true},
        {"id": "c", "x": [0,1,0]}], "springs": [{"a": "a", "b": "b", "k": 100}, {"a": "b", "b": "c", "k": 10}],)";
    auto pinned_issues = [&](const std::string& tail) {
        std::string all;
        for (const auto& i : validate_scene(pinned + tail)) all += i.to_string() + "\n";
        return all;
    };
    CHECK(pinned_issues(R"("integrator": {"name": "rattle"}})").find("/springs/0: joins two pinned particles ('a' and 'b')") !=
          std::string::npos);
    CHECK(pinned_issues(R"("integrator": {"name": "rk4"}})").empty());  // a force element between pins is harmless
    CHECK(pinned_issues(R"("integrator": {"name": "rattle", "options": {"constraints": {"k_min": 1000}}}})").empty());
    std::string marked = pinned;
    marked.replace(marked.find(R"("k": 100})"), 9, R"("k": 100, "rigid": true})");
    CHECK(pinned_issues(R"("integrator": {"name": "rk4"}})").empty());
    std::string all;
    for (const auto& i : validate_scene(marked + R"("integrator": {"name": "rk4"}})")) all += i.to_string() + "\n";
    CHECK(all.find("/springs/0/rigid: a rigid spring between two pinned particles") != std::string::npos);
}

TEST_CASE("rattle options: bad values rejected with the option named; a solver that cannot converge stops the run, clearly") {
    auto make = [](double key_value, const char* key) {
        SceneSpec s = with(test::lesson_scene("01-cube-pendulum"), "rattle", 1e-2);
        s.integrator.options[key] = key_value;
        return s;
    };
    for (auto vk : {std::pair{0.0, "tol"}, std::pair{-1e-12, "tol"}, std::pair{0.0, "max_iterations"},
                        std::pair{2.5, "max_iterations"}, std::pair{0.5, "rest_lengths"}, std::pair{2.0, "reduce"}}) {
        const char* k = vk.second;  // named: CAPTURE's lambda captures it
        const double v = vk.first;
        CAPTURE(k);
        try {
            Simulation sim(make(v, k));
            FAIL("accepted " << k << " = " << v);
        } catch (const SceneError& e) {
            CHECK(std::string(e.what()).find(k) != std::string::npos);
            CHECK(e.issues().front().pointer == "/integrator/options");
        }
    }
    // One sweep cannot reach 1e-12 on the cube's coupled constraints: a stop with the reason, no hang.
    Simulation sim(make(1, "max_iterations"));
    CHECK(sim.step(10) == RunStatus::unstable);
    REQUIRE(sim.blowup());
    const std::string msg = sim.blowup()->message;
    CHECK(msg.find("SHAKE projection stopped after 1 sweeps over 28 constraints") != std::string::npos);
    CHECK(sim.state().t == 0);  // back at the last good state
}

TEST_CASE("advisor: the constraint methods' limit is the fastest remaining motion, not omega_max") {
    Simulation sim(with(test::lesson_scene("02-top"), "rattle", 2e-3));
    const StabilityReport r = sim.advisor();
    const auto* l = r.find("rattle");
    const auto* l4 = r.find("rattle4");
    REQUIRE(l);
    REQUIRE(l4);
    // Every spring rigid, no floor: only the rotation is left. |omega| of the top: the spin 100 rad/s
    // about its tilted axis (no initial precession). Verlet's h*omega < 2 would allow 0.02 s; SHAKE's
    // turn of at most 0.8 rad per substep limits rattle to 0.8 / 100 and rattle4 to 0.8 / (1.702 * 100)
    // (its middle substep is |w0| = 2^(1/3) / (2 - 2^(1/3)) = 1.702 times h).
    // The turn rate the run can reach also counts a fall on the pin (hypot(100, 2 omega_fall),
    // omega_fall = sqrt(g min(1/d, 1/(2 r_g))) about 3.6 rad/s for this top): 0.3 % of it.
    CHECK(l->stable_dt == doctest::Approx(0.8 / 100).epsilon(5e-3));
    CHECK(l->stable_dt < 0.8 / 100);
    CHECK(l4->stable_dt == doctest::Approx(0.8 / (std::cbrt(2.0) / (2 - std::cbrt(2.0)) * 100)).epsilon(5e-3));
    CHECK(l->note.find("body rotation 100 rad/s") != std::string::npos);
    CHECK(l->note.find("not the rigid springs' omega_max") != std::string::npos);
    // And the advice holds: a run at the advised step converges every step.
    Simulation at_limit(with(test::lesson_scene("02-top"), "rattle", l->stable_dt));
    CHECK(at_limit.step(200) == RunStatus::ok);
    Simulation at_limit4(with(test::lesson_scene("02-top"), "rattle4", l4->stable_dt));
    CHECK(at_limit4.step(200) == RunStatus::ok);
    // dt * omega_max / h_omega = dt / stable_dt, as for the other methods.
    CHECK(2e-3 * r.omega_max / l->h_omega == doctest::Approx(2e-3 / l->stable_dt));
}

TEST_CASE("rattle's subset solver: the same run as the whole redundant set, to the solver tolerance") {
    // reduce = 1 (default) solves on an independent subset of the constraints (the cube: 18 of 28)
    // with Newton for SHAKE; reduce = 0 on every constraint by quasi-Newton. Both project to tol
    // 1e-12 every step, so the runs may differ by the tolerance carried through the dynamics: at
    // most 1e-12 of the body's size per step over 100 steps, times 10 for the growth of a
    // difference over 0.2 to 3.2 s of a swing or a spin; and every constraint holds to tol.
    struct Case {
        const char* lesson;
        const char* method;
        double dt;
    };
    for (const Case c : {Case{"01-cube-pendulum", "rattle4", 3.2e-2}, Case{"02-top", "rattle", 2e-3}, Case{"02-top", "rattle4", 2e-3}}) {
        CAPTURE(c.lesson);
        CAPTURE(c.method);
        SceneSpec s = with(test::lesson_scene(c.lesson), c.method, c.dt);
        Simulation reduced(s);
        s.integrator.options["reduce"] = 0;
        Simulation whole(s);
        const State start = whole.state();
        REQUIRE(reduced.step(100) == RunStatus::ok);
        REQUIRE(whole.step(100) == RunStatus::ok);
        double diff = 0, size = 0;
        for (std::size_t i = 0; i < start.x.size(); ++i) {
            diff = std::max(diff, std::fabs(reduced.state().x[i] - whole.state().x[i]));
            size = std::max(size, std::fabs(start.x[i]));
        }
        CAPTURE(diff);
        CHECK(diff <= 10 * 100 * 1e-12 * size);
        const Residual r = residual(reduced.model(), start, reduced.state());
        CHECK(r.position <= 1e-12);
        CHECK(r.velocity <= 1e-12);
    }
}
