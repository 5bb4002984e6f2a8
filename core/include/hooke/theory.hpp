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

/// Rigid-body parameters of a compiled model in its current state.
struct RigidParams {
    double mass = 0;         ///< [kg]
    Vec3 com{};              ///< [m]
    Mat3 inertia_pivot{};    ///< about the pivot (first pinned particle), else the centre of mass [kg m^2]
    Vec3 pivot{};            ///< [m]
};
RigidParams rigid_params(const Model& model, const State& state);

}  // namespace hooke::theory
