// Closed forms of PHYSICS.md section 6: rigid pendulum period and the heavy symmetric top.
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "hooke/rigid.hpp"

namespace hooke {

double elliptic_k(double m) {
    if (!(m >= 0 && m < 1)) throw std::invalid_argument("elliptic_k: parameter m must be in [0, 1)");
    // K(m) = pi / (2 AGM(1, sqrt(1 - m))); the AGM converges quadratically.
    double a = 1, b = std::sqrt(1 - m);
    for (int i = 0; i < 60 && std::fabs(a - b) > 1e-16 * a; ++i) {
        const double an = 0.5 * (a + b);
        b = std::sqrt(a * b);
        a = an;
    }
    return std::numbers::pi / (a + b);
}

double pendulum_period(double inertia_pivot, double mass, double g, double d, double theta0) {
    const double s = std::sin(0.5 * theta0);
    return 4 * std::sqrt(inertia_pivot / (mass * g * d)) * elliptic_k(s * s);
}

TopTheory symmetric_top(double i1, double i3, double mgl, double omega, double theta0) {
    if (!(i1 > 0 && i3 > 0 && mgl > 0)) throw std::invalid_argument("symmetric_top: need I1, I3, M g l > 0");
    TopTheory r;
    const double a = i3 * omega / i1;     // a = I3 omega / I1
    const double beta = 2 * mgl / i1;     // beta = 2 M g l / I1
    const double u0 = std::cos(theta0);
    // Released without precession: u'^2 = (u0 - u) [beta (1 - u^2) - a^2 (u0 - u)]
    //   = (u0 - u) beta (u - u1)(u2 - u), u1,2 the roots of u^2 - (a^2/beta) u - (1 - a^2 u0 / beta).
    const double p = a * a / beta;
    const double q = 1 - a * a * u0 / beta;
    const double disc = std::sqrt(p * p + 4 * q);
    const double u2 = 0.5 * (p + disc);
    const double u1 = -2 * q / (p + disc);  // the other root, written without cancellation
    r.u0 = u0;
    r.u1 = u1;
    r.u2 = u2;
    r.theta_max_deg = std::acos(std::max(-1.0, u1)) * 180 / std::numbers::pi;
    const double m = (u0 - u1) / (u2 - u1);
    const double lambda = 0.5 * std::sqrt(beta * (u2 - u1));
    const double K = elliptic_k(m);
    r.nutation_period = 2 * K / lambda;
    // u = u1 + (u0 - u1) sn^2(lambda t', m) (then u2 - u = (u2 - u1) dn^2); with psi the Jacobi
    // amplitude of lambda t', dt = dpsi / (lambda sqrt(1 - m sin^2 psi)), so mean(phi') = int_0^{pi/2} phi'(u) / sqrt(1 - m sin^2 psi) dpsi / K.
    // The integrand is smooth and pi-periodic in psi: the trapezoidal rule converges geometrically.
    const int N = 4096;
    double sum = 0;
    for (int i = 0; i <= N; ++i) {
        const double psi = 0.5 * std::numbers::pi * i / N;
        const double s2 = std::sin(psi) * std::sin(psi);
        const double u = u1 + (u0 - u1) * s2;
        const double phidot = a * (u0 - u) / (1 - u * u);  // phi' = a (u0 - u) / (1 - u^2)
        const double w = (i == 0 || i == N) ? 0.5 : 1.0;
        sum += w * phidot / std::sqrt(1 - m * s2);
    }
    r.mean_precession = sum * (0.5 * std::numbers::pi / N) / K;
    return r;
}

}  // namespace hooke
