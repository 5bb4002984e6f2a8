// Lesson presets (PHYSICS.md section 5). Builders may use sin/cos: lessons store the explicit
// coordinates they produce, so no transcendental function runs in a simulation.
#include "hooke/generators.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "hooke/vec3.hpp"

namespace hooke {

namespace {

std::string id_of(const char* prefix, int i) { return std::string(prefix) + std::to_string(i); }

/// Rotation about the y axis by angle a: (x, y, z) -> (x cos a + z sin a, y, -x sin a + z cos a).
Vec3 rotate_y(const Vec3& p, double a) {
    const double c = std::cos(a), s = std::sin(a);
    return {c * p[0] + s * p[2], p[1], -s * p[0] + c * p[2]};
}

void add_spring(SceneSpec& s, std::size_t a, std::size_t b, double k, double c) { s.springs.push_back({a, b, k, c, std::nullopt, {}}); }

/// The presets' floor: z = 0 facing up, reach 0.05 m, strength 1e-3 N m^2, normal damping 2 kg/s.
PlaneSpec preset_floor(double friction) {
    PlaneSpec floor;
    floor.reach = 0.05;
    floor.strength = 1e-3;
    floor.friction = friction;
    floor.damping = 2.0;
    return floor;
}

}  // namespace

SceneSpec make_cube(const CubeParams& p) {
    SceneSpec s;
    const int L = p.lattice;
    s.name = L == 1 ? "cube pendulum" : "lattice cube pendulum";
    s.description = "Unit cube of point masses and springs hanging from a pinned corner (paper 5.1).";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    if (L == 1) {
        // p0..p3: top face in order, p4..p7 directly below (PHYSICS.md 5).
        const double b = p.size;
        const Vec3 corners[8] = {{0, 0, 0}, {b, 0, 0}, {b, b, 0}, {0, b, 0}, {0, 0, -b}, {b, 0, -b}, {b, b, -b}, {0, b, -b}};
        for (int i = 0; i < 8; ++i) s.particles.push_back({id_of("p", i), corners[i], {0, 0, 0}, p.mass / 8, p.pinned && i == 0});
        for (std::size_t i = 0; i < 8; ++i)
            for (std::size_t j = i + 1; j < 8; ++j) add_spring(s, i, j, p.k, p.c);
        return s;
    }
    // (L+1)^3 equal masses on a lattice; springs join lattice neighbours along edges, face and body
    // diagonals of every cell, which makes the lattice rigid.
    const double h = p.size / L;
    const int m = L + 1;
    auto index = [m](int i, int j, int k) { return std::size_t((i * m + j) * m + k); };
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j)
            for (int k = 0; k < m; ++k) {
                char id[48];
                std::snprintf(id, sizeof id, "q%d_%d_%d", i, j, k);
                s.particles.push_back({id, {i * h, j * h, -k * h}, {0, 0, 0}, p.mass / (m * m * m), p.pinned && i == 0 && j == 0 && k == 0});
            }
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j)
            for (int k = 0; k < m; ++k)
                for (int di = -1; di <= 1; ++di)
                    for (int dj = -1; dj <= 1; ++dj)
                        for (int dk = -1; dk <= 1; ++dk) {
                            const int a = i + di, b = j + dj, c = k + dk;
                            if (a < 0 || b < 0 || c < 0 || a >= m || b >= m || c >= m) continue;
                            if (index(a, b, c) <= index(i, j, k)) continue;  // each pair once
                            add_spring(s, index(i, j, k), index(a, b, c), p.k, p.c);
                        }
    return s;
}

SceneSpec make_top(const TopParams& p, EquilibriumReport* report) {
    SceneSpec s;
    s.name = "top";
    s.description = "Spinning top: vertex v, axis particle p, a ring of point masses (paper 5.2).";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    const double a = p.tilt_deg * std::numbers::pi / 180;
    const Vec3 spin_axis{0, 0, p.omega};
    const Vec3 precession{0, 0, p.precession};
    // Positions and spin velocities in the upright frame, then tilted by delta about y; the
    // initial precession (about the vertical z axis) is added after the tilt.
    auto place = [&](const std::string& id, const Vec3& x0, double m, bool pinned) {
        const Vec3 v0 = cross(spin_axis, x0);
        const Vec3 x = rotate_y(x0, a);
        Vec3 v = rotate_y(v0, a);
        const Vec3 vp = cross(precession, x);
        for (int c = 0; c < 3; ++c) v[c] += vp[c];
        if (pinned) v = {0, 0, 0};
        s.particles.push_back({id, x, v, m, pinned});
    };
    // The vertex and the axis particle keep the ids of the first lesson files ("v", "p").
    const std::string& vertex_id = legacy_roles().at("pivot");
    const std::string& axis_id = legacy_roles().at("axis");
    place(vertex_id, {0, 0, 0}, p.mass / 4, p.pinned);
    place(axis_id, {0, 0, p.height}, p.mass / 4, false);
    s.roles = {{"pivot", vertex_id}, {"axis", axis_id}};
    for (int i = 0; i < p.n; ++i) {
        const double th = 2 * std::numbers::pi * i / p.n;
        const double m = p.mass / (2 * p.n) * (i == 0 ? p.unbalance : 1.0);
        place(id_of("r", i), {p.radius * std::cos(th), p.radius * std::sin(th), p.height}, m, false);
    }
    const std::size_t v = 0, ax = 1;
    for (int i = 0; i < p.n; ++i) {
        const std::size_t ri = 2 + std::size_t(i), rn = 2 + std::size_t((i + 1) % p.n);
        add_spring(s, ri, rn, p.k, p.c);  // ring neighbour
        add_spring(s, ri, ax, p.k, p.c);  // ring to axis particle
        add_spring(s, ri, v, p.k, p.c);   // ring to vertex
    }
    add_spring(s, ax, v, p.k, p.c);
    if (p.floor) {
        // Floor just below the vertex, at the resting distance of the top's full weight:
        // K (1/d^2 - 1/Delta^2) = M g  ->  d = 1 / sqrt(M g / K + 1/Delta^2).
        PlaneSpec floor = preset_floor(p.friction);
        const double d = 1.0 / std::sqrt(p.mass * 9.81 / floor.strength + 1.0 / (floor.reach * floor.reach));
        floor.point = {0, 0, -d};
        s.planes.push_back(floor);
    }
    if (p.equilibrium) {
        // Every particle moves with v = Omega x x (the vertex at the origin is at rest), Omega the
        // tilted spin plus the precession.
        const Vec3 spin = rotate_y(spin_axis, a);
        const EquilibriumReport rep = start_in_rigid_motion(s, {0, 0, 0}, {0, 0, 0}, {spin[0], spin[1], spin[2] + p.precession});
        if (report) *report = rep;
    }
    return s;
}

SceneSpec make_irregular(const IrregularParams& p, EquilibriumReport* report) {
    SceneSpec s;
    s.name = "falling irregular object";
    s.description = "An irregular convex body of point masses dropped on a floor with friction (paper figure 9).";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    // Vertices on a lumpy ellipsoid (golden-angle spiral, radius varied +-25 % by a fixed LCG
    // sequence, so the shape is irregular but reproducible). Springs join every pair of vertices
    // and each vertex to the centre particle, which makes the body rigid whatever its hull.
    std::uint32_t state = p.seed * 2654435761u + 1u;
    auto next = [&state] {
        state = state * 1664525u + 1013904223u;
        return double(state >> 8) / double(1u << 24);
    };
    const int n = p.vertices;
    const double m = p.mass / (n + 1);
    const double spin = 3.0;  // initial tumble [rad/s] about a tilted axis, so the landing is irregular
    const Vec3 w{spin * 0.6, spin * 0.8, 0};
    const Vec3 centre{0, 0, p.height};
    s.particles.push_back({"c", centre, {0, 0, 0}, m, false});
    for (int i = 0; i < n; ++i) {
        const double z = 1 - (2.0 * i + 1) / n;
        const double r = std::sqrt(1 - z * z);
        const double phi = i * std::numbers::pi * (3 - std::sqrt(5.0));
        const double rad = p.size * (0.75 + 0.5 * next());
        const Vec3 d{rad * r * std::cos(phi), rad * r * std::sin(phi) * 0.8, rad * z * 0.7};
        s.particles.push_back({id_of("u", i), {centre[0] + d[0], centre[1] + d[1], centre[2] + d[2]}, {0, 0, 0}, m, false});
    }
    // Tumble about the centre of mass (not the centre particle), so the body has no net momentum:
    // its centre of mass falls straight down.
    Vec3 com{0, 0, 0};
    for (const auto& q : s.particles)
        for (int c = 0; c < 3; ++c) com[c] += q.x[c] / (n + 1);
    for (auto& q : s.particles) q.v = cross(w, {q.x[0] - com[0], q.x[1] - com[1], q.x[2] - com[2]});
    for (std::size_t i = 1; i <= std::size_t(n); ++i) add_spring(s, 0, i, p.k, p.c);
    for (std::size_t i = 1; i <= std::size_t(n); ++i)
        for (std::size_t j = i + 1; j <= std::size_t(n); ++j) add_spring(s, i, j, p.k, p.c);
    s.planes.push_back(preset_floor(p.friction));
    if (p.equilibrium) {
        const EquilibriumReport rep = start_in_rigid_motion(s, com, {0, 0, 0}, w);
        if (report) *report = rep;
    }
    return s;
}

SceneSpec make_rope(const RopeParams& p) {
    SceneSpec s;
    s.name = "rope with a weight";
    s.description = "A chain of light particles holding a 70 kg weight, swinging from a fixed anchor (paper 4.1).";
    s.integrator = {"rk4", p.dt, {}, {}, {}};
    const double a = p.angle_deg * std::numbers::pi / 180;
    const double seg = p.length / p.links;  // rest length of each link [m]
    // Released at rest, the rope is pre-stretched to its static tension there, so it starts as a
    // swinging pendulum and not as a bouncing spring: link i carries T_i = g cos(a) (mass below it)
    // and has length seg + T_i / k.
    const double g = 9.81;
    s.particles.push_back({"anchor", {0, 0, 0}, {0, 0, 0}, p.link_mass, true});
    double r = 0;
    for (int i = 1; i <= p.links; ++i) {
        const double below = p.end_mass + p.link_mass * (p.links - i);
        r += seg + g * std::cos(a) * below / p.k;
        const bool end = i == p.links;
        s.particles.push_back({end ? std::string("weight") : id_of("l", i), {r * std::sin(a), 0, -r * std::cos(a)}, {0, 0, 0},
                               end ? p.end_mass : p.link_mass, false});
    }
    for (std::size_t i = 0; i < std::size_t(p.links); ++i) s.springs.push_back({i, i + 1, p.k, p.c, seg, {}});
    return s;
}

}  // namespace hooke
