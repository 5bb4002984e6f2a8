// Spin loss of implicit Euler, L_z conservation of the symplectic methods, and the flexible model
// converging to the rigid reference as k grows (model error ~ 1/k).
#include <cmath>
#include <numbers>
#include <doctest/doctest.h>

#include "support/accuracy.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/integrator.hpp"

using namespace hooke;

namespace {

// Run `name` at fixed dt to t_end; returns the final state.
State run(const hooke::test::Compiled& c, const std::string& name, double dt, double t_end) {
    auto integ = make_integrator(name);
    Workspace ws;
    State s = c.state;
    const long steps = std::lround(t_end / dt);
    for (long i = 0; i < steps; ++i) advance(c.model, s, ws, *integ, dt);
    return s;
}
}  // namespace

// Spin loss of Baraff-Witkin's implicit Euler (derivation: docs/accuracy.md, "Spin loss of implicit
// Euler"). For a ring of particles spinning at omega about the axis, with the centripetal load
// carried by springs whose breathing (uniform radial) mode has frequency Omega, one linearised
// step per time step settles on a radial velocity h omega^2 r / 2 and a tension
// m omega^2 r (1 + h^2 Omega^2 / 2), and each step divides the spin by 1 + h^2 omega^2 (1 + h^2 Omega^2 / 2):
//   (L0/L)^2 - 1 = 2 h omega0^2 t (1 + h^2 Omega^2 / 2).
// PHYSICS.md 4's 2 h omega^2 t is the soft-spring limit h Omega << 1; the lesson top has
// h Omega = 1.5 at h = 2.5e-4 and 5.9 at h = 1e-3 (measured 5.25 and 193 against 2.5 and 10).
// Ring breathing mode of the top: per ring particle (mass M / (2n)) the two ring neighbours give
// 4 k sin^2(pi/n), the spoke to p (horizontal) k, the spoke to v k r^2 / (r^2 + H^2).
// L is the angular momentum about the pivot along the symmetry axis (v -> p), I3 omega3: the
// rigid heavy symmetric top keeps it exactly whatever gravity does to the tilt, whereas |L| and
// L_z also change once the lost spin lets the top fall (at h = 1e-3, |L| gives 29.7).
TEST_CASE("implicit Euler's spin loss on the top: (L0/L)^2 - 1 within 10 % of 2 h omega^2 t (1 + h^2 Omega^2 / 2)") {
    const TopParams p;  // omega = 100 rad/s, the lesson top
    auto c = hooke::test::compiled(make_top(p));
    const double omega = p.omega, t = 0.5;
    const double pi_n = std::numbers::pi / p.n, r2 = p.radius * p.radius;
    const double ring_mass = p.mass / (2 * p.n);
    const double Omega2 = p.k * (4 * std::sin(pi_n) * std::sin(pi_n) + 1 + r2 / (r2 + p.height * p.height)) / ring_mass;
    const long ip = c.model.role_axis, iv = c.model.role_pivot;
    REQUIRE(ip >= 0);
    REQUIRE(iv >= 0);
    auto axial = [&](const State& s) {
        const Vec3 L = compute_diagnostics(c.model, s).angular_momentum;
        Vec3 a{};
        for (int k = 0; k < 3; ++k) a[k] = s.x[3 * ip + k] - s.x[3 * iv + k];
        return hooke::dot(L, a) / norm(a);
    };
    const double L0 = axial(c.state);
    for (double h : {2.5e-4, 1e-3}) {
        CAPTURE(h);
        const State s = run(c, "implicit_euler", h, t);
        const double L = axial(s);
        const double derived = 2 * h * omega * omega * t * (1 + h * h * Omega2 / 2);
        const double physics_md = 2 * h * omega * omega * t;  // PHYSICS.md 4 (soft-spring limit)
        CAPTURE(physics_md);
        CHECK((L0 / L) * (L0 / L) - 1 == doctest::Approx(derived).epsilon(0.10));
    }
}

// The same law on its simplest case, a single particle on a spring around a pinned anchor (no
// gravity), started in the exact circular orbit: Omega^2 = k / m.
TEST_CASE("implicit Euler's spin loss on a single rotor matches 2 h omega^2 t (1 + h^2 Omega^2 / 2) within 1 %") {
    const double k = 1e6, m = 1.0 / 24, w = 100, L0len = 0.5;
    const double R = k * L0len / (k - m * w * w);  // k (R - L0) = m w^2 R
    SceneSpec spec;
    spec.gravity = {0, 0, 0};
    spec.particles = {ParticleSpec{"a", {0, 0, 0}, {}, 1, true}, ParticleSpec{"m", {R, 0, 0}, {0, w * R, 0}, m, false}};
    spec.springs = {SpringSpec{0, 1, k, 0, L0len, {}}};
    auto c = hooke::test::compiled(spec);
    const double L0 = compute_diagnostics(c.model, c.state).angular_momentum[2];
    for (double h : {2.5e-4, 1e-3}) {
        CAPTURE(h);
        const State s = run(c, "implicit_euler", h, 0.5);
        const double L = compute_diagnostics(c.model, s).angular_momentum[2];
        CHECK((L0 / L) * (L0 / L) - 1 == doctest::Approx(2 * h * w * w * 0.5 * (1 + h * h * k / m / 2)).epsilon(0.01));
    }
}

TEST_CASE("L_z is kept to 1e-12 by symplectic Euler and Verlet, to 1e-10 by implicit midpoint") {
    auto c = hooke::test::compiled(make_top({}));
    const double lz0 = compute_diagnostics(c.model, c.state).angular_momentum[2];
    for (auto [name, tol] : {std::pair{"symplectic_euler", 1e-12}, std::pair{"verlet", 1e-12},
                             std::pair{"implicit_midpoint", 1e-10}}) {
        const std::string who = name;
        CAPTURE(who);
        // dt = 1e-4: inside symplectic Euler's and Verlet's limit 2 / omega_max = 2.1e-4 s.
        const State s = run(c, name, 1e-4, 0.25);
        const double lz = compute_diagnostics(c.model, s).angular_momentum[2];
        CHECK(std::fabs(lz - lz0) <= tol * std::fabs(lz0));
    }
}

TEST_CASE("flexible vs rigid: the orientation difference after 2 s falls >= 5x from k = 1e5 to 1e6") {
    auto angle_after = [](SceneSpec spec, double k) {
        for (auto& s : spec.springs) s.k = k;
        auto c = hooke::test::compiled(spec);
        const double dt = 0.5 * advise(c.model, c.state).find("rk4")->stable_dt;
        const State s = run(c, "rk4", dt, 2.0);
        RigidBody body(c.model, c.state);
        body.advance_to(s.t);
        std::vector<double> rx(3 * c.model.n);
        body.positions(rx.data());
        return orientation_difference_deg(c.model, s.x.data(), rx.data());
    };
    TopParams unbalanced;
    unbalanced.unbalance = 2;
    for (auto [label, spec] : {std::pair{"cube", make_cube({})}, std::pair{"unbalanced top", make_top(unbalanced)}}) {
        const std::string which = label;
        CAPTURE(which);
        const double a5 = angle_after(spec, 1e5), a6 = angle_after(spec, 1e6);
        CAPTURE(a5);
        CAPTURE(a6);
        CHECK(a5 / a6 >= 5);
    }
}
