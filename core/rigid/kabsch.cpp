// Kabsch best-fit rotation between two placements of the same particles (hooke/rigid.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

#include "hooke/rigid.hpp"

namespace hooke {

Vec3 centre_of_mass(const Model& model, const double* x) {
    double m = 0, c[3] = {0, 0, 0};
    for (std::size_t i = 0; i < model.n; ++i) {
        m += model.mass[i];
        for (int d = 0; d < 3; ++d) c[d] += model.mass[i] * x[3 * i + d];
    }
    return {c[0] / m, c[1] / m, c[2] / m};
}

double orientation_difference_deg(const Model& model, const double* xa, const double* xb) {
    const Vec3 ca = centre_of_mass(model, xa), cb = centre_of_mass(model, xb);
    // H = sum m (a_i - ca)(b_i - cb)^T; the best rotation b ~ R a is R = V diag(1, 1, d) U^T.
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < model.n; ++i) {
        const Eigen::Vector3d a(xa[3 * i] - ca[0], xa[3 * i + 1] - ca[1], xa[3 * i + 2] - ca[2]);
        const Eigen::Vector3d b(xb[3 * i] - cb[0], xb[3 * i + 1] - cb[1], xb[3 * i + 2] - cb[2]);
        H += model.mass[i] * a * b.transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const double d = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d R =
        svd.matrixV() * Eigen::Vector3d(1, 1, d).asDiagonal() * svd.matrixU().transpose();
    // Angle from the quaternion-like form: |sin| from the skew part, cos from the trace, so tiny
    // angles (1e-9 rad) are not lost to acos's flat top.
    const double c = 0.5 * (R.trace() - 1);
    const Eigen::Vector3d s(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
    return std::atan2(0.5 * s.norm(), c) * 180 / std::numbers::pi;
}

}  // namespace hooke
