// Starting spinning bodies in their quasi-static deformed shape (start_in_rigid_motion): the
// solver against a closed form, the relative equilibrium of a spinning top, and the top lessons
// (started in equilibrium) against their old unstretched scene files.
#include <doctest/doctest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numbers>
#include <filesystem>

#include "hooke/generators.hpp"
#include "hooke/observables.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

/// Round-off floor of a spring force k (L - L0): a few ulps of k L [N].
double roundoff(double k, double L) { return 8 * k * L * DBL_EPSILON; }

/// Largest spring-energy swing, vibration estimate and |E + W - E0| over [0, t_end].
struct Ringing {
    double spring_min = INFINITY, spring_max = -INFINITY, vibration = 0, drift = 0;
    double swing() const { return spring_max - spring_min; }
};
Ringing ringing(const SceneSpec& spec, double t_end) {
    Simulation sim(spec);
    Ringing r;
    const double e0 = sim.diagnostics().total;
    while (sim.state().t < t_end) {
        const Diagnostics d = sim.diagnostics();
        r.drift = std::max(r.drift, std::fabs(d.total - e0));
        r.spring_min = std::min(r.spring_min, d.spring);
        r.spring_max = std::max(r.spring_max, d.spring);
        r.vibration = std::max(r.vibration, d.vibration);
        REQUIRE(sim.step(1) == RunStatus::ok);
    }
    return r;
}

/// The advisor's omega_max of a scene at its start [rad/s].
double omega_max_of(const SceneSpec& spec) { return Simulation(spec).advisor().omega_max; }

}  // namespace

TEST_CASE("equilibrium start: a mass whirled on a spring sits at k L0 / (k - m w^2)") {
    // One particle (m = 1) on a spring (k = 1e4, L0 = 1) to a pinned anchor, whirled about z at
    // w = 30 rad/s without gravity: k (L - L0) = m w^2 L, so L = k L0 / (k - m w^2) = 1e4 / 9100.
    const double k = 1e4, m = 1, w = 30, L = k / (k - m * w * w);
    SceneSpec s = test::spring_mass(k, m, 0.0, 1e-4);
    const EquilibriumReport rep = start_in_rigid_motion(s, {0, 0, 0}, {0, 0, 0}, {0, 0, w});
    CHECK(rep.initial_residual == doctest::Approx(m * w * w).epsilon(1e-12));  // springs at rest: R = -m a
    CHECK(rep.residual <= roundoff(k, L));
    CHECK(rep.iterations <= 8);
    CHECK(s.particles[1].x[0] == doctest::Approx(L).epsilon(1e-14));
    CHECK(s.particles[1].x[1] == 0);
    CHECK(s.particles[1].v[1] == doctest::Approx(w * L).epsilon(1e-14));
    CHECK(*s.springs[0].rest == 1.0);
    // Started there, the mass stays on the circle; started at rest length it swings radially by
    // 2 (L - L0) = 0.198 m.
    Simulation sim(s);
    double worst = 0;
    while (sim.state().t < 1.0) {
        sim.step(1);
        worst = std::max(worst, std::fabs(std::hypot(test::x_of(sim, "mass", 0), test::x_of(sim, "mass", 1)) - L));
    }
    CHECK(worst < 1e-9);
}

TEST_CASE("equilibrium start: a spin faster than the spring can hold is a clear error") {
    // k - m w^2 < 0 at w = 150 (k = 1e4, m = 1): no radius balances the load.
    SceneSpec s = test::spring_mass(1e4, 1, 0.0, 1e-4);
    const SceneSpec before = s;
    try {
        start_in_rigid_motion(s, {0, 0, 0}, {0, 0, 0}, {0, 0, 150});
        FAIL("no error");
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()).find("too fast for the springs") != std::string::npos);
    }
    CHECK(s.particles[1].x == before.particles[1].x);  // nothing half-solved is left behind
    // the CLI says so with exit code 2
    TopParams p;
    p.equilibrium = true;
    p.omega = 1e5;
    CHECK_THROWS_AS(make_top(p), std::invalid_argument);
}

TEST_CASE("equilibrium start: an upright top without gravity is a relative equilibrium") {
    TopParams p;
    p.tilt_deg = 0;
    SceneSpec plain = make_top(p);
    plain.gravity = {0, 0, 0};
    SceneSpec eq = plain;
    const EquilibriumReport rep = start_in_rigid_motion(eq, {0, 0, 0}, {0, 0, 0}, {0, 0, p.omega});
    CHECK(rep.residual <= roundoff(p.k, std::hypot(p.radius, p.height)));
    // The ring stretches outwards only: its particles stay in their plane and on a circle.
    const double r0 = std::hypot(eq.particles[2].x[0], eq.particles[2].x[1]);
    CHECK(r0 > p.radius);
    for (int i = 2; i < 2 + p.n; ++i) {
        CHECK(std::hypot(eq.particles[std::size_t(i)].x[0], eq.particles[std::size_t(i)].x[1]) == doctest::Approx(r0).epsilon(1e-13));
        CHECK(eq.particles[std::size_t(i)].x[2] == doctest::Approx(eq.particles[2].x[2]).epsilon(1e-13));
    }
    // dt = 1e-5 s (h omega_max = 0.09): RK4's own error is far below the effect measured here.
    plain.integrator.dt = eq.integrator.dt = 1e-5;
    const Ringing a = ringing(plain, 0.1), b = ringing(eq, 0.1);
    MESSAGE("spring energy swing " << a.swing() << " J -> " << b.swing() << " J; vibration " << a.vibration << " -> " << b.vibration);
    CHECK(b.swing() < 1e-6 * a.swing());
    CHECK(b.vibration < 1e-6 * a.vibration);
}

TEST_CASE("equilibrium start: the lesson top's Newton residual reaches round-off") {
    TopParams p;
    p.equilibrium = true;
    EquilibriumReport rep;
    make_top(p, &rep);
    // Unstretched, a ring particle lacks its centripetal force m w^2 r = (1/24) 1e4 0.5 = 208.3 N
    // (gravity and the start of the fall add < 1 N).
    CHECK(std::fabs(rep.initial_residual - 1e4 * 0.5 / 24) < 1.0);
    CHECK(rep.residual <= roundoff(p.k, std::hypot(p.radius, p.height)));
    CHECK(rep.iterations <= 10);
    MESSAGE("iterations " << rep.iterations << ", residual " << rep.residual << " N of load " << rep.load << " N, shift " << rep.max_shift << " m");
}

TEST_CASE("equilibrium start: a free tumbling body keeps zero momentum") {
    IrregularParams p;
    p.equilibrium = true;
    EquilibriumReport rep;
    const SceneSpec s = make_irregular(p, &rep);
    CHECK(rep.residual <= roundoff(p.k, 2 * 1.25 * p.size));  // longest spring: two radii of up to 1.25 size
    Vec3 mom{0, 0, 0};
    double mass = 0;
    for (const auto& q : s.particles) {
        mass += q.m;
        for (int c = 0; c < 3; ++c) mom[c] += q.m * q.v[c];
    }
    for (int c = 0; c < 3; ++c) CHECK(std::fabs(mom[c]) < 1e-14 * mass * 3 * p.size);
}

TEST_CASE("top lessons start in equilibrium: 100x less ringing than the old scenes, E + W kept to 1e-3 J") {
    // The old scene files started every spring at rest length while spinning. Run with the same
    // integrator (RK4) and the same step as the lesson (h omega_max about 1.2, inside RK4's
    // asymptotic range: at twice that step RK4's own damping of the stiff modes settles a slightly
    // larger stretch and hides the comparison), the lesson started in equilibrium has a spring
    // energy swing and a vibration estimate >= 100x smaller, and E + W holds to 1e-3 J over 4 s.
    for (const std::string id : {"02-top", "03-elongated-top", "04-unbalanced-top", "06-free-top"}) {
        CAPTURE(id);
        const SceneSpec now = test::lesson_scene(id);
        SceneSpec old = parse_scene(test::read_text(test::source_dir() + "/tests/golden/legacy/" + id + "/scene.json"));
        REQUIRE(now.integrator.name == "rk4");
        REQUIRE(now.integrator.dt * omega_max_of(now) < 1.5);
        const Ringing before = ringing(old, 4.0);  // the old scene as the old lesson ran it
        old.integrator.dt = now.integrator.dt;
        const Ringing a = ringing(old, 4.0), b = ringing(now, 4.0);
        MESSAGE(id << " old lesson (dt " << parse_scene(test::read_text(test::source_dir() + "/tests/golden/legacy/" + id + "/scene.json")).integrator.dt
                   << "): spring energy swing " << before.swing() << " J, max |E + W - E0| " << before.drift << " J");
        CHECK(b.swing() * 100 <= before.swing());
        MESSAGE(id << " dt " << now.integrator.dt << ": spring energy swing " << a.swing() << " -> " << b.swing()
                   << " J; vibration " << a.vibration << " -> " << b.vibration << " J; max |E + W - E0| " << a.drift
                   << " -> " << b.drift << " J");
        CHECK(b.swing() * 100 <= a.swing());
        CHECK(b.vibration * 100 <= a.vibration);
        CHECK(b.drift < 1e-3);
    }
}

TEST_CASE("the stretched lesson top still meets its tolerances against theory at the lesson's dt") {
    const LessonReport r = analyze_lesson(test::lesson_scene("02-top"), "top", 4.0);
    REQUIRE(r.status == "ok");
    // The theory column comes from the stretched particle positions (slightly larger I3 and spin
    // momentum): the exact solution moves by -8e-4 relative from the PHYSICS.md table.
    CHECK(r.find("nutation_period")->theory == doctest::Approx(0.437860).epsilon(1e-3));
    CHECK(r.find("nutation_period")->error() < 5e-4);
    CHECK(r.find("mean_precession")->error() < 2e-4);
    CHECK(std::fabs(r.find("max_tilt")->value - r.find("max_tilt")->theory) < 0.01);
    CHECK(r.find("lz_drift_rel")->value < 1e-5);
}

TEST_CASE("equilibrium_motion: recognises a scene that starts in equilibrium, and its spin") {
    const auto m = equilibrium_motion(test::lesson_scene("02-top"));
    REQUIRE(m);
    // spin 100 rad/s about the axis tilted 30 deg about y, vertex at rest at the origin
    const double a = 30 * std::numbers::pi / 180;
    CHECK(m->omega[0] == doctest::Approx(100 * std::sin(a)).epsilon(1e-12));
    CHECK(std::fabs(m->omega[1]) < 1e-12);
    CHECK(m->omega[2] == doctest::Approx(100 * std::cos(a)).epsilon(1e-12));
    CHECK(m->origin == Vec3{0, 0, 0});
    // the old unstretched top spins rigidly but is not in equilibrium; the cube does not spin
    CHECK_FALSE(equilibrium_motion(parse_scene(test::read_text(test::source_dir() + "/tests/golden/legacy/02-top/scene.json"))));
    CHECK_FALSE(equilibrium_motion(test::lesson_scene("01-cube-pendulum")));
}
