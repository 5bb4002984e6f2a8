// Stability limits of each integrator on the linear mode x'' = -omega^2 x - 2 zeta omega x'
// (PHYSICS.md section 3). Each method's one-step map is written out for this scalar mode, mirroring
// the real step in core/integrators/, and the limit on h omega is the first h where the spectral
// radius of that map exceeds 1. Tests check these limits against measured thresholds of the real code.
#include <cmath>
#include <algorithm>
#include <complex>
#include <limits>
#include <map>
#include <utility>
#include <vector>
#include <string>

#include <Eigen/Dense>

#include "hooke/diagnostics.hpp"
#include "integrators/tableaus.hpp"

namespace hooke {

namespace {

using Mat = Eigen::MatrixXd;

/// DOP853's stability polynomial R(w) = 1 + sum_k (b^T A^(k-1) 1) w^k from its 12-stage tableau
/// (degree 12; it equals the Taylor series of e^w to order 8 and differs beyond).
const std::vector<double>& dop853_polynomial() {
    static const std::vector<double> coeffs = [] {
        namespace t = ode::tableau::dop853;
        std::vector<double> r{1.0};
        std::vector<double> v(t::stages, 1.0), next(t::stages);
        for (int k = 1; k <= t::stages; ++k) {
            double bv = 0;
            for (int i = 0; i < t::stages; ++i) bv += t::a[t::stages][i] * v[i];
            r.push_back(bv);
            for (int i = 0; i < t::stages; ++i) {
                next[i] = 0;
                for (int j = 0; j < i; ++j) next[i] += t::a[i][j] * v[j];
            }
            v.swap(next);
        }
        return r;
    }();
    return coeffs;
}

/// Amplification matrix for omega = 1, step z = h omega, damping ratio zeta. Empty: no matrix form.
Mat amplification(std::string_view method, double z, double zeta) {
    const double g = 2 * zeta;  // a = -x - g v
    if (method == "explicit_euler") {
        Mat A(2, 2);
        A << 1, z, -z, 1 - g * z;
        return A;
    }
    if (method == "symplectic_euler") {
        // v' = v + z(-x - g v); x' = x + z v'
        Mat A(2, 2);
        A << 1 - z * z, z * (1 - g * z), -z, 1 - g * z;
        return A;
    }
    if (method == "verlet") {
        // state (x, v, a_cached): v+ = v + z/2 a; x' = x + z v+; v~ = v+ + z/2 a (predicted end
        // velocity, core/integrators/verlet.cpp); a' = -x' - g v~; v' = v+ + z/2 a'
        Mat A(3, 3);
        for (int col = 0; col < 3; ++col) {
            double y[3] = {0, 0, 0};
            y[col] = 1;
            const double vp = y[1] + 0.5 * z * y[2];
            const double x1 = y[0] + z * vp;
            const double vt = vp + 0.5 * z * y[2];
            const double a1 = -x1 - g * vt;
            const double v1 = vp + 0.5 * z * a1;
            A(0, col) = x1;
            A(1, col) = v1;
            A(2, col) = a1;
        }
        return A;
    }
    // rattle on the force elements left after the constraints is velocity Verlet (the projections
    // act on the constraint springs only); rattle4 is its triple jump z w1, z w0, z w1 with the cached
    // acceleration carried through (core/integrators/rattle.cpp).
    if (method == "rattle") return amplification("verlet", z, zeta);
    if (method == "rattle4") {
        const double w1 = 1.0 / (2.0 - std::cbrt(2.0)), w0 = 1.0 - 2.0 * w1;
        return amplification("verlet", w1 * z, zeta) * amplification("verlet", w0 * z, zeta) *
               amplification("verlet", w1 * z, zeta);
    }
    // Runge-Kutta methods: R(zJ) with J = [[0, 1], [-1, -g]] and R the stability polynomial.
    std::vector<double> coeffs;  // R(w) = sum coeffs[k] w^k
    if (method == "rk4") coeffs = {1, 1, 1.0 / 2, 1.0 / 6, 1.0 / 24};
    else if (method == "rk45") coeffs = {1, 1, 1.0 / 2, 1.0 / 6, 1.0 / 24, 1.0 / 120, 1.0 / 600};  // Dormand-Prince 5
    else if (method == "dop853") coeffs = dop853_polynomial();
    else
        return Mat();
    Mat J(2, 2);
    J << 0, 1, -1, -g;
    const Mat W = z * J;
    Mat R = Mat::Zero(2, 2), P = Mat::Identity(2, 2);
    for (double c : coeffs) {
        R += c * P;
        P = P * W;
    }
    return R;
}

double spectral_radius(const Mat& A) {
    Eigen::EigenSolver<Mat> es(A, false);
    double r = 0;
    for (int i = 0; i < A.rows(); ++i) r = std::max(r, std::abs(es.eigenvalues()[i]));
    return r;
}

}  // namespace

namespace {
double compute_limit(std::string_view method, double zeta);
}  // namespace

double stability_limit(std::string_view method, double zeta) {
    // Each limit is a bisection over eigenvalues (about 0.3 ms); the advisor asks for every method
    // after every edit, usually with the same damping ratio. Results depend only on the arguments.
    thread_local std::map<std::pair<std::string, double>, double> cache;
    auto key = std::make_pair(std::string(method), zeta);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    const double limit = compute_limit(method, zeta);
    if (cache.size() > 4096) cache.clear();
    cache.emplace(std::move(key), limit);
    return limit;
}

namespace {
double compute_limit(std::string_view method, double zeta) {
    // Implicit methods, and xpbd (its substep is a linearised implicit Euler step of the springs):
    // not limited by omega_max.
    if (method == "implicit_euler" || method == "implicit_midpoint" || method == "xpbd")
        return std::numeric_limits<double>::infinity();
    if (amplification(method, 0.1, zeta).size() == 0) return std::numeric_limits<double>::quiet_NaN();
    // Growth per step beyond round-off: explicit Euler's undamped growth is z^2/2, far above this
    // threshold at any z, while a boundary crossing (finite slope in z) moves by < 1e-6 relative.
    auto unstable = [&](double z) {
        return spectral_radius(amplification(method, z, zeta)) - 1 > std::max(1e-6 * z * z, 1e-13);
    };
    // Scan a geometric grid for the first unstable z (limits range from 2 zeta to about 6), then bisect.
    double lo = 0, hi = 0;
    for (double z = 1e-6; z < 20; z *= 1.02) {
        if (unstable(z)) {
            hi = z;
            break;
        }
        lo = z;
    }
    if (hi == 0) return std::numeric_limits<double>::infinity();
    if (lo == 0) return 0;  // unstable at every step we can represent (explicit Euler, undamped)
    for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (unstable(mid) ? hi : lo) = mid;
    }
    return lo;
}

}  // namespace

}  // namespace hooke
