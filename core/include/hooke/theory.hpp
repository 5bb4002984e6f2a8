#pragma once
/// Closed-form rigid-body theory (PHYSICS.md section 6) that lessons and tests compare against.
#include "hooke/diagnostics.hpp"

namespace hooke::theory {

/// Complete elliptic integral of the first kind K(m), parameter m = k^2 in [0, 1) (AGM, to round-off).
double elliptic_k(double m);

/// Period of a rigid pendulum: T = 4 sqrt(I_p / (M g d)) K(sin^2(theta0 / 2)) [s].
/// I_p: moment of inertia about the pivot axis [kg m^2], M g d: gravity torque scale [N m], theta0: amplitude [rad].
double pendulum_period(double inertia_pivot, double mgd, double theta0);

/// Symmetric heavy top with a fixed tip, released with theta' = 0 (Goldstein's u = cos theta form).
struct TopMotion {
    double theta_min = 0, theta_max = 0;  ///< nutation range [rad]
    double nutation_period = 0;           ///< [s]
    double mean_precession = 0;           ///< mean phi' over a nutation period [rad/s]
};
/// I1: transverse inertia about the tip, I3: axial, mgl: M g l [N m], theta0: initial tilt [rad],
/// spin3: body spin omega_3 [rad/s], phidot0: initial precession rate [rad/s].
TopMotion symmetric_top(double I1, double I3, double mgl, double theta0, double spin3, double phidot0);

// ---- Closed forms of the course lessons (docs/physics.md; PHYSICS.md section 7) ----

/// Damped oscillator m x'' + c x' + k x = 0 with omega0 = sqrt(k/m), zeta = c / (2 sqrt(k m)).
/// Period of the underdamped motion 2 pi / (omega0 sqrt(1 - zeta^2)) [s] (zeta < 1).
double damped_period(double omega0, double zeta);
/// x(t) / x(0) for a release from rest, any zeta >= 0 [-].
double damped_release(double omega0, double zeta, double t);
/// First time x(t) / x(0) falls to `fraction` (0 < fraction < 1) for zeta >= 1, where x decreases
/// monotonically from a release at rest [s].
double damped_settle_time(double omega0, double zeta, double fraction);

/// Simple pendulum of length L in gravity g released from rest at theta0 [rad]:
/// T = 4 sqrt(L/g) K(sin^2(theta0/2)) [s].
double simple_pendulum_period(double length, double g, double theta0);

/// One undamped oscillator of frequency omega with step h (PHYSICS.md section 7):
/// explicit Euler multiplies v^2 + omega^2 x^2 by 1 + (h omega)^2 per step (returns (h omega)^2);
double explicit_euler_growth(double h, double omega);
/// symplectic Euler (v first) keeps v^2 + omega^2 x^2 - h omega^2 x v, so E / E0 stays within
/// [1/(1 + h omega/2), 1/(1 - h omega/2)] for a release from rest: returns the largest |E - E0| / E0;
double symplectic_euler_max_deviation(double h, double omega);
/// velocity Verlet keeps v^2 + omega^2 (1 - (h omega)^2/4) x^2: largest |E - E0| / E0 = (h omega)^2 / 4.
double verlet_max_deviation(double h, double omega);

/// Normal mode j = 1..n of n equal masses m joined by n + 1 springs k between fixed walls:
/// omega_j = 2 sqrt(k/m) sin(j pi / (2 (n + 1))) [rad/s].
double chain_mode_frequency(double k, double m, int n, int j);

/// Torque-free body with principal moments I1 < I2 < I3 spinning at omega about axis `axis`
/// (1, 2 or 3): for axes 1 and 3 the frequency of a small wobble [rad/s]; for axis 2 the growth
/// rate lambda = omega sqrt((I2 - I1)(I3 - I2) / (I1 I3)) of a small perturbation [1/s].
double spin_perturbation_rate(double I1, double I2, double I3, double omega, int axis);

/// Block sliding down an incline of angle theta with Coulomb friction mu (tan theta > mu):
/// a = g (sin theta - mu cos theta) [m/s^2].
double incline_acceleration(double g, double theta, double mu);

/// Rigid-body parameters of a compiled model in its current state.
struct RigidParams {
    double mass = 0;         ///< [kg]
    Vec3 com{};              ///< [m]
    Mat3 inertia_pivot{};    ///< about the pivot (first pinned particle), else the centre of mass [kg m^2]
    Vec3 pivot{};            ///< [m]
};
RigidParams rigid_params(const Model& model, const State& state);

}  // namespace hooke::theory
