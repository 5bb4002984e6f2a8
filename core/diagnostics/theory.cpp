// Closed forms of PHYSICS.md section 6.
#include "hooke/theory.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace hooke::theory {

double elliptic_k(double m) {
    if (!(m >= 0 && m < 1)) throw std::invalid_argument("elliptic_k: parameter m must be in [0, 1)");
    // K(m) = pi / (2 AGM(1, sqrt(1 - m)))
    double a = 1, b = std::sqrt(1 - m);
    for (int i = 0; i < 64 && std::fabs(a - b) > 1e-16 * a; ++i) {
        const double an = 0.5 * (a + b);
        b = std::sqrt(a * b);
        a = an;
    }
    return std::numbers::pi / (2 * a);
}

double pendulum_period(double inertia_pivot, double mgd, double theta0) {
    const double s = std::sin(theta0 / 2);
    return 4 * std::sqrt(inertia_pivot / mgd) * elliptic_k(s * s);
}

TopMotion symmetric_top(double I1, double I3, double mgl, double theta0, double spin3, double phidot0) {
    // Conserved: p_phi = I1 phi' sin^2 + I3 w3 cos, p_psi = I3 w3, E. With u = cos(theta),
    // a = p_psi / I1, b = p_phi / I1, beta = 2 M g l / I1, alpha = sin^2 phi'^2 + beta u0 (theta' = 0):
    //   u'^2 = f(u) = (alpha - beta u)(1 - u^2) - (b - a u)^2,   phi' = (b - a u) / (1 - u^2).
    const double u0 = std::cos(theta0), s0 = 1 - u0 * u0;
    const double a = I3 * spin3 / I1;
    const double b = phidot0 * s0 + a * u0;
    const double beta = 2 * mgl / I1;
    const double alpha = s0 * phidot0 * phidot0 + beta * u0;
    // f is a cubic with leading coefficient beta and a root at u0: f(u) = beta (u - u0)(u^2 + p u + q).
    // Expand f: beta u^3 - (alpha + a^2) u^2 + (2ab - beta) u + (alpha - b^2); divide by (u - u0).
    const double c3 = beta, c2 = -(alpha + a * a), c1 = 2 * a * b - beta;
    const double q2 = c3, q1 = c2 + u0 * q2, q0 = c1 + u0 * q1;  // synthetic division
    const double p = q1 / q2, q = q0 / q2;
    const double disc = std::sqrt(std::max(p * p / 4 - q, 0.0));
    const double ra = -p / 2 - disc, rb = -p / 2 + disc;  // ra < rb; rb > 1 for a heavy top
    // The motion lies between u0 and the root of the quadratic inside [-1, 1].
    const double other = (ra >= -1 && ra <= 1) ? ra : rb;
    const double u_lo = std::min(u0, other), u_hi = std::max(u0, other);
    const double u3 = (other == ra) ? rb : ra;  // the third root, outside [-1, 1]
    TopMotion m;
    m.theta_min = std::acos(std::min(u_hi, 1.0));
    m.theta_max = std::acos(std::max(u_lo, -1.0));
    // f(u) = beta (u - u_lo)(u_hi - u)(u3 - u) on [u_lo, u_hi] (u3 > u_hi). Substituting
    // u = u_lo + (u_hi - u_lo) sin^2 s: dt = du / sqrt(f) = 2 ds / sqrt(beta (u3 - u)), s in [0, pi/2].
    // The integrands are smooth and periodic in s, so the trapezoid rule converges exponentially.
    const int N = 4096;
    double half_period = 0, phi_advance = 0;
    for (int i = 0; i < N; ++i) {
        const double s = (i + 0.5) * (std::numbers::pi / 2) / N;
        const double sn = std::sin(s);
        const double u = u_lo + (u_hi - u_lo) * sn * sn;
        const double w = 2 / std::sqrt(beta * (u3 - u)) * ((std::numbers::pi / 2) / N);
        half_period += w;
        phi_advance += w * (b - a * u) / (1 - u * u);
    }
    m.nutation_period = 2 * half_period;
    m.mean_precession = phi_advance / half_period;
    return m;
}

double damped_period(double omega0, double zeta) {
    if (!(zeta >= 0 && zeta < 1)) throw std::invalid_argument("damped_period: zeta must be in [0, 1)");
    return 2 * 3.14159265358979323846 / (omega0 * std::sqrt(1 - zeta * zeta));
}

double damped_release(double omega0, double zeta, double t) {
    // x(0) = 1, x'(0) = 0.
    if (zeta < 1) {
        const double wd = omega0 * std::sqrt(1 - zeta * zeta);
        return std::exp(-zeta * omega0 * t) * (std::cos(wd * t) + zeta * omega0 / wd * std::sin(wd * t));
    }
    if (std::fabs(zeta - 1) < 1e-12) return (1 + omega0 * t) * std::exp(-omega0 * t);
    const double s = std::sqrt(zeta * zeta - 1);
    const double r1 = -omega0 * (zeta - s), r2 = -omega0 * (zeta + s);  // r2 < r1 < 0
    return (r2 * std::exp(r1 * t) - r1 * std::exp(r2 * t)) / (r2 - r1);
}

double damped_settle_time(double omega0, double zeta, double fraction) {
    if (!(zeta >= 1)) throw std::invalid_argument("damped_settle_time: zeta must be >= 1 (monotonic return)");
    if (!(fraction > 0 && fraction < 1)) throw std::invalid_argument("damped_settle_time: fraction must be in (0, 1)");
    double lo = 0, hi = 1 / omega0;
    while (damped_release(omega0, zeta, hi) > fraction) hi *= 2;
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
        const double mid = 0.5 * (lo + hi);
        (damped_release(omega0, zeta, mid) > fraction ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

double simple_pendulum_period(double length, double g, double theta0) {
    const double s = std::sin(theta0 / 2);
    return 4 * std::sqrt(length / g) * elliptic_k(s * s);
}

double explicit_euler_growth(double h, double omega) { return (h * omega) * (h * omega); }

double symplectic_euler_max_deviation(double h, double omega) {
    const double e = 0.5 * h * omega;
    return e / (1 - e);
}

double verlet_max_deviation(double h, double omega) { return 0.25 * (h * omega) * (h * omega); }

double chain_mode_frequency(double k, double m, int n, int j) {
    return 2 * std::sqrt(k / m) * std::sin(j * 3.14159265358979323846 / (2.0 * (n + 1)));
}

double spin_perturbation_rate(double I1, double I2, double I3, double omega, int axis) {
    if (!(I1 < I2 && I2 < I3)) throw std::invalid_argument("spin_perturbation_rate: needs I1 < I2 < I3");
    switch (axis) {
        case 1: return omega * std::sqrt((I2 - I1) * (I3 - I1) / (I2 * I3));
        case 2: return omega * std::sqrt((I2 - I1) * (I3 - I2) / (I1 * I3));
        case 3: return omega * std::sqrt((I3 - I1) * (I3 - I2) / (I1 * I2));
        default: throw std::invalid_argument("spin_perturbation_rate: axis must be 1, 2 or 3");
    }
}

double incline_acceleration(double g, double theta, double mu) { return g * (std::sin(theta) - mu * std::cos(theta)); }

RigidParams rigid_params(const Model& model, const State& state) {
    RigidParams r;
    const Diagnostics d = compute_diagnostics(model, state);
    r.mass = d.mass;
    r.com = d.com;
    r.pivot = d.com;
    if (model.pivot >= 0)
        for (int c = 0; c < 3; ++c) r.pivot[c] = state.x[3 * std::size_t(model.pivot) + c];
    r.inertia_pivot = inertia_about(model, state, r.pivot);
    return r;
}

}  // namespace hooke::theory
