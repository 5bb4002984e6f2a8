#pragma once
/// Factories of the built-in integrators; registry.cpp maps names to them.
#include <memory>

#include "hooke/integrator.hpp"

namespace hooke {

std::unique_ptr<Integrator> make_explicit_euler(const IntegratorSpec&);
std::unique_ptr<Integrator> make_symplectic_euler(const IntegratorSpec&);
std::unique_ptr<Integrator> make_verlet(const IntegratorSpec&);
std::unique_ptr<Integrator> make_rk4(const IntegratorSpec&);

}  // namespace hooke
