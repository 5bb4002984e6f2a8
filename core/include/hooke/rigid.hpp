#pragma once
/// Rigid-body reference (PHYSICS.md section 6): the same particles as a scene, moving as one rigid
/// body. Quaternion + body-frame angular velocity, Euler's equations I w' = tau - w x I w with the
/// gravity torque about the pinned particle (free flight of the centre of mass when nothing is
/// pinned), integrated by DOP853 at rtol = atol = 1e-12. It predicts where every particle would be,
/// so a flexible run can be compared against rigid theory. Springs and planes do not act on it.
#include <array>
#include <vector>

#include "hooke/diagnostics.hpp"
#include "hooke/model.hpp"
#include "hooke/ode.hpp"

namespace hooke {

/// Options of the rigid reference's integrator: DOP853, rtol = atol = 1e-12.
ode::Options rigid_reference_options();

class RigidBody {
public:
    /// The body made of `model`'s particles at `state` (masses, positions, velocities).
    /// Pivot: the model's first pinned particle (all pinned particles must coincide with it);
    /// otherwise the centre of mass. The initial angular velocity is I^-1 L of the particles'
    /// velocities (exact when they move rigidly). Throws std::invalid_argument when the particles
    /// are collinear (singular inertia) or several distinct particles are pinned.
    RigidBody(const Model& model, const State& state, ode::Options options = rigid_reference_options());

    /// Integrate to time t (>= time()). Throws ode::OdeError if the solver cannot continue.
    void advance_to(double t);
    double time() const { return t_; }

    bool pinned() const { return pinned_; }
    double mass() const { return mass_; }             ///< [kg]
    /// Inertia about the origin (pivot or centre of mass) in the body frame = world frame at t0 [kg m^2].
    const Mat3& inertia_body() const { return inertia_; }
    /// Rotation body -> world (row-major) of the current orientation.
    Mat3 rotation() const;
    /// Unit quaternion (w, x, y, z), body -> world.
    std::array<double, 4> quaternion() const;
    Vec3 omega_body() const { return {y_[4], y_[5], y_[6]}; }  ///< [rad/s]
    Vec3 omega_world() const;                                ///< [rad/s]
    Vec3 origin() const { return {y_[7], y_[8], y_[9]}; }     ///< pivot or centre of mass [m]
    Vec3 com() const;                                        ///< centre of mass [m]
    Vec3 com_velocity() const;                               ///< [m/s]
    /// Angular momentum about the pivot (pinned) or the centre of mass (free), world frame [kg m^2/s].
    Vec3 angular_momentum() const;
    /// Kinetic + gravitational energy [J] (the same zero as the flexible model's gravity term).
    double energy() const;
    /// Where every particle would be (3n, model order; pinned ones where they started) [m].
    void positions(double* x) const;
    /// Rigid velocities v = v_origin + w x r [m/s] (3n, model order; pinned ones zero).
    void velocities(double* v) const;
    /// A State of the model at the rigid motion (t, x, v; W = 0).
    State predicted_state() const;
    const ode::Stats& stats() const { return stepper_.stats(); }

private:
    void rhs(const double* y, double* dydt) const;

    std::size_t n_ = 0;
    bool pinned_ = false;
    double mass_ = 0;
    Mat3 inertia_{}, inertia_inv_{};
    Vec3 com_body_{};              // centre of mass relative to the origin, body frame [m]
    Vec3 gravity_{};               // [m/s^2]
    std::vector<double> r_body_;   // particle offsets from the origin, body frame (3n) [m]
    std::vector<bool> is_pinned_;  // (n)
    std::vector<double> y_;        // q (4), w_body (3), origin (3), origin velocity (3)
    double t_ = 0;
    ode::EmbeddedStepper stepper_;
};

/// Kabsch: the rotation angle [deg] of the mass-weighted best-fit rotation taking the particles
/// at `xa` onto those at `xb` (both 3n, model order; centroids removed).
double orientation_difference_deg(const Model& model, const double* xa, const double* xb);
/// Mass-weighted centre of mass of 3n positions [m].
Vec3 centre_of_mass(const Model& model, const double* x);

// The closed forms (pendulum period, symmetric top) are in hooke/theory.hpp.

}  // namespace hooke
