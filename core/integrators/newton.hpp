#pragma once
/// Shared state of the implicit integrators (internal header): the force Jacobian of the current
/// model (rebuilt only when the model's particles or springs change), the linear solver and the
/// buffers of one step, plus the options of the integrator block:
///   solver: 0 automatic (sparse LDLT up to direct_max_dofs unknowns, else CG), 1 LDLT, 2 CG;
///   direct_max_dofs, cg_tol, cg_max_iter; newton_tol, newton_max_iter (implicit midpoint).
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "forces/jacobian.hpp"
#include "hooke/integrator.hpp"

namespace hooke::detail {

struct ImplicitCore {
    std::unique_ptr<ForceJacobian> jac;
    JacobianSolver solver;
    double newton_tol = 1e-12;  ///< Newton stops when max|delta v| <= tol * max|v|
    int newton_max_iter = 25;
    std::vector<double> f, b, dv, delta, xs, vs;  // f, xs, vs: 3n; b, dv, delta: 3 n_free

    ImplicitCore(const IntegratorSpec& spec, const std::string& name) {
        for (const auto& option : spec.options) {
            // (no structured bindings: emscripten 3.1.6's clang cannot capture them in a lambda)
            const std::string& key = option.first;
            const double value = option.second;
            auto bad = [&](const char* why) {
                return std::invalid_argument(name + ": option '" + key + "' " + why + ", got " + std::to_string(value));
            };
            if (!std::isfinite(value)) throw bad("must be finite");
            if (key == "solver") {
                if (value != 0 && value != 1 && value != 2) throw bad("must be 0 (auto), 1 (LDLT) or 2 (CG)");
                solver.options().kind = static_cast<JacobianSolver::Kind>(int(value));
            } else if (key == "direct_max_dofs") {
                if (!(value >= 0)) throw bad("must be >= 0");
                solver.options().direct_max_dofs = std::size_t(value);
            } else if (key == "cg_tol") {
                if (!(value > 0 && value < 1)) throw bad("must be in (0, 1)");
                solver.options().cg_tol = value;
            } else if (key == "cg_max_iter") {
                if (!(value >= 1)) throw bad("must be >= 1");
                solver.options().cg_max_iter = int(value);
            } else if (key == "newton_tol") {
                if (!(value > 0 && value < 1)) throw bad("must be in (0, 1)");
                newton_tol = value;
            } else if (key == "newton_max_iter") {
                if (!(value >= 1)) throw bad("must be >= 1");
                newton_max_iter = int(value);
            } else {
                throw std::invalid_argument(name + ": unknown option '" + key +
                                            "' (known: solver, direct_max_dofs, cg_tol, cg_max_iter, "
                                            "newton_tol, newton_max_iter)");
            }
        }
    }

    /// Size the buffers and the Jacobian for `m`; allocates only when the model changed.
    /// Returns true when anything was rebuilt (cached forces are then stale).
    bool prepare(const Model& m, const State& s) {
        bool rebuilt = false;
        if (!jac || !jac->matches(m)) {
            jac = std::make_unique<ForceJacobian>(m);
            solver.reset();
            rebuilt = true;
        }
        const std::size_t n3 = 3 * m.n, f3 = 3 * m.n_free;
        if (f.size() != n3) {
            f.assign(n3, 0.0);
            xs.assign(n3, 0.0);
            vs.assign(n3, 0.0);
            rebuilt = true;
        }
        if (b.size() != f3) {
            b.assign(f3, 0.0);
            dv.assign(f3, 0.0);
            delta.assign(f3, 0.0);
        }
        // Stage buffers carry the pinned particles' (constant) positions and zero velocities.
        std::copy(s.x.begin() + long(f3), s.x.end(), xs.begin() + long(f3));
        std::fill(vs.begin() + long(f3), vs.end(), 0.0);
        return rebuilt;
    }
};

}  // namespace hooke::detail
