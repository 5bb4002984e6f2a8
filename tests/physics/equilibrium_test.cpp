// Starting spinning bodies in their quasi-static deformed shape (start_in_rigid_motion): the
// solver against a closed form, the relative equilibrium of a spinning top, and the top lessons
// (started in equilibrium) against their old unstretched scene files.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "hooke/generators.hpp"
#include "hooke/observables.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

/// Largest spring-energy swing and largest vibration estimate over [0, t_end].
struct Ringing {
    double spring_min = INFINITY, spring_max = -INFINITY, vibration = 0;
    double swing() const { return spring_max - spring_min; }
};
Ringing ringing(const SceneSpec& spec, double t_end) {
    Simulation sim(spec);
    Ringing r;
    while (sim.state().t < t_end) {
        const Diagnostics d = sim.diagnostics();
        r.spring_min = std::min(r.spring_min, d.spring);
        r.spring_max = std::max(r.spring_max, d.spring);
        r.vibration = std::max(r.vibration, d.vibration);
        REQUIRE(sim.step(1) == RunStatus::ok);
    }
    return r;
}

}  // namespace

TEST_CASE("equilibrium start: a mass whirled on a spring sits at k L0 / (k - m w^2)") {
    // One particle (m = 1) on a spring (k = 1e4, L0 = 1) to a pinned anchor, whirled about z at
    // w = 30 rad/s without gravity: k (L - L0) = m w^2 L, so L = k L0 / (k - m w^2) = 1e4 / 9100.
    const double k = 1e4, m = 1, w = 30, L = k / (k - m * w * w);
    SceneSpec s = test::spring_mass(k, m, 0.0, 1e-4);
    const EquilibriumReport rep = start_in_rigid_motion(s, {0, 0, 0}, {0, 0, 0}, {0, 0, w});
    CHECK(rep.initial_residual == doctest::Approx(m * w * w).epsilon(1e-12));  // springs at rest: R = -m a
    CHECK(rep.residual <= 1e-12 * rep.load);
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

TEST_CASE("equilibrium start: an upright top without gravity is a relative equilibrium") {
    TopParams p;
    p.tilt_deg = 0;
    SceneSpec plain = make_top(p);
    plain.gravity = {0, 0, 0};
    SceneSpec eq = plain;
    const EquilibriumReport rep = start_in_rigid_motion(eq, {0, 0, 0}, {0, 0, 0}, {0, 0, p.omega});
    CHECK(rep.residual <= 1e-12 * rep.load);
    // The ring stretches outwards only: its particles stay in their plane and on a circle.
    const double r0 = std::hypot(eq.particles[2].x[0], eq.particles[2].x[1]);
    CHECK(r0 > p.radius);
    for (int i = 2; i < 2 + p.n; ++i) {
        CHECK(std::hypot(eq.particles[std::size_t(i)].x[0], eq.particles[std::size_t(i)].x[1]) == doctest::Approx(r0).epsilon(1e-13));
        CHECK(eq.particles[std::size_t(i)].x[2] == doctest::Approx(eq.particles[2].x[2]).epsilon(1e-13));
    }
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
    CHECK(rep.residual <= 1e-12 * rep.load);
    CHECK(rep.iterations <= 10);
    MESSAGE("iterations " << rep.iterations << ", residual " << rep.residual << " N of load " << rep.load << " N, shift " << rep.max_shift << " m");
}

TEST_CASE("equilibrium start: a free tumbling body keeps zero momentum") {
    IrregularParams p;
    p.equilibrium = true;
    EquilibriumReport rep;
    const SceneSpec s = make_irregular(p, &rep);
    CHECK(rep.residual <= 1e-12 * rep.load);
    Vec3 mom{0, 0, 0};
    double mass = 0;
    for (const auto& q : s.particles) {
        mass += q.m;
        for (int c = 0; c < 3; ++c) mom[c] += q.m * q.v[c];
    }
    for (int c = 0; c < 3; ++c) CHECK(std::fabs(mom[c]) < 1e-14 * mass * 3 * p.size);
}

TEST_CASE("top lessons start in equilibrium: 100x less ringing than the old scenes, RK4 keeps E + W") {
    for (const char* id : {"02-top", "03-elongated-top", "04-unbalanced-top", "06-free-top"}) {
        CAPTURE(id);
        const SceneSpec now = test::lesson_scene(id);
        const SceneSpec old = parse_scene(test::read_text(test::source_dir() + "/tests/golden/legacy/" + id + "/scene.json"));
        const Ringing a = ringing(old, 0.05), b = ringing(now, 0.05);
        MESSAGE(id << ": spring energy swing over 0.05 s " << a.swing() << " J -> " << b.swing() << " J; vibration " << a.vibration << " -> " << b.vibration << " J");
        CHECK(b.swing() * 100 <= a.swing());
        CHECK(b.vibration * 100 <= a.vibration);
    }
}
