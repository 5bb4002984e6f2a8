// Starting a body in its quasi-static deformed shape for a given rigid motion (generators only:
// dense Eigen solves and sqrt are fine here; the step path never runs this).
//
// The body is to move rigidly with angular velocity W, the velocity field v(x) = v_o + W x (x - o).
// A rigid body's particles then accelerate as
//     a_i = a_c + A x r_i + W x (W x r_i),   r_i = x_i - c,
// with c the pivot (one pinned particle, a_c = 0) or the centre of mass (free body, a_c = F / M),
// and A from Euler's equations about c: I A = tau - W x I W, where F and tau are the net force and
// torque of every force on the free particles (springs cancel in both; gravity, planes and the pin
// reaction remain). The unknowns are the free positions x; the residual is
//     R_i(x) = f_i(x, v(x)) - m_i a_i(x)
// (f: every force of the model at those positions and rigid velocities). R = 0 means the springs
// are stretched exactly as much as the rigid motion needs at t = 0: no spring starts away from its
// quasi-static length, so the start excites no vibration. With gravity and W along a steady
// spin axis (no pin), A = 0 and this is the relative equilibrium in the rotating frame; a pinned
// tilted top under gravity has A != 0 (it starts to fall and nutate), and R = 0 then balances
// the spin's centripetal load and gravity's load at the initial instant.
//
// By construction R carries no net force (free body) and no net torque about c, so the rigid
// displacements are a gauge: Newton's steps are constrained to sum m_i dx_i = 0 (free body) and
// sum m_i r_i x dx_i = 0, i.e. the body deforms but does not move or turn as a whole.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include <Eigen/Dense>

#include "forces/forces.hpp"
#include "forces/jacobian.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/model.hpp"
#include "hooke/vec3.hpp"

namespace hooke {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d vec(const double* p) { return {p[0], p[1], p[2]}; }
Vector3d vec(const Vec3& p) { return {p[0], p[1], p[2]}; }
Matrix3d skew(const Vector3d& w) {
    Matrix3d s;
    s << 0, -w[2], w[1], w[2], 0, -w[0], -w[1], w[0], 0;
    return s;
}

constexpr std::size_t kMaxFree = 400;

}  // namespace

EquilibriumReport start_in_rigid_motion(SceneSpec& out, const Vec3& origin, const Vec3& origin_velocity, const Vec3& omega) {
    // Work on a copy: `out` changes only when a solution is found.
    SceneSpec spec = out;
    // Rest lengths are the distances of the scene as built, before it is deformed.
    for (auto& s : spec.springs)
        if (!s.rest) {
            const Vec3& a = spec.particles[s.a].x;
            const Vec3& b = spec.particles[s.b].x;
            s.rest = norm(sub(b, a));
        }
    const Model model = compile(spec);
    State st = initial_state(spec, model);
    const std::size_t n = model.n, nf = model.n_free;
    if (n - nf > 1)
        throw std::invalid_argument("equilibrium start: the body may have at most one pinned particle (it has " +
                                    std::to_string(n - nf) + ")");
    if (nf > kMaxFree)
        throw std::invalid_argument("equilibrium start: at most " + std::to_string(kMaxFree) + " free particles (dense Newton), the body has " +
                                    std::to_string(nf));
    const bool pinned = n > nf;
    const Vector3d W = vec(omega), o = vec(origin), vo = vec(origin_velocity);
    if (pinned && (vo.norm() != 0 || (vec(&st.x[3 * nf]) - o).norm() > 1e-12 * (1 + o.norm())))
        throw std::invalid_argument("equilibrium start: a pinned body turns about its pinned particle (origin there, origin velocity 0)");
    const double h = spec.integrator.dt;

    auto set_velocities = [&] {
        for (std::size_t i = 0; i < nf; ++i) {
            const Vector3d v = vo + W.cross(vec(&st.x[3 * i]) - o);
            for (int c = 0; c < 3; ++c) st.v[3 * i + c] = v[c];
        }
    };
    std::vector<double> f(3 * n), r(3 * nf);
    Vector3d c_point;
    // Residual R (3 nf) at the current positions; returns max |R| and sets `load` = max |f|.
    auto residual = [&](double& load) {
        set_velocities();
        std::fill(f.begin(), f.end(), 0.0);
        eval_force(model, st.x.data(), st.v.data(), h, f.data());
        double mass = 0;
        Vector3d com = Vector3d::Zero(), force = Vector3d::Zero();
        for (std::size_t i = 0; i < n; ++i) {
            mass += model.mass[i];
            com += model.mass[i] * vec(&st.x[3 * i]);
        }
        com /= mass;
        c_point = pinned ? vec(&st.x[3 * nf]) : com;
        for (std::size_t i = 0; i < nf; ++i) force += vec(&f[3 * i]);
        const Vector3d a_c = pinned ? Vector3d::Zero() : Vector3d(force / mass);
        Matrix3d I = Matrix3d::Zero();
        Vector3d tau = Vector3d::Zero();
        for (std::size_t i = 0; i < n; ++i) {
            const Vector3d ri = vec(&st.x[3 * i]) - c_point;
            I += model.mass[i] * (ri.squaredNorm() * Matrix3d::Identity() - ri * ri.transpose());
            if (i < nf) tau += ri.cross(vec(&f[3 * i]));
        }
        const Vector3d A = I.fullPivLu().solve(tau - W.cross(I * W));
        double worst = 0;
        load = 0;
        for (std::size_t i = 0; i < nf; ++i) {
            const Vector3d ri = vec(&st.x[3 * i]) - c_point;
            const Vector3d a = a_c + A.cross(ri) + W.cross(W.cross(ri));
            for (int k = 0; k < 3; ++k) {
                r[3 * i + k] = f[3 * i + k] - model.mass[i] * a[k];
                worst = std::max(worst, std::fabs(r[3 * i + k]));
                load = std::max(load, std::fabs(f[3 * i + k]));
            }
        }
        return worst;
    };

    EquilibriumReport rep;
    const std::size_t dofs = 3 * nf, ncon = pinned ? 3 : 6;
    ForceJacobian jac(model);
    std::vector<double> kd, cd;
    const Matrix3d centripetal = W * W.transpose() - W.squaredNorm() * Matrix3d::Identity();  // d(W x (W x r))/dr
    const std::vector<double> x0 = st.x;
    double load = 0;
    double res = residual(load);
    rep.initial_residual = res;
    for (int it = 0; it < 40 && res > 0; ++it) {
        jac.assemble(model, st.x.data(), st.v.data(), h);
        jac.dense(kd, cd);
        // dR/dx = K + C dv/dx - M d(W x (W x r))/dx, with dv_i/dx_i = [W]x (the dependence of a_c
        // and A on x is left out: it only slows convergence, it does not move the solution).
        Eigen::MatrixXd J = Eigen::MatrixXd::Zero(dofs + ncon, dofs + ncon);
        for (std::size_t a = 0; a < dofs; ++a)
            for (std::size_t b = 0; b < dofs; ++b) J(a, b) = kd[a * dofs + b];
        const Matrix3d sw = skew(W);
        for (std::size_t a = 0; a < dofs; ++a)
            for (std::size_t p = 0; p < nf; ++p) {
                Eigen::RowVector3d row;
                for (int k = 0; k < 3; ++k) row[k] = cd[a * dofs + 3 * p + k];
                J.block<1, 3>(a, 3 * p) += row * sw;
            }
        for (std::size_t p = 0; p < nf; ++p) J.block<3, 3>(3 * p, 3 * p) -= model.mass[p] * centripetal;
        // Gauge rows: no net rotation about c (and no net translation of a free body).
        for (std::size_t p = 0; p < nf; ++p) {
            const Vector3d rp = vec(&st.x[3 * p]) - c_point;
            const Matrix3d rot = model.mass[p] * skew(rp);
            J.block<3, 3>(dofs, 3 * p) = rot;
            J.block<3, 3>(3 * p, dofs) = rot.transpose();
            if (!pinned) {
                J.block<3, 3>(dofs + 3, 3 * p) = model.mass[p] * Matrix3d::Identity();
                J.block<3, 3>(3 * p, dofs + 3) = model.mass[p] * Matrix3d::Identity();
            }
        }
        Eigen::VectorXd rhs = Eigen::VectorXd::Zero(dofs + ncon);
        for (std::size_t a = 0; a < dofs; ++a) rhs[a] = -r[a];
        const Eigen::VectorXd step = J.fullPivLu().solve(rhs);
        std::vector<double> keep(st.x.begin(), st.x.begin() + dofs);
        for (std::size_t a = 0; a < dofs; ++a) st.x[a] += step[a];
        double next_load = 0;
        const double next = residual(next_load);
        if (!(next < res)) {  // round-off reached: keep the better iterate
            std::copy(keep.begin(), keep.end(), st.x.begin());
            res = residual(load);
            break;
        }
        res = next;
        load = next_load;
        rep.iterations = it + 1;
    }
    // Converged means round-off: a few ulps of the largest spring force k L (a loose 1e-9 of the
    // load allows for the sums of many springs). Otherwise the spin is too fast for the springs
    // (m w^2 reaches the stiffness of a mode: the body has no stretched shape that holds it).
    double spring_scale = 0;
    for (std::size_t e = 0; e < model.n_springs(); ++e) spring_scale = std::max(spring_scale, model.spring_k[e] * model.spring_rest[e]);
    if (!(res <= 1e-9 * std::max(load, spring_scale * 1e-3) + 64 * spring_scale * 2.2e-16)) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "equilibrium start: no stretched shape carries this spin (Newton residual %.3g N of a %.3g N load); "
                      "the spin is too fast for the springs (lower omega or raise k)",
                      res, load);
        throw std::invalid_argument(buf);
    }
    set_velocities();
    rep.residual = res;
    rep.load = load;
    for (std::size_t a = 0; a < dofs; ++a) rep.max_shift = std::max(rep.max_shift, std::fabs(st.x[a] - x0[a]));
    for (std::size_t j = 0; j < nf; ++j) {
        auto& p = spec.particles[model.scene_index[j]];
        for (int c = 0; c < 3; ++c) {
            p.x[c] = st.x[3 * j + c];
            p.v[c] = st.v[3 * j + c];
        }
    }
    out = std::move(spec);
    return rep;
}

std::optional<RigidMotion> equilibrium_motion(const SceneSpec& spec) {
    const Model model = compile(spec);
    const State st = initial_state(spec, model);
    const std::size_t n = model.n, nf = model.n_free;
    if (n - nf > 1 || nf == 0 || nf > kMaxFree) return std::nullopt;
    // Best-fitting rigid motion about the pivot (at rest) or the centre of mass.
    double mass = 0;
    Vector3d com = Vector3d::Zero(), mom = Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        mass += model.mass[i];
        com += model.mass[i] * vec(&st.x[3 * i]);
        mom += model.mass[i] * vec(&st.v[3 * i]);
    }
    com /= mass;
    const bool pinned = n > nf;
    const Vector3d o = pinned ? vec(&st.x[3 * nf]) : com;
    const Vector3d vo = pinned ? Vector3d::Zero() : Vector3d(mom / mass);
    Matrix3d I = Matrix3d::Zero();
    Vector3d L = Vector3d::Zero();
    double vmax = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const Vector3d r = vec(&st.x[3 * i]) - o, v = vec(&st.v[3 * i]) - vo;
        I += model.mass[i] * (r.squaredNorm() * Matrix3d::Identity() - r * r.transpose());
        L += model.mass[i] * r.cross(v);
        vmax = std::max(vmax, vec(&st.v[3 * i]).norm());
    }
    const Vector3d W = I.fullPivLu().solve(L);
    if (!(W.norm() > 0) || !W.allFinite()) return std::nullopt;
    for (std::size_t i = 0; i < nf; ++i) {
        const Vector3d r = vec(&st.x[3 * i]) - o;
        if ((vec(&st.v[3 * i]) - vo - W.cross(r)).norm() > 1e-9 * vmax) return std::nullopt;  // not a rigid motion
    }
    const RigidMotion m{{o[0], o[1], o[2]}, {vo[0], vo[1], vo[2]}, {W[0], W[1], W[2]}};
    SceneSpec probe = spec;
    EquilibriumReport rep;
    try {
        rep = start_in_rigid_motion(probe, m.origin, m.velocity, m.omega);
    } catch (const std::invalid_argument&) {
        return std::nullopt;
    }
    // In equilibrium already: the residual before any Newton step is at the solver's own floor.
    if (!(rep.initial_residual <= 1e-6 * rep.load)) return std::nullopt;
    return m;
}

}  // namespace hooke
