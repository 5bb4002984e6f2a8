#pragma once
/// Factories of the built-in integrators; registry.cpp maps names to them.
#include <memory>

#include "hooke/integrator.hpp"

namespace hooke {

// Explicit, fixed step
std::unique_ptr<Integrator> make_explicit_euler(const IntegratorSpec&);
std::unique_ptr<Integrator> make_symplectic_euler(const IntegratorSpec&);
std::unique_ptr<Integrator> make_verlet(const IntegratorSpec&);
std::unique_ptr<Integrator> make_rk4(const IntegratorSpec&);

// Explicit, adaptive step (embedded Runge-Kutta pairs)
std::unique_ptr<Integrator> make_rk45(const IntegratorSpec&);
std::unique_ptr<Integrator> make_dop853(const IntegratorSpec&);

// Implicit (Newton iterations on the force Jacobian)
std::unique_ptr<Integrator> make_implicit_euler(const IntegratorSpec&);
std::unique_ptr<Integrator> make_implicit_midpoint(const IntegratorSpec&);

}  // namespace hooke
