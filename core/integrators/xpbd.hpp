#pragma once
/// Factory of the compliant-constraint integrator (xpbd.cpp); registry.cpp maps the name to it.
#include <memory>

#include "hooke/integrator.hpp"

namespace hooke {

std::unique_ptr<Integrator> make_xpbd(const IntegratorSpec&);

}  // namespace hooke
