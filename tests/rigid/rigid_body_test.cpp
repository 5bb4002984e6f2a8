// Rigid-body reference against the closed forms of PHYSICS.md section 6.
#include <cmath>
#include <doctest/doctest.h>
#include <numbers>

#include "support/accuracy.hpp"
#include "hooke/theory.hpp"

using namespace hooke;
using hooke::test::compiled;

// The closed forms themselves are checked against PHYSICS.md's tables in tests/sim (cube_test, top_test).

TEST_CASE("rigid cube pendulum: period 2.555220 s within 1e-7 relative, E held to 1e-10") {
    auto c = compiled(make_cube({}));
    RigidBody body(c.model, c.state);
    CHECK(body.pinned());
    CHECK(body.mass() == doctest::Approx(1.0));
    // About the vertex: I_v = M b^2 [[1, -1/4, -1/4], [-1/4, 1, -1/4], [-1/4, -1/4, 1]] (PHYSICS 6)
    // up to the signs of the off-diagonals, which depend on the octant the cube occupies.
    const Mat3& I = body.inertia_body();
    for (int i = 0; i < 3; ++i) {
        CHECK(I[4 * i] == doctest::Approx(1.0).epsilon(1e-12));
        for (int j = 0; j < 3; ++j)
            if (i != j) CHECK(std::fabs(I[3 * i + j]) == doctest::Approx(0.25).epsilon(1e-12));
    }
    // The swing axis: the gravity torque's direction at release, (com - pivot) x g.
    const Vec3 com = body.com(), piv = body.origin();
    Vec3 axis = hooke::cross({com[0] - piv[0], com[1] - piv[1], com[2] - piv[2]}, c.model.gravity);
    const double na = std::sqrt(hooke::dot(axis, axis));
    for (double& a : axis) a /= na;
    auto swing_rate = [&](const RigidBody& b) { return hooke::dot(b.omega_world(), axis); };
    const auto t = hooke::test::crossings(body, swing_rate, 2, 0.01, 0.05);
    const double theta0 = std::acos(-(com[2] - piv[2]) / std::sqrt(3.0 / 4));
    const double T_theory = theory::pendulum_period(1.25, 9.81 * std::sqrt(3.0) / 2, theta0);
    CHECK(std::fabs(t[1] / T_theory - 1) < 1e-7);
    CHECK(std::fabs(t[1] / 2.555220 - 1) < 1e-6);   // the table's 7 digits
    CHECK(std::fabs(2 * t[0] / T_theory - 1) < 1e-7);  // half period: the other turning point
    const double e0 = body.energy();
    body.advance_to(10.0);
    CHECK(std::fabs(body.energy() - e0) < 1e-10 * std::fabs(e0));
    // The motion stays planar: no angular velocity off the swing axis (isotropic I_c).
    const Vec3 w = body.omega_world();
    CHECK(std::fabs(hooke::dot(w, w) - std::pow(hooke::dot(w, axis), 2)) < 1e-16 + 1e-12 * hooke::dot(w, w));
}

TEST_CASE("rigid top: nutation period and mean precession within 1e-6 of theory, E and L_z to 1e-10") {
    const double deg = std::numbers::pi / 180;
    for (double omega : {100.0, 50.0}) {
        CAPTURE(omega);
        TopParams p;
        p.omega = omega;
        auto c = compiled(make_top(p));
        RigidBody body(c.model, c.state);
        // The symmetry axis: from the vertex (pivot role) to the axis particle (axis role).
        const long iv = c.model.role_pivot, ip = c.model.role_axis;
        REQUIRE(iv >= 0);
        REQUIRE(ip >= 0);
        Vec3 a0{};
        for (int d = 0; d < 3; ++d) a0[d] = c.state.x[3 * ip + d] - c.state.x[3 * iv + d];
        const double na = std::sqrt(hooke::dot(a0, a0));
        for (double& a : a0) a /= na;
        auto axis_of = [&](const RigidBody& b) { return hooke::test::mat_vec(b.rotation(), a0); };
        // u = cos(theta) = axis_z; its rate (w x axis)_z vanishes at the nutation's turning points.
        auto u_rate = [&](const RigidBody& b) { return hooke::cross(b.omega_world(), axis_of(b))[2]; };
        const auto t = hooke::test::crossings(body, u_rate, 2, 0.01, 0.01);
        const theory::TopMotion th = theory::symmetric_top(0.8125, 0.125, 0.75 * 9.81, 30 * deg, omega, 0);
        CHECK(std::fabs(t[1] / th.nutation_period - 1) < 1e-6);
        // Precession over exactly one nutation period.
        RigidBody b = body;
        b.advance_to(t[1]);
        const Vec3 ax = axis_of(b);
        const double phi0 = std::atan2(a0[1], a0[0]);
        const double phi = std::atan2(ax[1], ax[0]);
        CHECK(std::fabs((phi - phi0) / t[1] / th.mean_precession - 1) < 1e-6);
        // Largest tilt at the half period.
        RigidBody h = body;
        h.advance_to(t[0]);
        CHECK(std::acos(axis_of(h)[2]) / deg == doctest::Approx(th.theta_max / deg).epsilon(1e-7));
        // Invariants over 10 s.
        const double e0 = body.energy();
        const double lz0 = body.angular_momentum()[2];
        body.advance_to(10.0);
        CHECK(std::fabs(body.energy() - e0) < 1e-10 * std::fabs(e0));
        CHECK(std::fabs(body.angular_momentum()[2] - lz0) < 1e-10 * std::fabs(lz0));
    }
}

TEST_CASE("free flight: the centre of mass follows the parabola, rotation is torque-free") {
    TopParams p;
    p.pinned = false;
    auto c = compiled(make_top(p));
    RigidBody body(c.model, c.state);
    CHECK_FALSE(body.pinned());
    const Vec3 c0 = body.com(), v0 = body.com_velocity();
    const Vec3 L0 = body.angular_momentum();
    body.advance_to(1.5);
    for (int d = 0; d < 3; ++d) {
        const double expect = c0[d] + v0[d] * 1.5 + 0.5 * c.model.gravity[d] * 1.5 * 1.5;
        CHECK(body.com()[d] == doctest::Approx(expect).epsilon(1e-10));
        CHECK(body.angular_momentum()[d] == doctest::Approx(L0[d]).epsilon(1e-10));
    }
}

TEST_CASE("predicted particles move rigidly: pairwise distances and the Kabsch angle") {
    auto c = compiled(make_cube({}));
    RigidBody body(c.model, c.state);
    body.advance_to(0.7);
    const State s = body.predicted_state();
    for (std::size_t i = 0; i < c.model.n; ++i)
        for (std::size_t j = i + 1; j < c.model.n; ++j) {
            double d0 = 0, d1 = 0;
            for (int d = 0; d < 3; ++d) {
                d0 += std::pow(c.state.x[3 * i + d] - c.state.x[3 * j + d], 2);
                d1 += std::pow(s.x[3 * i + d] - s.x[3 * j + d], 2);
            }
            CHECK(std::sqrt(d1) == doctest::Approx(std::sqrt(d0)).epsilon(1e-12));
        }
    // Kabsch recovers the rotation angle of the quaternion: 2 acos(|q_w|).
    const auto q = body.quaternion();
    const double angle = 2 * std::acos(std::min(1.0, std::fabs(q[0]))) * 180 / std::numbers::pi;
    CHECK(orientation_difference_deg(c.model, c.state.x.data(), s.x.data()) ==
          doctest::Approx(angle).epsilon(1e-9));
    CHECK(orientation_difference_deg(c.model, s.x.data(), s.x.data()) < 1e-9);
}

TEST_CASE("bodies the reference cannot follow are refused with a reason") {
    SceneSpec spec;
    spec.particles = {ParticleSpec{"a", {0, 0, 0}, {0, 0, 0}, 1, true}, ParticleSpec{"b", {1, 0, 0}, {}, 1, false}};
    spec.springs = {SpringSpec{0, 1, 1e3, 0, std::nullopt, {}}};
    auto c = compiled(spec);
    CHECK_THROWS_WITH_AS(RigidBody(c.model, c.state), doctest::Contains("collinear"), std::invalid_argument);
}
