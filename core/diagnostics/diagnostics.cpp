// Energies and invariants of PHYSICS.md section 2. Plain loops in a fixed order (deterministic).
#include "hooke/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "forces/forces.hpp"
#include "hooke/vec3.hpp"

namespace hooke {

Mat3 inertia_about(const Model& m, const State& s, const Vec3& o) {
    // I = sum m (|r|^2 1 - r r^T), r = x - o
    Mat3 I{};
    for (std::size_t p = 0; p < m.n; ++p) {
        double r[3];
        sub(r, &s.x[3 * p], o.data());
        const double rx = r[0], ry = r[1], rz = r[2];
        const double mp = m.mass[p], r2 = dot(r, r);
        I[0] += mp * (r2 - rx * rx);
        I[4] += mp * (r2 - ry * ry);
        I[8] += mp * (r2 - rz * rz);
        I[1] -= mp * rx * ry;
        I[2] -= mp * rx * rz;
        I[5] -= mp * ry * rz;
    }
    I[3] = I[1];
    I[6] = I[2];
    I[7] = I[5];
    return I;
}

double mechanical_energy(const Model& m, const State& s) { return mechanical_energy(m, s.x.data(), s.v.data()); }

double stability_ratio(double h_omega, double limit) {
    if (std::isinf(limit)) return 0.0;
    return limit > 0 ? h_omega / limit : std::numeric_limits<double>::infinity();
}

StabilityLevel stability_level(double ratio) {
    return ratio > 1 ? StabilityLevel::unstable : ratio > 0.8 ? StabilityLevel::warning : StabilityLevel::ok;
}

const char* stability_level_name(StabilityLevel level) {
    switch (level) {
        case StabilityLevel::unstable: return "unstable";
        case StabilityLevel::warning: return "warning";
        case StabilityLevel::ok: break;
    }
    return "ok";
}

Diagnostics compute_diagnostics(const Model& m, const State& s) {
    Diagnostics d;
    d.t = s.t;
    d.dissipated = s.dissipated;
    d.spring = spring_energy(m, s.x.data(), &d.max_strain);
    d.contact = contact_energy(m, s.x.data());
    for (std::size_t p = 0; p < m.n; ++p) {
        const double mp = m.mass[p];
        const double* x = &s.x[3 * p];
        const double* v = &s.v[3 * p];
        d.mass += mp;
        d.kinetic += 0.5 * mp * dot(v, v);
        d.gravity -= mp * dot(m.gravity.data(), x);
        for (int c = 0; c < 3; ++c) {
            d.momentum[c] += mp * v[c];
            d.com[c] += mp * x[c];
        }
    }
    for (double& c : d.com) c /= d.mass;
    d.total = d.kinetic + d.spring + d.gravity + d.contact + d.dissipated;
    if (m.terms.drag) {
        d.drag = drag_energy(m, s.x.data());
        d.total += d.drag;
    }
    // L = sum m (x - o) x v about the pivot (first pinned particle) or the centre of mass.
    Vec3 o = d.com;
    if (m.pivot >= 0)
        for (int c = 0; c < 3; ++c) o[c] = s.x[3 * std::size_t(m.pivot) + c];
    for (std::size_t p = 0; p < m.n; ++p) {
        double r[3], rv[3];
        sub(r, &s.x[3 * p], o.data());
        cross(rv, r, &s.v[3 * p]);
        const double mp = m.mass[p];
        for (int c = 0; c < 3; ++c) d.angular_momentum[c] += mp * rv[c];
    }
    d.inertia = inertia_about(m, s, d.com);
    // Kinetic energy of the rigid motion that best fits the velocities (least squares in the mass
    // metric): omega = I^+ L about o; collinear particles make I singular along their line, where
    // a rotation moves nothing, so that direction is left out.
    const Mat3 Io = m.pivot >= 0 ? inertia_about(m, s, o) : d.inertia;
    Eigen::Matrix3d I;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) I(a, b) = Io[3 * a + b];
    const Eigen::Vector3d L(d.angular_momentum[0], d.angular_momentum[1], d.angular_momentum[2]);
    double rigid = 0;
    const double scale = I.trace();
    if (scale > 0) {
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
        const Eigen::Vector3d lq = eig.eigenvectors().transpose() * L;
        for (int k = 0; k < 3; ++k)
            if (eig.eigenvalues()[k] > 1e-12 * scale) rigid += 0.5 * lq[k] * lq[k] / eig.eigenvalues()[k];
    }
    if (m.pivot < 0 && d.mass > 0)
        for (int c = 0; c < 3; ++c) rigid += 0.5 * d.momentum[c] * d.momentum[c] / d.mass;
    d.vibration = 2 * std::max(0.0, d.kinetic - rigid);
    return d;
}

}  // namespace hooke
