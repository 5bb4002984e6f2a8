#pragma once
/// What limits the step of a constraint integrator (rattle, rattle4): not omega_max of the springs
/// made constraints, but the fastest motion they leave to be integrated.
#include "hooke/diagnostics.hpp"

namespace hooke::detail {

struct ConstraintMotion {
    double omega_soft = 0;     ///< largest eigenfrequency of the springs left as force elements [rad/s]
    double omega_contact = 0;  ///< stiffest plane contact at the state, sqrt(2 K / (m d^3)) [rad/s]
    double omega_body = 0;     ///< |omega| of the free particles' rotation about their centre of mass [rad/s]
    double omega_step = 0;     ///< hypot(omega_soft, omega_contact) + omega_body: limits the step [rad/s]
    std::size_t constraints = 0;  ///< springs made constraints
};

/// The motion a constraint method `integrator` integrates on this model at this state.
ConstraintMotion constraint_motion(const Model& model, const State& state, std::string_view integrator);

/// The advisor's limit for a constraint method: stable_dt = stability_limit(integrator) / omega_step,
/// h_omega = stable_dt * omega_max (so dt * omega_max / h_omega = dt / stable_dt, as for the others),
/// and a note naming the motion that sets it.
void constraint_limit(const Model& model, const State& state, double omega_max, StabilityReport::Limit& limit);

}  // namespace hooke::detail
