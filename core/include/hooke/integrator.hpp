#pragma once
/// Interchangeable time integrators: one interface, chosen by name.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hooke/model.hpp"

namespace hooke {

/// Scratch memory reused across steps (sized once per model; no allocation inside a step).
struct Workspace {
    std::vector<std::vector<double>> vec;  ///< scratch vectors of 3n doubles each
    bool cache_valid = false;              ///< integrator caches (e.g. Verlet's force) are current
    std::size_t sized_for = 0;             ///< 3n these vectors were sized for
    /// Ensure `count` scratch vectors of 3n doubles. Invalidates caches when the size changes.
    void reserve(const Model& model, std::size_t count);
    double* operator[](std::size_t i) { return vec[i].data(); }
};

/// What one step did.
struct StepStats {
    int force_evals = 0;          ///< evaluations of f(t, x, v)
    int accepted = 1;             ///< accepted steps (1 for fixed-step methods)
    int rejected = 0;             ///< rejected trial steps (adaptive methods)
    int solver_iterations = 0;    ///< linear/Newton iterations (implicit methods)
    double h = 0;                 ///< step actually taken [s]
    double error_estimate = 0;    ///< scaled local error (adaptive methods)
    double constraint_residual = 0;  ///< largest relative constraint residual left (rattle, rattle4)
};

class Integrator {
public:
    virtual ~Integrator() = default;
    virtual std::string_view name() const = 0;
    /// Human label, e.g. "RK4".
    virtual std::string_view label() const = 0;
    /// Force evaluations per step of a fixed-step method (0 when variable).
    virtual int evals_per_step() const = 0;
    virtual bool adaptive() const { return false; }
    /// Advance `state` by one accepted step of (at most, for adaptive methods) h.
    /// Updates t, x, v and W. Does not apply the plane barrier (advance() does).
    virtual StepStats step(const Model& model, State& state, Workspace& ws, double h) = 0;
    /// Throws SceneError (pointers into the scene) when this method cannot run `model`, e.g. a
    /// constraint between two pinned particles. Called once per compiled model.
    virtual void check_model(const Model& model) const { (void)model; }
};

/// Names accepted by make_integrator(), e.g. "explicit_euler", "symplectic_euler", "verlet", "rk4".
const std::vector<std::string>& integrator_names();
/// What the registry knows of each integrator, in the order of integrator_names().
struct IntegratorInfo {
    std::string name;   ///< e.g. "rk4"
    std::string label;  ///< e.g. "RK4"
    bool adaptive;      ///< chooses its own step (dt is the largest step)
    bool implicit;      ///< solves a linear system per step (unconditionally stable)
};
const std::vector<IntegratorInfo>& integrator_infos();
bool is_integrator(std::string_view name);
/// Create an integrator; options come from the scene's integrator block. Throws std::invalid_argument.
std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorSpec& spec = {});

/// One accepted step followed by the plane barrier (PHYSICS.md 1): the unit every front end uses.
StepStats advance(const Model& model, State& state, Workspace& ws, Integrator& integrator, double h);

}  // namespace hooke
