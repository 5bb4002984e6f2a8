// See plain_top.hpp. Deliberately straightforward: what a careful student writes in an afternoon.
#include "peers/plain_top.hpp"

#include <cmath>

namespace peer {

namespace {
Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/// Accelerations of every particle for positions pos and velocities vel.
void accelerations(const PlainModel& m, const std::vector<Vec3>& pos, const std::vector<Vec3>& vel,
                   std::vector<Vec3>& acc) {
    std::vector<Vec3> force(m.particles.size());
    for (const Spring& s : m.springs) {
        const Vec3 d = pos[s.b] - pos[s.a];
        const double len = std::sqrt(dot(d, d));
        const Vec3 n = (1.0 / len) * d;
        const double f = s.k * (len - s.rest) + s.c * dot(vel[s.b] - vel[s.a], n);
        force[s.a] = force[s.a] + f * n;
        force[s.b] = force[s.b] - f * n;
    }
    acc.resize(m.particles.size());
    for (std::size_t i = 0; i < m.particles.size(); ++i)
        acc[i] = m.particles[i].pinned ? Vec3{} : (1.0 / m.particles[i].mass) * force[i] + m.gravity;
}
}  // namespace

PlainModel from_scene(const hooke::SceneSpec& spec) {
    PlainModel m;
    for (const auto& p : spec.particles)
        m.particles.push_back({{p.x[0], p.x[1], p.x[2]}, p.pinned ? Vec3{} : Vec3{p.v[0], p.v[1], p.v[2]}, p.m, p.pinned});
    for (const auto& s : spec.springs) {
        const Vec3 d = m.particles[s.b].pos - m.particles[s.a].pos;
        m.springs.push_back({int(s.a), int(s.b), s.k, s.c, s.rest ? *s.rest : std::sqrt(dot(d, d))});
    }
    m.gravity = {spec.gravity[0], spec.gravity[1], spec.gravity[2]};
    return m;
}

void step_rk4(PlainModel& m, double dt) {
    const std::size_t n = m.particles.size();
    std::vector<Vec3> x0(n), v0(n), x(n), v(n), a1, a2, a3, a4, v2(n), v3(n);
    for (std::size_t i = 0; i < n; ++i) {
        x0[i] = m.particles[i].pos;
        v0[i] = m.particles[i].vel;
    }
    accelerations(m, x0, v0, a1);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = x0[i] + (0.5 * dt) * v0[i];
        v[i] = v0[i] + (0.5 * dt) * a1[i];
    }
    v2 = v;
    accelerations(m, x, v, a2);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = x0[i] + (0.5 * dt) * v2[i];
        v[i] = v0[i] + (0.5 * dt) * a2[i];
    }
    v3 = v;
    accelerations(m, x, v, a3);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = x0[i] + dt * v3[i];
        v[i] = v0[i] + dt * a3[i];
    }
    accelerations(m, x, v, a4);
    for (std::size_t i = 0; i < n; ++i) {
        if (m.particles[i].pinned) continue;
        m.particles[i].pos = x0[i] + (dt / 6) * (v0[i] + 2.0 * v2[i] + 2.0 * v3[i] + v[i]);
        m.particles[i].vel = v0[i] + (dt / 6) * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
}

void step_verlet(PlainModel& m, double dt) {
    const std::size_t n = m.particles.size();
    std::vector<Vec3> x(n), v(n), a;
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = m.particles[i].pos;
        v[i] = m.particles[i].vel;
    }
    accelerations(m, x, v, a);  // a student recomputes the start force every step
    for (std::size_t i = 0; i < n; ++i) {
        if (m.particles[i].pinned) continue;
        v[i] = v[i] + (0.5 * dt) * a[i];
        x[i] = x[i] + dt * v[i];
    }
    accelerations(m, x, v, a);
    for (std::size_t i = 0; i < n; ++i) {
        if (m.particles[i].pinned) continue;
        m.particles[i].pos = x[i];
        m.particles[i].vel = v[i] + (0.5 * dt) * a[i];
    }
}

}  // namespace peer
