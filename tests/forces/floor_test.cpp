// Floor plane sanity checks (PHYSICS.md sections 1 and 6).
#include <doctest/doctest.h>

#include <cmath>

#include "hooke/observables.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

/// One particle above a floor z = 0 (reach 0.05 m, strength 1e-3 N m^2).
SceneSpec particle_on_floor(double m, double z0, const Vec3& v0, double mu, double cn, double dt = 1e-4) {
    SceneSpec s;
    s.particles.push_back({"ball", {0, 0, z0}, v0, m, false});
    PlaneSpec floor;
    floor.reach = 0.05;
    floor.strength = 1e-3;
    floor.friction = mu;
    floor.damping = cn;
    s.planes.push_back(floor);
    s.integrator = {"rk4", dt, {}, {}, {}};
    return s;
}

}  // namespace

TEST_CASE("a resting particle settles where K (1/d^2 - 1/Delta^2) = m g") {
    for (double m : {0.01, 0.1, 1.0}) {
        const double d_theory = 1 / std::sqrt(m * 9.81 / 1e-3 + 1 / (0.05 * 0.05));
        // normal damping at half the critical value of the contact stiffness dF/dd = 2K/d^3
        const double stiffness = 2 * 1e-3 / (d_theory * d_theory * d_theory);
        Simulation sim(particle_on_floor(m, 0.04, {0, 0, 0}, 0, std::sqrt(stiffness * m)));
        sim.run_until(3.0);
        REQUIRE(sim.status() == RunStatus::ok);
        CHECK(test::x_of(sim, "ball", 2) == doctest::Approx(d_theory).epsilon(1e-6));
    }
}

TEST_CASE("a sliding particle stops after v0^2 / (2 mu g), within 5 %") {
    const double m = 1, mu = 0.4, v0 = 2;
    const double d_rest = 1 / std::sqrt(m * 9.81 / 1e-3 + 1 / (0.05 * 0.05));
    Simulation sim(particle_on_floor(m, d_rest, {v0, 0, 0}, mu, 5.0));
    sim.run_until(1.0);
    REQUIRE(sim.status() == RunStatus::ok);
    const double expected = v0 * v0 / (2 * mu * 9.81);
    CHECK(test::x_of(sim, "ball", 0) == doctest::Approx(expected).epsilon(0.05));
    // it has stopped, and friction did not reverse it
    CHECK(std::fabs(sim.state().v[0]) < 1e-9);
    // the kinetic energy went into W (friction work), so E + W is still E0
    CHECK(sim.diagnostics().dissipated == doctest::Approx(0.5 * m * v0 * v0).epsilon(0.02));
}

TEST_CASE("a frictionless irregular object keeps its centre of mass on a vertical line") {
    IrregularParams p;
    p.friction = 0;
    const LessonReport r = analyze_lesson(make_irregular(p), "drop", 3.0);
    REQUIRE(r.status == "ok");
    CHECK(r.find("lateral_com")->value < 1e-9);
    // before the first contact the centre of mass falls freely
    CHECK(r.find("free_fall_error")->value < 1e-9);
    // nothing ever got below the barrier at reach / 10
    CHECK(r.find("min_gap")->value >= 0.1 - 1e-12);
}

TEST_CASE("the unpinned top on a frictionless floor spins about its centre of mass") {
    const LessonReport r = analyze_lesson(test::lesson_scene("06-free-top"), "free_top", 3.0);
    REQUIRE(r.status == "ok");
    // no horizontal force: the centre of mass stays on its vertical line ...
    CHECK(r.find("com_travel")->value < 1e-9);
    // ... while the vertex slides out around it
    CHECK(r.find("vertex_travel")->value > 0.2);
}

TEST_CASE("the barrier: a particle fired at the floor never ends a step below reach / 10") {
    for (const char* integ : {"symplectic_euler", "verlet", "rk4", "explicit_euler"}) {
        SceneSpec s = particle_on_floor(1, 0.5, {0, 0, -100}, 0.3, 0, 1e-4);
        s.integrator.name = integ;
        const Model model = compile(s);
        State st = initial_state(s, model);
        Workspace ws;
        auto in = make_integrator(integ);
        double lowest = 1;
        for (int i = 0; i < 2000; ++i) {
            advance(model, st, ws, *in, 1e-4);
            lowest = std::min(lowest, st.x[2]);
        }
        CAPTURE(integ);
        CHECK(lowest >= 0.005 * (1 - 1e-12));
        CHECK(std::isfinite(st.x[2]));
    }
}
