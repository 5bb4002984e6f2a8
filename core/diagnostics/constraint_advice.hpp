#pragma once
/// What limits the step of a constraint integrator (rattle, rattle4): not omega_max of the springs
/// made constraints, but the fastest motion they leave to be integrated.
#include <cstdint>
#include <vector>

#include "hooke/diagnostics.hpp"

namespace hooke::detail {

struct ConstraintMotion {
    double omega_soft = 0;     ///< largest eigenfrequency of the springs left as force elements [rad/s]
    double omega_contact = 0;  ///< stiffest plane contact at the state, sqrt(2 K / (m d^3)) [rad/s]
    double omega_load = 0;     ///< the constraint forces that carry the force elements' load (gravity,
                               ///< soft springs, contact) as a stiffness on the motions the constraints
                               ///< allow: sqrt of the largest |eigenvalue| of that linearisation [rad/s]
    double omega_body = 0;     ///< |omega| of the free particles' rotation about their centre of mass [rad/s]
    double omega_step = 0;     ///< hypot(omega_soft, omega_load, omega_contact) + omega_body: limits the step [rad/s]
    double omega_fall = 0;     ///< a pinned body's fall: the rotation rate it can gain is hypot(omega_body, 2 omega_fall) [rad/s]
    double impact_speed = 0;   ///< fastest approach to a plane a particle can reach (its speed and fall) [m/s]
    double contact_reach = 0;  ///< that plane's contact layer [m]
    double omega_impact = 0;   ///< planes as constraints: the spin an impact at impact speed can add, u / (2 r_g) [rad/s]
    bool plane_constraints = false;  ///< rattle, rattle4: planes are inequality constraints (no contact layer, omega_contact 0)
    bool load_projected = false;  ///< omega_load is the eigenvalue on the allowed motions (dense, small
                                  ///< bodies); otherwise a Gershgorin bound of the unprojected stiffness
    std::size_t constraints = 0;  ///< springs made constraints
};

/// What one advise call computes once for the constraint methods that share it: the load
/// frequency depends only on which springs are constraints and whether planes are (rattle and
/// rattle4 with the same selection, xpbd where its all-springs selection and planes agree).
struct ConstraintLoadMemo {
    struct Entry {
        std::vector<std::uint8_t> chosen;  ///< the springs made constraints
        bool plane_constraints = false;
        double omega_load = 0;
        bool projected = false;
    };
    std::vector<Entry> entries;
};

/// The motion a constraint method `integrator` integrates on this model at this state. Adds its
/// work (spring evaluations, the advisor's unit) to *work where given; reuses and fills *memo.
ConstraintMotion constraint_motion(const Model& model, const State& state, std::string_view integrator,
                                   double* work = nullptr, ConstraintLoadMemo* memo = nullptr);

/// The advisor's limit for a constraint method. rattle, rattle4: stable_dt = stability_limit(integrator)
/// / omega_step, and at most kTurn rad of body rotation per substep. xpbd (unconditionally stable):
/// the accurate step at which its numerical damping takes at most 1 % of the energy of the fastest
/// remaining motion per period of it. h_omega = stable_dt * omega_max (so dt * omega_max / h_omega =
/// dt / stable_dt, as for the others), and a note naming the motion that sets it. `omega_contact` is
/// the stiffest contact the advisor's pilot met (0 without one): it counts beside the state's own.
void constraint_limit(const Model& model, const State& state, double omega_max, double omega_contact,
                      StabilityReport::Limit& limit, double* work = nullptr, ConstraintLoadMemo* memo = nullptr);

}  // namespace hooke::detail
