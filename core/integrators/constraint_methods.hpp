#pragma once
/// Factories of the constraint integrators (springs chosen by hooke/constraints.hpp become
/// constraints); registry.cpp maps names to them.
#include <memory>

#include "hooke/constraints.hpp"
#include "hooke/integrator.hpp"

namespace hooke {

std::unique_ptr<Integrator> make_rattle(const IntegratorSpec&);
std::unique_ptr<Integrator> make_rattle4(const IntegratorSpec&);

}  // namespace hooke
