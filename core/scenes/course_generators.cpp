// Presets of the course lessons 09..14 (mass on a spring, pendulums, Euler's energy gain, the
// chain, the tennis racket, the incline). As in generators.cpp the builders may use sin/cos: the
// lessons store the explicit coordinates they produce.
#include <numbers>
#include <cmath>
#include <string>

#include "hooke/generators.hpp"

namespace hooke {

namespace {

constexpr double kG = 9.81;

std::string id_of(const char* prefix, int i) { return std::string(prefix) + std::to_string(i); }

/// The cube lesson's release angle: its centre of mass starts acos(1/sqrt 3) = 54.7356 deg from the vertical.
double cube_release_angle() { return std::acos(1 / std::sqrt(3.0)); }

}  // namespace

SceneSpec make_spring(const SpringParams& p) {
    SceneSpec s;
    s.name = "mass on a spring";
    s.description = "Four masses on springs: undamped, underdamped, critically damped and overdamped.";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    const double zetas[4] = {0.0, p.zeta, 1.0, 2.0};
    const double sag = p.mass * kG / p.k;  // equilibrium stretch under gravity [m]
    for (int i = 0; i < 4; ++i) {
        const double x = 0.5 * i;
        s.particles.push_back({id_of("a", i), {x, 0, 0}, {0, 0, 0}, p.mass, true});
        s.particles.push_back({id_of("m", i), {x, 0, -(p.length + sag + p.stretch)}, {0, 0, 0}, p.mass, false});
        const double c = 2 * zetas[i] * std::sqrt(p.k * p.mass);
        s.springs.push_back({std::size_t(2 * i), std::size_t(2 * i + 1), p.k, c, p.length, {}});
    }
    return s;
}

SceneSpec make_pendulum(const PendulumParams& p) {
    SceneSpec s;
    s.name = "simple pendulums";
    s.description = "Four point masses on stiff rods released from 10, 30, 54.7 and 90 degrees.";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    const double angles[4] = {10 * std::numbers::pi / 180, 30 * std::numbers::pi / 180, cube_release_angle(), 90 * std::numbers::pi / 180};
    for (int i = 0; i < 4; ++i) {
        const double y = 0.4 * i;
        const double r = p.length + p.mass * kG * std::cos(angles[i]) / p.k;
        s.particles.push_back({id_of("o", i), {0, y, 0}, {0, 0, 0}, p.mass, true});
        s.particles.push_back({id_of("b", i), {r * std::sin(angles[i]), y, -r * std::cos(angles[i])}, {0, 0, 0}, p.mass, false});
        s.springs.push_back({std::size_t(2 * i), std::size_t(2 * i + 1), p.k, 0.0, p.length, {}});
    }
    return s;
}

SceneSpec make_oscillator(const OscillatorParams& p) {
    SceneSpec s;
    s.name = "one spring, explicit Euler";
    s.description = "A mass on a horizontal spring without gravity or damping, integrated with explicit Euler.";
    s.integrator = {"explicit_euler", p.dt, {}, {}, {}};
    s.gravity = {0, 0, 0};
    s.particles.push_back({"a", {0, 0, 0}, {0, 0, 0}, p.mass, true});
    s.particles.push_back({"m", {p.length + p.stretch, 0, 0}, {0, 0, 0}, p.mass, false});
    s.springs.push_back({0, 1, p.k, 0.0, p.length, {}});
    return s;
}

SceneSpec make_chain(const ChainParams& p) {
    SceneSpec s;
    s.name = "chain of coupled oscillators";
    s.description = "Masses joined by springs between two walls, with a pulse travelling along them.";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    s.gravity = {0, 0, 0};
    // Travelling pulse u(x - c t): displacement u_i = A exp(-((i - i0) / w)^2), velocity -c du/dx.
    const double c = p.spacing * std::sqrt(p.k / p.mass);
    s.particles.push_back({"left", {0, 0, 0}, {0, 0, 0}, p.mass, true});
    for (int i = 1; i <= p.n; ++i) {
        const double q = (i - p.centre) / p.width;
        const double u = p.pulse * std::exp(-q * q);
        const double v = c * 2 * q / (p.width * p.spacing) * u;
        s.particles.push_back({id_of("c", i), {i * p.spacing + u, 0, 0}, {v, 0, 0}, p.mass, false});
    }
    s.particles.push_back({"right", {(p.n + 1) * p.spacing, 0, 0}, {0, 0, 0}, p.mass, true});
    for (int i = 0; i <= p.n; ++i) s.springs.push_back({std::size_t(i), std::size_t(i + 1), p.k, 0.0, p.spacing, {}});
    return s;
}

SceneSpec make_racket(const RacketParams& p) {
    SceneSpec s;
    s.name = "tennis racket";
    s.description = "Three boxes with three unequal moments, spun about each principal axis, without gravity.";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    s.gravity = {0, 0, 0};
    for (int body = 1; body <= 3; ++body) {
        SceneSpec b;
        b.gravity = {0, 0, 0};
        const double y0 = 1.5 * (body - 2);
        std::string prefix = std::to_string(body);  // "s1_" (appended: GCC 12 -Wrestrict misfires on "s" + string)
        prefix.insert(prefix.begin(), 's');
        prefix += '_';
        for (int i = 0; i < 8; ++i) {
            const Vec3 x{(i & 1 ? 0.5 : -0.5) * p.a, y0 + (i & 2 ? 0.5 : -0.5) * p.b, (i & 4 ? 0.5 : -0.5) * p.c};
            b.particles.push_back({prefix + std::to_string(i), x, {0, 0, 0}, p.mass / 8, false});
        }
        for (std::size_t i = 0; i < 8; ++i)
            for (std::size_t j = i + 1; j < 8; ++j) b.springs.push_back({i, j, p.k, 0.0, std::nullopt, {}});
        const double eps = body == 2 ? p.perturbation : p.wobble;
        Vec3 w{eps * p.omega, eps * p.omega, eps * p.omega};
        w[std::size_t(body - 1)] = p.omega;
        start_in_rigid_motion(b, {0, y0, 0}, {0, 0, 0}, w);
        const std::size_t base = s.particles.size();
        for (auto& q : b.particles) s.particles.push_back(q);
        for (auto sp : b.springs) {
            sp.a += base;
            sp.b += base;
            s.springs.push_back(sp);
        }
    }
    return s;
}

SceneSpec make_incline(const InclineParams& p) {
    SceneSpec s;
    s.name = "block on an incline";
    s.description = "A box of point masses on a tilted plane with friction: it sticks or it slides.";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    const double th = p.angle_deg * std::numbers::pi / 180;
    const Vec3 n{std::sin(th), 0, std::cos(th)}, down{std::cos(th), 0, -std::sin(th)}, side{0, 1, 0};
    PlaneSpec plane;
    plane.normal = n;
    plane.reach = 0.05;
    plane.strength = 1e-3;
    plane.friction = p.friction;
    plane.damping = 2.0;
    s.planes.push_back(plane);
    // A stop across the slope, `stop` metres downhill of the box, facing uphill: the box slides
    // into it and stays in view instead of running away down the infinite plane.
    PlaneSpec wall = plane;
    wall.normal = {-down[0], -down[1], -down[2]};
    wall.point = {p.stop * down[0], p.stop * down[1], p.stop * down[2]};
    wall.friction = 0;
    s.planes.push_back(wall);
    // The four bottom corners share the normal load M g cos(theta):
    // K (1/d^2 - 1/Delta^2) = M g cos(theta) / 4.
    const double load = p.mass * kG * std::cos(th) / 4;
    const double d = 1 / std::sqrt(load / plane.strength + 1 / (plane.reach * plane.reach));
    for (int i = 0; i < 8; ++i) {
        const double u = (i & 1 ? 0.5 : -0.5) * p.size, w = (i & 2 ? 0.5 : -0.5) * p.size, h = d + (i & 4 ? p.height : 0.0);
        Vec3 x;
        for (int c = 0; c < 3; ++c) x[std::size_t(c)] = u * down[std::size_t(c)] + w * side[std::size_t(c)] + h * n[std::size_t(c)];
        s.particles.push_back({id_of("q", i), x, {0, 0, 0}, p.mass / 8, false});
    }
    for (std::size_t i = 0; i < 8; ++i)
        for (std::size_t j = i + 1; j < 8; ++j) s.springs.push_back({i, j, p.k, p.c, std::nullopt, {}});
    return s;
}

}  // namespace hooke
