// The step limit of the constraint integrators (constraint_advice.hpp). The springs made
// constraints have no frequency left; what the method integrates explicitly is the soft springs
// (velocity Verlet on them: h omega < 2 for rattle, the triple jump's smaller interval for rattle4),
// plane contact (penalty forces) and the body's rotation, which a rotating mode sees added to its
// own frequency (as in the advisor's omega_step), and which SHAKE follows along the start-of-step
// directions only while each constraint turns less than about a radian per step (kTurn below).
#include "diagnostics/constraint_advice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Dense>

#include "hooke/constraints.hpp"

namespace hooke::detail {

namespace {

constexpr double kTurn = 0.8;  // rad of body rotation per (sub)step SHAKE is trusted with

/// Largest eigenfrequency of M^-1 K over the free particles, K from the springs with use[s] set
/// (stretch stiffness along the current directions); power iteration from a fixed start vector.
double omega_of(const Model& m, const State& s, const std::vector<std::uint8_t>& use) {
    const std::size_t nf = m.n_free, ns = m.n_springs();
    bool any = false;
    for (std::size_t k = 0; k < ns; ++k) any = any || use[k];
    if (nf == 0 || !any) return 0;
    std::vector<double> n_dir(3 * ns, 0.0), inv_sqrt_m(nf);
    for (std::size_t p = 0; p < nf; ++p) inv_sqrt_m[p] = 1.0 / std::sqrt(m.mass[p]);
    for (std::size_t k = 0; k < ns; ++k) {
        const std::size_t i = 3 * std::size_t(m.spring_a[k]), j = 3 * std::size_t(m.spring_b[k]);
        const double u[3] = {s.x[j] - s.x[i], s.x[j + 1] - s.x[i + 1], s.x[j + 2] - s.x[i + 2]};
        const double len = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        for (int c = 0; c < 3; ++c) n_dir[3 * k + c] = len > 0 ? u[c] / len : 0.0;
    }
    std::vector<double> z(3 * nf), y(3 * nf);
    std::uint64_t seed = 0x9e3779b97f4a7c15ull;
    for (double& e : z) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        e = double(seed >> 11) / double(1ull << 53) - 0.5;
    }
    auto norm = [](const std::vector<double>& a) {
        double q = 0;
        for (double e : a) q += e * e;
        return std::sqrt(q);
    };
    const double z0 = norm(z);
    for (double& e : z) e /= z0;
    double lambda = 0;
    for (int it = 0; it < 5000; ++it) {
        std::fill(y.begin(), y.end(), 0.0);
        for (std::size_t k = 0; k < ns; ++k) {
            if (!use[k]) continue;
            const std::size_t i = m.spring_a[k], j = m.spring_b[k];
            const double* n = &n_dir[3 * k];
            double d = 0;
            for (int c = 0; c < 3; ++c) {
                const double ui = i < nf ? z[3 * i + c] * inv_sqrt_m[i] : 0.0;
                const double uj = j < nf ? z[3 * j + c] * inv_sqrt_m[j] : 0.0;
                d += n[c] * (uj - ui);
            }
            d *= m.spring_k[k];
            for (int c = 0; c < 3; ++c) {
                if (i < nf) y[3 * i + c] -= d * n[c] * inv_sqrt_m[i];
                if (j < nf) y[3 * j + c] += d * n[c] * inv_sqrt_m[j];
            }
        }
        double next = 0;
        for (std::size_t q = 0; q < z.size(); ++q) next += z[q] * y[q];  // y = M^-1/2 K M^-1/2 z
        const double yn = norm(y);
        if (yn == 0) break;
        for (std::size_t q = 0; q < z.size(); ++q) z[q] = y[q] / yn;
        const bool done = it > 10 && std::fabs(next - lambda) <= 1e-10 * std::fabs(next);
        lambda = next;
        if (done) break;
    }
    return std::sqrt(std::max(lambda, 0.0));
}

double rotation_rate(const Model& m, const State& s) {
    const std::size_t nf = m.n_free;
    double mass = 0, c[3] = {0, 0, 0}, vc[3] = {0, 0, 0};
    for (std::size_t p = 0; p < nf; ++p) {
        mass += m.mass[p];
        for (int k = 0; k < 3; ++k) {
            c[k] += m.mass[p] * s.x[3 * p + k];
            vc[k] += m.mass[p] * s.v[3 * p + k];
        }
    }
    if (!(mass > 0)) return 0;
    for (int k = 0; k < 3; ++k) {
        c[k] /= mass;
        vc[k] /= mass;
    }
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    Eigen::Vector3d L = Eigen::Vector3d::Zero();
    for (std::size_t p = 0; p < nf; ++p) {
        const Eigen::Vector3d r(s.x[3 * p] - c[0], s.x[3 * p + 1] - c[1], s.x[3 * p + 2] - c[2]);
        const Eigen::Vector3d u(s.v[3 * p] - vc[0], s.v[3 * p + 1] - vc[1], s.v[3 * p + 2] - vc[2]);
        inertia += m.mass[p] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
        L += m.mass[p] * r.cross(u);
    }
    // Pseudo-inverse: a collinear body has no rotation about its own axis.
    const Eigen::Vector3d w = inertia.completeOrthogonalDecomposition().solve(L);
    return w.norm();
}

}  // namespace

ConstraintMotion constraint_motion(const Model& m, const State& s, std::string_view) {
    ConstraintMotion r;
    auto use = select_constraints(m.integrator.constraints, m.spring_k, m.spring_rigid);
    for (auto& u : use) {
        r.constraints += u;
        u = !u;
    }
    r.omega_soft = omega_of(m, s, use);
    for (const auto& pl : m.planes) {
        for (std::size_t p = 0; p < m.n_free; ++p) {
            const double* x = &s.x[3 * p];
            const double d = (x[0] - pl.point[0]) * pl.normal[0] + (x[1] - pl.point[1]) * pl.normal[1] +
                             (x[2] - pl.point[2]) * pl.normal[2];
            if (d < pl.reach && d > 0) r.omega_contact = std::max(r.omega_contact, std::sqrt(2 * pl.strength / (m.mass[p] * d * d * d)));
        }
    }
    r.omega_body = rotation_rate(m, s);
    r.omega_step = std::hypot(r.omega_soft, r.omega_contact) + r.omega_body;
    return r;
}

void constraint_limit(const Model& m, const State& s, double omega_max, StabilityReport::Limit& l) {
    const ConstraintMotion c = constraint_motion(m, s, l.integrator);
    const double z = stability_limit(l.integrator, 0.0);  // undamped: the soft springs' dashpots only help
    // SHAKE corrects along the start-of-step directions, and its equations lose their solution when
    // a constraint turns too far in one (sub)step: measured on the lesson top (spin 100 rad/s), rattle
    // converges at 0.8 rad per step and fails at 1.0 (rattle4 likewise on its largest substep,
    // |w0| h = 1.70 h). The limit keeps every substep's turn within kTurn.
    const double max_weight = l.integrator == "rattle4" ? (std::cbrt(2.0) / (2.0 - std::cbrt(2.0))) : 1.0;
    const double dt_linear = c.omega_step > 0 ? z / c.omega_step : std::numeric_limits<double>::infinity();
    const double dt_turn = c.omega_body > 0 ? kTurn / (max_weight * c.omega_body) : std::numeric_limits<double>::infinity();
    l.stable_dt = std::min(dt_linear, dt_turn);
    l.h_omega = std::isfinite(l.stable_dt) && omega_max > 0 ? l.stable_dt * omega_max : std::numeric_limits<double>::infinity();
    char buf[480];
    std::snprintf(buf, sizeof buf,
                  "%s's limit is on the fastest motion its %zu constraints leave: soft springs %.4g rad/s, "
                  "contact %.4g rad/s, body rotation %.4g rad/s (h*omega_step < %.3g with omega_step = %.4g rad/s, "
                  "and at most %.2g rad of turn per substep: dt <= %.3g s), not the rigid springs' omega_max = %.4g rad/s",
                  l.label.c_str(), c.constraints, c.omega_soft, c.omega_contact, c.omega_body, z, c.omega_step, kTurn,
                  dt_turn, omega_max);
    l.note = buf;
}

}  // namespace hooke::detail
