#pragma once
/// Shared state of the implicit integrators (internal header): the force Jacobian of the current
/// model (rebuilt only when the model's particles or springs change), the linear solver and the
/// buffers of one step, plus the options of the integrator block:
///   solver: 0 automatic (sparse LDLT up to direct_max_dofs unknowns, else CG), 1 LDLT, 2 CG;
///   direct_max_dofs, cg_tol, cg_max_iter; newton_tol, newton_max_iter;
///   energy_tol: the energy guard (below) allows E + W to exceed its reference by this fraction
///   of the reference's energy scale.
///
/// Energy guard (both implicit methods): E + W may never rise above its value at the start of
/// the integrator's continuous run (E0 plus the work injected so far: none, forces are
/// conservative or dissipative) by more than energy_tol times the energy scale. A step that
/// would is retaken from its start as 2, 4, 8, ... equal sub-steps (up to 2^max_substep_depth);
/// the next step starts one level finer than the last success needed, so a run settles on a
/// depth. Needed at the extremes only (dt = 0.1 on a rotating body with k = 1e9: one linearised
/// step stretches the springs by ~ r (h omega)^2 / 2, the midpoint rule's endpoints by
/// ~ L (h omega)^2 / 8, energies ~ k L^2 (h omega)^4 whatever the solver); at ordinary steps it
/// never triggers and the methods are exactly Baraff-Witkin and the midpoint rule; it is armed only
/// when h * omega_bound > 50 (omega_bound: Gershgorin bound on omega_max).
/// Not applied to models with planes: the contact force is clamped below d_min = reach 1e-3 while
/// the accounted contact potential is not, and the barrier acts outside the integrator, so E + W
/// is not a bound the exact solution keeps there (the barrier bounds those models).
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "forces/forces.hpp"
#include "forces/jacobian.hpp"
#include "hooke/integrator.hpp"

namespace hooke::detail {

struct ImplicitCore {
    std::unique_ptr<ForceJacobian> jac;
    JacobianSolver solver;
    double newton_tol = 1e-12;  ///< Newton stops when max|delta v| <= tol * max|v|
    int newton_max_iter = 25;
    double energy_tol = 1e-7;            ///< energy guard: allowed rise / energy scale [-]
    static constexpr int max_substep_depth = 16;
    std::vector<double> f, b, dv, delta, xs, vs;  // f, xs, vs: 3n; b, dv, delta: 3 n_free
    std::vector<double> x0, v0;                   // step start (3n), for retaking it as sub-steps

    // Energy guard state: reference E + W [J] and its scale [J], the sub-step depth in use.
    double ref_total = 0, ref_scale = 0;
    int depth = 0;
    /// The guard acts only at extreme steps, h * omega_bound > kGuardHOmega. At ordinary steps the
    /// methods are exactly Baraff-Witkin and the midpoint rule, and a long run's legitimate
    /// O(h^2) energy error can never trip a run-long reference.
    static constexpr double kGuardHOmega = 50;
    bool guard_on = false;
    std::vector<double> stiffness_sum;  // sum of k over the springs at each particle [N/m] (n)

    /// Gershgorin bound on omega_max of M^-1 K: each spring block k n n^T has absolute row sums
    /// <= sqrt(3) k, so omega^2 <= max_i 2 sqrt(3) (sum of k at i) / m_i [rad/s].
    double omega_bound(const Model& m) {
        stiffness_sum.assign(m.n, 0.0);
        for (std::size_t k = 0; k < m.n_springs(); ++k) {
            stiffness_sum[m.spring_a[k]] += m.spring_k[k];
            stiffness_sum[m.spring_b[k]] += m.spring_k[k];
        }
        double w2 = 0;
        for (std::size_t p = 0; p < m.n_free; ++p) w2 = std::max(w2, 2 * std::sqrt(3.0) * stiffness_sum[p] / m.mass[p]);
        return std::sqrt(w2);
    }
    /// Decide, once per step, whether the energy guard applies at step h.
    void arm_guard(const Model& m, double h) { guard_on = h * omega_bound(m) > kGuardHOmega; }

    /// E = kinetic + spring + gravity + contact [J] at (x, v); `scale` gets the sum of magnitudes.
    static double energy(const Model& m, const double* x, const double* v, double* scale) {
        return mechanical_energy(m, x, v, scale);
    }
    /// Start a new reference (first step, or the state was changed from outside).
    void reset_guard(const Model& m, const State& s) {
        ref_total = energy(m, s.x.data(), s.v.data(), &ref_scale) + s.dissipated;
        depth = 0;
    }
    /// True when E + W at `s` is within the guard.
    bool energy_ok(const Model& m, const State& s) const {
        if (m.terms.planes || !guard_on) return true;
        const double e = energy(m, s.x.data(), s.v.data(), nullptr) + s.dissipated;
        return std::isfinite(e) && e <= ref_total + energy_tol * ref_scale + 1e-300;
    }
    void save(const State& s) {
        std::copy(s.x.begin(), s.x.end(), x0.begin());
        std::copy(s.v.begin(), s.v.end(), v0.begin());
    }
    void restore(State& s) const {
        std::copy(x0.begin(), x0.end(), s.x.begin());
        std::copy(v0.begin(), v0.end(), s.v.begin());
    }

    /// One step of h as 2^d equal sub-steps, d from one level coarser than the last step needed
    /// (the energy guard above). `substep(hs)` takes one sub-step of s, false when it is
    /// rejected; then s's x, v and W go back to the step's start, `retry()` resets what the
    /// method carries between sub-steps, and the step is retaken one level finer. Past
    /// max_substep_depth it throws std::runtime_error(`failure(t0, n)`), t0 the step's start and
    /// n the last sub-step count. Ends with s.t = t0 + h.
    template <class Substep, class Retry, class Failure>
    void take_substeps(State& s, double h, Substep&& substep, Retry&& retry, Failure&& failure) {
        const double t0 = s.t, w0 = s.dissipated;
        save(s);
        for (int d = std::max(depth - 1, 0);; ++d) {
            const long n = 1L << d;
            const double hs = h / double(n);
            bool ok = true;
            for (long i = 0; i < n && ok; ++i) ok = substep(hs);
            if (ok) {
                depth = d;
                break;
            }
            if (d == max_substep_depth) throw std::runtime_error(failure(t0, n));
            restore(s);
            s.dissipated = w0;
            retry();
        }
        s.t = t0 + h;
    }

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
            } else if (key == "energy_tol") {
                if (!(value > 0)) throw bad("must be > 0");
                energy_tol = value;
            } else {
                throw std::invalid_argument(name + ": unknown option '" + key +
                                            "' (known: solver, direct_max_dofs, cg_tol, cg_max_iter, "
                                            "newton_tol, newton_max_iter, energy_tol)");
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
            x0.assign(n3, 0.0);
            v0.assign(n3, 0.0);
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
