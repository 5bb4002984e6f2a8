// Rigid-body reference: quaternion + Euler's equations, integrated by DOP853 (hooke/rigid.hpp).
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "hooke/rigid.hpp"

namespace hooke {

namespace {
using M3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;

M3 to_eigen(const Mat3& m) {
    M3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r(i, j) = m[3 * i + j];
    return r;
}
Mat3 from_eigen(const M3& m) {
    Mat3 r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r[3 * i + j] = m(i, j);
    return r;
}
// Rotation matrix of the (normalised) quaternion q = (w, x, y, z), body -> world.
M3 rotation_of(const double* q) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    M3 r;
    r << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
    return r;
}
}  // namespace

ode::Options rigid_reference_options() {
    ode::Options o;
    o.rtol = 1e-12;
    o.atol = 1e-12;
    return o;
}

RigidBody::RigidBody(const Model& model, const State& state, ode::Options options)
    : n_(model.n), stepper_(ode::Method::dop853, 13, options) {
    if (n_ == 0) throw std::invalid_argument("rigid reference: the scene has no particles");
    gravity_ = model.gravity;
    is_pinned_.assign(n_, false);
    V3 com = V3::Zero(), p = V3::Zero();
    for (std::size_t i = 0; i < n_; ++i) {
        const double m = model.mass[i];
        mass_ += m;
        com += m * V3(state.x[3 * i], state.x[3 * i + 1], state.x[3 * i + 2]);
        p += m * V3(state.v[3 * i], state.v[3 * i + 1], state.v[3 * i + 2]);
        is_pinned_[i] = i >= model.n_free;
    }
    com /= mass_;
    V3 origin = com, v_origin = p / mass_;
    pinned_ = model.n_free < n_;
    if (pinned_) {
        const std::size_t piv = model.pivot >= 0 ? static_cast<std::size_t>(model.pivot) : model.n_free;
        origin = V3(state.x[3 * piv], state.x[3 * piv + 1], state.x[3 * piv + 2]);
        v_origin = V3::Zero();
        for (std::size_t i = model.n_free; i < n_; ++i) {
            const V3 xi(state.x[3 * i], state.x[3 * i + 1], state.x[3 * i + 2]);
            if ((xi - origin).norm() > 1e-12 * (1 + origin.norm()))
                throw std::invalid_argument(
                    "rigid reference: several distinct pinned particles (only one pivot is supported)");
        }
    }
    // Body frame = world frame at t0; offsets r_i = x_i - origin.
    r_body_.resize(3 * n_);
    M3 inertia = M3::Zero();
    V3 L = V3::Zero();
    for (std::size_t i = 0; i < n_; ++i) {
        const double m = model.mass[i];
        const V3 r(state.x[3 * i] - origin[0], state.x[3 * i + 1] - origin[1], state.x[3 * i + 2] - origin[2]);
        const V3 v(state.v[3 * i] - v_origin[0], state.v[3 * i + 1] - v_origin[1], state.v[3 * i + 2] - v_origin[2]);
        for (int d = 0; d < 3; ++d) r_body_[3 * i + d] = r[d];
        inertia += m * (r.squaredNorm() * M3::Identity() - r * r.transpose());  // I = sum m (r^2 1 - r r^T)
        L += m * r.cross(v);
    }
    const double scale = inertia.trace();
    const Eigen::SelfAdjointEigenSolver<M3> eig(inertia);
    if (!(scale > 0) || eig.eigenvalues().minCoeff() < 1e-9 * scale)
        throw std::invalid_argument(
            "rigid reference: the particles are collinear (singular inertia tensor); no rigid rotation to follow");
    inertia_ = from_eigen(inertia);
    inertia_inv_ = from_eigen(inertia.inverse());
    const V3 w = inertia.inverse() * L;  // w = I^-1 L
    const V3 cb = com - origin;
    com_body_ = {cb[0], cb[1], cb[2]};
    y_ = {1, 0, 0, 0, w[0], w[1], w[2], origin[0], origin[1], origin[2], v_origin[0], v_origin[1], v_origin[2]};
    t_ = state.t;
}

void RigidBody::rhs(const double* y, double* dydt) const {
    const double* q = y;
    const V3 w(y[4], y[5], y[6]);
    // q' = q (x) (0, w) / 2: body angular velocity rotates the body -> world quaternion.
    dydt[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2]);
    dydt[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
    dydt[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]);
    dydt[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
    const M3 I = to_eigen(inertia_), Iinv = to_eigen(inertia_inv_);
    V3 tau = V3::Zero();
    if (pinned_) {
        // tau_body = M c_b x (R^T g): gravity acting at the centre of mass, about the pivot.
        const V3 gb = rotation_of(q).transpose() * V3(gravity_[0], gravity_[1], gravity_[2]);
        tau = mass_ * V3(com_body_[0], com_body_[1], com_body_[2]).cross(gb);
    }
    const V3 wdot = Iinv * (tau - w.cross(I * w));  // Euler: I w' = tau - w x I w
    for (int d = 0; d < 3; ++d) {
        dydt[4 + d] = wdot[d];
        dydt[7 + d] = pinned_ ? 0.0 : y[10 + d];
        dydt[10 + d] = pinned_ ? 0.0 : gravity_[d];
    }
}

void RigidBody::advance_to(double t) {
    if (!(t >= t_)) throw std::invalid_argument("RigidBody::advance_to: time runs forward only");
    // Built per call (one captured pointer: no allocation) so that copies of a body stay valid.
    const ode::Rhs f = [this](double, const double* y, double* dydt) { rhs(y, dydt); };
    std::size_t budget = stepper_.options().max_steps;
    while (t_ < t) {
        const double remaining = t - t_;
        if (remaining <= 1e-15 * std::max(1.0, std::fabs(t))) {
            t_ = t;
            break;
        }
        const double taken = stepper_.step(f, t_, y_.data(), remaining);
        if (taken == remaining) t_ = t;
        if (--budget == 0) throw ode::OdeError("rigid reference: step budget exhausted", t_);
    }
}

Mat3 RigidBody::rotation() const { return from_eigen(rotation_of(y_.data())); }

std::array<double, 4> RigidBody::quaternion() const {
    const double n = std::sqrt(y_[0] * y_[0] + y_[1] * y_[1] + y_[2] * y_[2] + y_[3] * y_[3]);
    return {y_[0] / n, y_[1] / n, y_[2] / n, y_[3] / n};
}

Vec3 RigidBody::omega_world() const {
    const V3 w = rotation_of(y_.data()) * V3(y_[4], y_[5], y_[6]);
    return {w[0], w[1], w[2]};
}

Vec3 RigidBody::com() const {
    const V3 c = V3(y_[7], y_[8], y_[9]) + rotation_of(y_.data()) * V3(com_body_[0], com_body_[1], com_body_[2]);
    return {c[0], c[1], c[2]};
}

Vec3 RigidBody::com_velocity() const {
    const M3 R = rotation_of(y_.data());
    const V3 v = V3(y_[10], y_[11], y_[12]) +
                 (R * V3(y_[4], y_[5], y_[6])).cross(R * V3(com_body_[0], com_body_[1], com_body_[2]));
    return {v[0], v[1], v[2]};
}

Vec3 RigidBody::angular_momentum() const {
    const V3 L = rotation_of(y_.data()) * (to_eigen(inertia_) * V3(y_[4], y_[5], y_[6]));  // L = R I w
    return {L[0], L[1], L[2]};
}

double RigidBody::energy() const {
    const V3 w(y_[4], y_[5], y_[6]);
    const V3 vo(y_[10], y_[11], y_[12]);
    const Vec3 c = com();
    // Free: T = M |v_com|^2 / 2 + w.I_com w / 2; pinned: T = w.I_pivot w / 2 (v_origin = 0).
    double e = 0.5 * w.dot(to_eigen(inertia_) * w) + 0.5 * mass_ * vo.squaredNorm();
    e -= mass_ * (gravity_[0] * c[0] + gravity_[1] * c[1] + gravity_[2] * c[2]);
    return e;
}

void RigidBody::positions(double* x) const {
    const M3 R = rotation_of(y_.data());
    const V3 o(y_[7], y_[8], y_[9]);
    for (std::size_t i = 0; i < n_; ++i) {
        const V3 r(r_body_[3 * i], r_body_[3 * i + 1], r_body_[3 * i + 2]);
        const V3 p = is_pinned_[i] ? V3(o + r) : V3(o + R * r);  // pinned particles stay put
        for (int d = 0; d < 3; ++d) x[3 * i + d] = p[d];
    }
}

void RigidBody::velocities(double* v) const {
    const M3 R = rotation_of(y_.data());
    const V3 w = R * V3(y_[4], y_[5], y_[6]);
    const V3 vo(y_[10], y_[11], y_[12]);
    for (std::size_t i = 0; i < n_; ++i) {
        const V3 r = R * V3(r_body_[3 * i], r_body_[3 * i + 1], r_body_[3 * i + 2]);
        const V3 vi = is_pinned_[i] ? V3::Zero() : V3(vo + w.cross(r));  // v = v_o + w x r
        for (int d = 0; d < 3; ++d) v[3 * i + d] = vi[d];
    }
}

State RigidBody::predicted_state() const {
    State s;
    s.t = t_;
    s.x.resize(3 * n_);
    s.v.resize(3 * n_);
    positions(s.x.data());
    velocities(s.v.data());
    return s;
}

}  // namespace hooke
