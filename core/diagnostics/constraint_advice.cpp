// The step limit of the constraint integrators (constraint_advice.hpp). The springs made
// constraints have no frequency left; what the method integrates explicitly is the soft springs
// (velocity Verlet on them: h omega < 2 for rattle, the triple jump's smaller interval for rattle4),
// plane contact (penalty forces), the load the constraints carry and the body's rotation, which a
// rotating mode sees added to its own frequency (as in the advisor's omega_step), and which SHAKE
// follows along the start-of-step directions only while each constraint turns less than about a
// radian per step (kTurn below).
//
// The load: the force elements (gravity, soft springs, planes) pull on the constrained body, and
// the constraint forces that hold them, f_c = lambda_c r_c on b and -lambda_c r_c on a (r_c = x_b -
// x_a, G W G^T lambda = -G W f: the accelerations keep every d^2/dt^2 |r_c|^2 / 2 at zero without the
// velocity term, which the rotation rate already counts), act on a displaced body as the stiffness
// K = -sum_c lambda_c H_c, H_c = [[I, -I], [-I, I]] on (a, b) (the Hessian of g_c = (|r_c|^2 - d_c^2)
// / 2). On the motions the constraints allow (the null space of G) that is the linearised dynamics:
// for a rigid pendulum its eigenvalue is M g d / I, the small-oscillation frequency squared (a
// self-stress of redundant constraints adds nothing there: sum_c lambda_c r_c r_c^T = 0 for it), for
// a hanging chain its fastest transverse mode. omega_load = sqrt(max |eigenvalue|) of W^1/2 K W^1/2
// projected on that null space (dense, small bodies), or a Gershgorin bound of the unprojected
// matrix (large bodies: larger, so the advice stays on the safe side).
#include "diagnostics/constraint_advice.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include <Eigen/Dense>

#include "forces/forces.hpp"
#include "hooke/constraints.hpp"

namespace hooke::detail {

namespace {

constexpr double kTurn = 0.8;  // rad of body rotation per (sub)step SHAKE is trusted with

/// Largest eigenfrequency of M^-1 K over the free particles, K from the springs with use[s] set
/// (stretch stiffness along the current directions); power iteration from a fixed start vector.
/// Adds its work (spring evaluations: one pass over the springs per iteration) to `work`.
double omega_of(const Model& m, const State& s, const std::vector<std::uint8_t>& use, double& work) {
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
        work += double(ns + nf);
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


constexpr std::size_t kDenseDofs = 384;  // free coordinates up to which the load is projected exactly
constexpr double kMaddsPerUnit = 8;      // dense multiply-adds per unit of the advisor's work (one spring evaluation)

/// lambda of the constraints `cons` (spring indices) holding the force elements' load f (3 n entries,
/// the free particles' used), G W G^T lambda = -G W f, by conjugate gradients on the regularised
/// normal equations (matrix-free; from zero, so the redundant constraints' self-stress stays out).
/// Adds its work (each conjugate-gradient iteration: two passes over the constraints) to `work`.
std::vector<double> load_multipliers(const Model& m, const State& s, const std::vector<std::size_t>& cons,
                                     const std::vector<double>& f, double& work) {
    const std::size_t nc = cons.size(), n = m.n;
    std::vector<double> r(3 * nc);
    for (std::size_t c = 0; c < nc; ++c) {
        const std::size_t a = m.spring_a[cons[c]], b = m.spring_b[cons[c]];
        for (int q = 0; q < 3; ++q) r[3 * c + q] = s.x[3 * b + q] - s.x[3 * a + q];
    }
    std::vector<double> acc(3 * n);
    double dmax = 0;
    for (std::size_t c = 0; c < nc; ++c) {
        const std::size_t a = m.spring_a[cons[c]], b = m.spring_b[cons[c]];
        const double rr = r[3 * c] * r[3 * c] + r[3 * c + 1] * r[3 * c + 1] + r[3 * c + 2] * r[3 * c + 2];
        dmax = std::max(dmax, rr * (m.inv_mass[a] + m.inv_mass[b]));
    }
    const double mu = 1e-12 * dmax;
    auto apply = [&](const std::vector<double>& l, std::vector<double>& out) {  // out = (G W G^T + mu) l
        std::fill(acc.begin(), acc.end(), 0.0);
        for (std::size_t c = 0; c < nc; ++c) {
            const std::size_t a = m.spring_a[cons[c]], b = m.spring_b[cons[c]];
            for (int q = 0; q < 3; ++q) {
                acc[3 * b + q] += m.inv_mass[b] * l[c] * r[3 * c + q];
                acc[3 * a + q] -= m.inv_mass[a] * l[c] * r[3 * c + q];
            }
        }
        for (std::size_t c = 0; c < nc; ++c) {
            const std::size_t a = m.spring_a[cons[c]], b = m.spring_b[cons[c]];
            double d = 0;
            for (int q = 0; q < 3; ++q) d += r[3 * c + q] * (acc[3 * b + q] - acc[3 * a + q]);
            out[c] = d + mu * l[c];
        }
    };
    std::vector<double> rhs(nc), lambda(nc, 0.0), res(nc), p(nc), ap(nc);
    for (std::size_t c = 0; c < nc; ++c) {
        const std::size_t a = m.spring_a[cons[c]], b = m.spring_b[cons[c]];
        double d = 0;
        for (int q = 0; q < 3; ++q) d += r[3 * c + q] * (m.inv_mass[b] * f[3 * b + q] - m.inv_mass[a] * f[3 * a + q]);
        rhs[c] = -d;
    }
    auto dot = [](const std::vector<double>& x, const std::vector<double>& y) {
        double q = 0;
        for (std::size_t i = 0; i < x.size(); ++i) q += x[i] * y[i];
        return q;
    };
    res = rhs;
    p = res;
    double rr = dot(res, res);
    const double stop = 1e-24 * std::max(rr, 1e-300);
    const std::size_t max_it = std::min<std::size_t>(std::max<std::size_t>(2 * nc, 50), 400);
    for (std::size_t it = 0; it < max_it && rr > stop; ++it) {
        work += 2.0 * double(nc) + double(n);
        apply(p, ap);
        const double pap = dot(p, ap);
        if (!(pap > 0)) break;
        const double alpha = rr / pap;
        for (std::size_t c = 0; c < nc; ++c) {
            lambda[c] += alpha * p[c];
            res[c] -= alpha * ap[c];
        }
        const double next = dot(res, res);
        for (std::size_t c = 0; c < nc; ++c) p[c] = res[c] + next / rr * p[c];
        rr = next;
    }
    return lambda;
}

/// omega_load (see the head of this file): the force elements' load on the constraints `cons`.
/// Adds its work to `work`: the force evaluation, the multipliers, and on the dense path the SVD
/// and the eigenvalues (multiply-adds estimated as nc dofs^2 + 12 dofs^3, at kMaddsPerUnit each).
double load_frequency(const Model& m, const State& s, const std::vector<std::uint8_t>& constraint, bool plane_constraints,
                      bool& projected, double& work) {
    projected = false;
    const std::size_t nf = m.n_free;
    std::vector<std::size_t> cons;
    for (std::size_t k = 0; k < m.n_springs(); ++k)
        if (constraint[k] && (m.spring_a[k] < nf || m.spring_b[k] < nf)) cons.push_back(k);
    if (nf == 0 || cons.empty()) return 0;
    // The force elements: the model without its constraint springs.
    Model soft = m;
    soft.spring_a.clear();
    soft.spring_b.clear();
    soft.spring_k.clear();
    soft.spring_c.clear();
    soft.spring_rest.clear();
    soft.spring_rigid.clear();
    soft.spring_ids.clear();
    for (std::size_t k = 0; k < m.n_springs(); ++k) {
        if (constraint[k]) continue;
        soft.spring_a.push_back(m.spring_a[k]);
        soft.spring_b.push_back(m.spring_b[k]);
        soft.spring_k.push_back(m.spring_k[k]);
        soft.spring_c.push_back(m.spring_c[k]);
        soft.spring_rest.push_back(m.spring_rest[k]);
    }
    // Loads only: no dashpots, no friction (at rest they carry nothing; friction's cap needs a step).
    soft.terms.spring_damping = false;
    soft.terms.plane_friction = false;
    soft.terms.plane_damping = false;
    if (plane_constraints) {  // rattle's constraint planes: no penalty force loads the body
        soft.planes.clear();
        soft.terms.planes = false;
    }
    soft.incidence = std::make_shared<const SpringIncidence>(spring_incidence(soft));
    std::vector<double> f(3 * m.n, 0.0);
    eval_force(soft, s.x.data(), s.v.data(), 0.0, f.data());
    work += double(soft.n_springs() + m.n);
    for (std::size_t i = 3 * nf; i < 3 * m.n; ++i) f[i] = 0.0;
    const std::vector<double> lambda = load_multipliers(m, s, cons, f, work);
    const std::size_t nc = cons.size(), dofs = 3 * nf;
    if (dofs <= kDenseDofs && nc <= 4 * kDenseDofs) {
        const double d = double(dofs);
        work += (double(nc) * d * d + 12 * d * d * d) / kMaddsPerUnit;
        // B = W^1/2 K W^1/2 and J = G W^1/2 in mass-weighted coordinates; the eigenvalues of B on
        // the null space of J.
        Eigen::MatrixXd B = Eigen::MatrixXd::Zero(Eigen::Index(dofs), Eigen::Index(dofs));
        Eigen::MatrixXd J = Eigen::MatrixXd::Zero(Eigen::Index(nc), Eigen::Index(dofs));
        for (std::size_t c = 0; c < nc; ++c) {
            const std::size_t a = m.spring_a[cons[c]], b = m.spring_b[cons[c]];
            const double sa = a < nf ? std::sqrt(m.inv_mass[a]) : 0.0, sb = b < nf ? std::sqrt(m.inv_mass[b]) : 0.0;
            const double l = lambda[c];
            for (int q = 0; q < 3; ++q) {
                const double rq = s.x[3 * b + q] - s.x[3 * a + q];
                if (a < nf) {
                    J(Eigen::Index(c), Eigen::Index(3 * a + q)) = -rq * sa;
                    B(Eigen::Index(3 * a + q), Eigen::Index(3 * a + q)) -= l * sa * sa;
                }
                if (b < nf) {
                    J(Eigen::Index(c), Eigen::Index(3 * b + q)) = rq * sb;
                    B(Eigen::Index(3 * b + q), Eigen::Index(3 * b + q)) -= l * sb * sb;
                }
                if (a < nf && b < nf) {
                    B(Eigen::Index(3 * a + q), Eigen::Index(3 * b + q)) += l * sa * sb;
                    B(Eigen::Index(3 * b + q), Eigen::Index(3 * a + q)) += l * sa * sb;
                }
            }
        }
        const Eigen::BDCSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
        const auto& sv = svd.singularValues();
        const double smax = sv.size() > 0 ? sv(0) : 0.0;
        Eigen::Index rank = 0;
        for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv(i) > 1e-9 * smax ? 1 : 0;
        const Eigen::Index free_dims = Eigen::Index(dofs) - rank;
        projected = true;
        if (free_dims == 0) return 0;
        const Eigen::MatrixXd N = svd.matrixV().rightCols(free_dims);
        const Eigen::MatrixXd reduced = N.transpose() * B * N;
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (reduced + reduced.transpose()), Eigen::EigenvaluesOnly);
        const auto& ev = eig.eigenvalues();
        return std::sqrt(std::max(std::fabs(ev(0)), std::fabs(ev(ev.size() - 1))));
    }
    // Gershgorin on W^1/2 |K| W^1/2: per particle p, sum over its constraints of |lambda_c| (w_p +
    // sqrt(w_p w_q)).
    std::vector<double> row(nf, 0.0);
    for (std::size_t c = 0; c < nc; ++c) {
        const std::size_t a = m.spring_a[cons[c]], b = m.spring_b[cons[c]];
        const double l = std::fabs(lambda[c]);
        const double wa = a < nf ? m.inv_mass[a] : 0.0, wb = b < nf ? m.inv_mass[b] : 0.0;
        if (a < nf) row[a] += l * (wa + std::sqrt(wa * wb));
        if (b < nf) row[b] += l * (wb + std::sqrt(wa * wb));
    }
    double worst = 0;
    for (double e : row) worst = std::max(worst, e);
    return std::sqrt(worst);
}


/// The free particles as one body: their mass [kg], centre of mass [m] and smallest principal
/// moment of inertia about it [kg m^2].
struct FreeBody {
    double mass = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double i_min = 0;
};
FreeBody free_body(const Model& m, const State& s) {
    FreeBody b;
    for (std::size_t p = 0; p < m.n_free; ++p) {
        b.mass += m.mass[p];
        b.c += m.mass[p] * Eigen::Vector3d(s.x[3 * p], s.x[3 * p + 1], s.x[3 * p + 2]);
    }
    b.c /= b.mass;
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    for (std::size_t p = 0; p < m.n_free; ++p) {
        const Eigen::Vector3d r = Eigen::Vector3d(s.x[3 * p], s.x[3 * p + 1], s.x[3 * p + 2]) - b.c;
        inertia += m.mass[p] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
    b.i_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly).eigenvalues()(0);
    return b;
}

/// The rotation a pinned body can gain by falling: a rigid body on a pivot, its free mass M with
/// centre d from the pivot, has omega^2 <= omega_b^2 + 4 M g d / I (energy: the centre falls by at
/// most 2 d), and M g d / I <= g min(1 / d, 1 / (2 r_g)) (I = I_c + M d^2 >= M d^2, and >= 2 M d r_g
/// with r_g^2 = the smallest principal I_c / M). Returns sqrt(g min(...)) [rad/s]; 0 without a pin
/// or gravity (a free body's weight does not turn it).
double fall_rate(const Model& m, const State& s) {
    const double g = std::sqrt(m.gravity[0] * m.gravity[0] + m.gravity[1] * m.gravity[1] + m.gravity[2] * m.gravity[2]);
    if (m.pivot < 0 || !(g > 0) || m.n_free == 0) return 0;
    const auto [mass, c, i_min] = free_body(m, s);
    const std::size_t q = std::size_t(m.pivot);
    const double d = (c - Eigen::Vector3d(s.x[3 * q], s.x[3 * q + 1], s.x[3 * q + 2])).norm();
    double inv = d > 0 ? 1 / d : std::numeric_limits<double>::infinity();
    if (i_min > 0) inv = std::min(inv, 1 / (2 * std::sqrt(i_min / mass)));
    return std::isfinite(inv) ? std::sqrt(g * inv) : 0.0;
}

/// The rotation an inelastic impact at speed u can give a free rigid body: an impulse J at a
/// point r_perp from the centre of mass that stops the point's normal velocity is
/// J = u / (1/M + r_perp^2 / I), so omega = J r_perp / I = u r_perp / (I/M + r_perp^2) <= u / (2 r_g),
/// r_g^2 = the smallest principal I_c / M of the free particles [rad/s].
double impact_rate(const Model& m, const State& s, double u) {
    if (!(u > 0) || m.n_free == 0) return 0;
    const auto [mass, c, i_min] = free_body(m, s);
    return i_min > 0 ? u / (2 * std::sqrt(i_min / mass)) : 0.0;
}

/// The fastest approach to a plane a free particle can reach before contact: its normal speed
/// towards the plane and the fall through its height above it under gravity [m/s]; and that
/// plane's reach (the depth of its contact layer) in `reach`.
double impact_speed(const Model& m, const State& s, double& reach) {
    double worst = 0;
    reach = std::numeric_limits<double>::infinity();
    for (const auto& pl : m.planes) {
        const double gn = -(m.gravity[0] * pl.normal[0] + m.gravity[1] * pl.normal[1] + m.gravity[2] * pl.normal[2]);
        for (std::size_t p = 0; p < m.n_free; ++p) {
            const double* x = &s.x[3 * p];
            const double* v = &s.v[3 * p];
            const double d = (x[0] - pl.point[0]) * pl.normal[0] + (x[1] - pl.point[1]) * pl.normal[1] +
                             (x[2] - pl.point[2]) * pl.normal[2];
            if (!(d > 0)) continue;
            const double vn = std::max(0.0, -(v[0] * pl.normal[0] + v[1] * pl.normal[1] + v[2] * pl.normal[2]));
            const double u = std::sqrt(vn * vn + 2 * std::max(gn, 0.0) * d);
            if (u > worst) {
                worst = u;
                reach = pl.reach;
            }
        }
    }
    return worst;
}

}  // namespace

ConstraintMotion constraint_motion(const Model& m, const State& s, std::string_view integrator, double* work,
                                   ConstraintLoadMemo* memo) {
    ConstraintMotion r;
    double used = 0;
    // xpbd makes every spring a compliant constraint; rattle and rattle4 follow the selection.
    std::vector<std::uint8_t> chosen = integrator == "xpbd" ? std::vector<std::uint8_t>(m.n_springs(), 1)
                                                            : select_constraints(m.integrator.constraints, m.spring_k, m.spring_rigid);
    std::vector<std::uint8_t> soft(chosen.size());
    for (std::size_t k = 0; k < chosen.size(); ++k) {
        r.constraints += chosen[k];
        soft[k] = !chosen[k];
    }
    r.omega_soft = omega_of(m, s, soft, used);
    // rattle and rattle4 with planes as constraints: no contact layer to integrate (xpbd's planes
    // are constraints too, but its accurate step still counts the contact's stiffness).
    const auto po = m.integrator.text_options.find("planes");
    r.plane_constraints = integrator != "xpbd" && !m.planes.empty() &&
                          planes_are_constraints(integrator, po == m.integrator.text_options.end() ? "" : po->second);
    const ConstraintLoadMemo::Entry* known = nullptr;
    if (memo)
        for (const auto& e : memo->entries)
            if (e.plane_constraints == r.plane_constraints && e.chosen == chosen) known = &e;
    if (known) {
        r.omega_load = known->omega_load;
        r.load_projected = known->projected;
    } else {
        r.omega_load = load_frequency(m, s, chosen, r.plane_constraints, r.load_projected, used);
        if (memo) memo->entries.push_back({chosen, r.plane_constraints, r.omega_load, r.load_projected});
    }
    for (const auto& pl : r.plane_constraints ? std::vector<Plane>{} : m.planes) {
        for (std::size_t p = 0; p < m.n_free; ++p) {
            const double* x = &s.x[3 * p];
            const double d = (x[0] - pl.point[0]) * pl.normal[0] + (x[1] - pl.point[1]) * pl.normal[1] +
                             (x[2] - pl.point[2]) * pl.normal[2];
            if (d < pl.reach && d > 0) r.omega_contact = std::max(r.omega_contact, std::sqrt(2 * pl.strength / (m.mass[p] * d * d * d)));
        }
    }
    r.omega_body = rotation_rate(m, s);
    r.omega_fall = fall_rate(m, s);
    r.impact_speed = impact_speed(m, s, r.contact_reach);
    if (r.plane_constraints) {
        // No contact layer to cross; the impact's spin-up is what SHAKE has to follow.
        r.omega_impact = impact_rate(m, s, r.impact_speed);
        r.impact_speed = 0;
    }
    r.omega_step = std::hypot(std::hypot(r.omega_soft, r.omega_load), r.omega_contact) + r.omega_body;
    if (work) *work += used;
    return r;
}

void constraint_limit(const Model& m, const State& s, double omega_max, double omega_contact, StabilityReport::Limit& l,
                      double* work, ConstraintLoadMemo* memo) {
    ConstraintMotion c = constraint_motion(m, s, l.integrator, work, memo);
    if (omega_contact > c.omega_contact && !c.plane_constraints) {
        c.omega_step += std::hypot(std::hypot(c.omega_soft, c.omega_load), omega_contact) -
                        std::hypot(std::hypot(c.omega_soft, c.omega_load), c.omega_contact);
        c.omega_contact = omega_contact;
    }
    const double inf = std::numeric_limits<double>::infinity();
    const bool xpbd = l.integrator == "xpbd";
    // What sets omega_step: the largest of its terms.
    const char* what = "the soft springs";
    double top = c.omega_soft;
    if (c.omega_load > top) top = c.omega_load, what = "the load the constraints carry (gravity, soft springs, contact)";
    if (c.omega_contact > top) top = c.omega_contact, what = "plane contact";
    if (c.omega_body > top) top = c.omega_body, what = "the body's rotation";
    char buf[800];
    if (xpbd) {
        // Every substep of h / substeps is a linearised implicit Euler step of the remaining motion
        // (a pendulum's projection is exactly that, theta' (1 + (h w)^2) = theta + h theta_dot), so
        // no step is unstable; each substep keeps 1 / (1 + (h_s w)^2) of a mode's energy, 2 pi / (h_s w)
        // substeps a period: the loss per period is about 2 pi h_s w. The advice keeps it within 1 %.
        constexpr double kLossPerPeriod = 0.01;
        double substeps = 1;
        if (auto it = m.integrator.options.find("substeps"); it != m.integrator.options.end() && it->second >= 1)
            substeps = it->second;
        l.stable_dt = c.omega_step > 0 ? substeps * kLossPerPeriod / (2 * std::numbers::pi * c.omega_step) : inf;
        l.h_omega = std::isfinite(l.stable_dt) && omega_max > 0 ? l.stable_dt * omega_max : inf;
        std::snprintf(buf, sizeof buf,
                      "%s is stable at any step (implicit on its %zu compliant constraints); this is its accurate step, set by %s: "
                      "soft springs %.4g rad/s, load on the constraints %.4g rad/s, contact %.4g rad/s, body rotation %.4g rad/s "
                      "(omega_step = %.4g rad/s; each of %g substeps damps that motion as implicit Euler does, losing "
                      "2 pi h_s omega_step of its energy per period: at most %g with dt <= %.3g s), not the springs' omega_max = %.4g rad/s",
                      l.label.c_str(), c.constraints, c.omega_step > 0 ? what : "nothing (no motion is left)", c.omega_soft,
                      c.omega_load, c.omega_contact, c.omega_body, c.omega_step, substeps, kLossPerPeriod, l.stable_dt, omega_max);
        l.note = buf;
        return;
    }
    const double z = stability_limit(l.integrator, 0.0);  // undamped: the soft springs' dashpots only help
    // SHAKE corrects along the start-of-step directions, and its equations lose their solution when
    // a constraint turns too far in one (sub)step: measured on the lesson top (spin 100 rad/s), rattle
    // converges at 0.8 rad per step and fails at 1.0 (rattle4 likewise on its largest substep,
    // |w0| h = 1.70 h). The limit keeps every substep's turn within kTurn.
    const double max_weight = l.integrator == "rattle4" ? (std::cbrt(2.0) / (2.0 - std::cbrt(2.0))) : 1.0;
    const double dt_linear = c.omega_step > 0 ? z / c.omega_step : inf;
    // The turn rate the run can reach: the rotation now and what falling on the pin adds.
    // With planes as constraints an impact may add up to omega_impact to the rotation.
    const double omega_turn = std::hypot(c.omega_body + c.omega_impact, 2 * c.omega_fall);
    const double dt_turn = omega_turn > 0 ? kTurn / (max_weight * omega_turn) : inf;
    // A contact layer is crossed in no fewer than two (sub)steps at the fastest approach, so the
    // penalty force is met where omega_contact describes it.
    const double dt_layer = c.impact_speed > 0 ? 0.5 * c.contact_reach / (max_weight * c.impact_speed) : inf;
    l.stable_dt = std::min({dt_linear, dt_turn, dt_layer});
    l.h_omega = std::isfinite(l.stable_dt) && omega_max > 0 ? l.stable_dt * omega_max : inf;
    const char* limiter = !std::isfinite(l.stable_dt)                  ? "nothing (no motion is left)"
                          : dt_layer <= dt_linear && dt_layer <= dt_turn ? "the approach to a plane's contact layer"
                          : dt_turn <= dt_linear                        ? "SHAKE's turn per substep"
                                                                         : what;
    std::snprintf(buf, sizeof buf,
                  "%s's limit is on the fastest motion its %zu constraints leave, here %s: soft springs %.4g rad/s, "
                  "load on the constraints %.4g rad/s, contact %.4g rad/s, body rotation %.4g rad/s (h*omega_step < %.3g "
                  "with omega_step = %.4g rad/s; at most %.2g rad of turn per substep at %.4g rad/s, the rotation and "
                  "a fall on the pin: dt <= %.3g s; a contact layer in two substeps at %.3g m/s: dt <= %.3g s), not "
                  "the rigid springs' omega_max = %.4g rad/s",
                  l.label.c_str(), c.constraints, limiter, c.omega_soft, c.omega_load, c.omega_contact, c.omega_body, z,
                  c.omega_step, kTurn, omega_turn, dt_turn, c.impact_speed, dt_layer, omega_max);
    l.note = buf;
    if (c.plane_constraints) {
        char more[400];
        std::snprintf(more, sizeof more,
                      "; its planes are inequality constraints (option planes = \"constraint\", the default): no contact "
                      "layer limits the step (\"penalty\" would), but an impact can spin the body up by %.4g rad/s "
                      "(impact speed / (2 r_g)), counted in the turn rate",
                      c.omega_impact);
        l.note += more;
    }
    l.note_params = {num_param("constraints", double(c.constraints)), num_param("omega_soft", c.omega_soft),
                     num_param("omega_contact", c.omega_contact), num_param("omega_body", c.omega_body),
                     num_param("h_omega_limit", z), num_param("omega_step", c.omega_step), num_param("turn", kTurn),
                     num_param("dt_turn", dt_turn), num_param("omega_max", omega_max)};
}

}  // namespace hooke::detail
