#pragma once
/// Factories of the adaptive and implicit integrators (issue 3); registry.cpp maps names to them.
#include <memory>

#include "hooke/integrator.hpp"

namespace hooke {

std::unique_ptr<Integrator> make_rk45(const IntegratorSpec&);
std::unique_ptr<Integrator> make_dop853(const IntegratorSpec&);
std::unique_ptr<Integrator> make_implicit_euler(const IntegratorSpec&);
std::unique_ptr<Integrator> make_implicit_midpoint(const IntegratorSpec&);

}  // namespace hooke
