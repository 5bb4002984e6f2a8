#pragma once
/// f(t, x, v): every force of the model, accumulated through one function (PHYSICS.md section 1).
/// compile() decided which terms exist; eval_accel() dispatches once to a variant that contains
/// only those terms (no plane code in a pendulum, no damping arithmetic when every c = 0).
#include "hooke/model.hpp"

namespace hooke {

/// Accelerations a = M^-1 f(x, v) for the free particles (first 3 n_free entries of `a`; the pinned
/// entries are scratch). `h` is the step being taken (friction cap m |v_t| / (2h)).
/// Returns the dissipation power P = sum c ((v_j - v_i).n)^2 + plane damping and friction power [W].
double eval_accel(const Model& model, const double* x, const double* v, double h, double* a);

/// Forces f (all 3n entries, pinned included) without dividing by mass; same power return.
double eval_force(const Model& model, const double* x, const double* v, double h, double* f);

/// Spring potential energy sum k (L - L0)^2 / 2 [J] and max strain |L - L0| / L0.
double spring_energy(const Model& model, const double* x, double* max_strain);
/// Contact potential sum K (1/d + d/Delta^2 - 2/Delta) over particles within reach [J].
double contact_energy(const Model& model, const double* x);

/// Potential k |x_p - target|^2 / 2 of the user's drag spring (0 without one) [J].
double drag_energy(const Model& model, const double* x);

/// E = kinetic + spring + gravity + contact (+ drag) over all particles [J], from raw arrays (no Diagnostics).
/// `scale` (when given) gets |kinetic| + |spring| + |gravity| + |contact|, the size of the terms
/// that E is a sum of (the energy guard's tolerance is relative to it).
double mechanical_energy(const Model& model, const double* x, const double* v, double* scale = nullptr);

/// Strain (L - L0) / L0 of a spring of length L and rest length L0 [-].
inline double strain_of(double length, double rest) { return (length - rest) / rest; }

/// Barrier (after each accepted step): any particle with d < Delta/10 is moved back to Delta/10 and
/// loses its inward normal velocity. Returns the mechanical energy this removed [J] (added to W).
double apply_barrier(const Model& model, double* x, double* v);

}  // namespace hooke
