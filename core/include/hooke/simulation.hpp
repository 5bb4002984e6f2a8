#pragma once
/// Simulation: the facade every front end (CLI, server, wasm) drives.
/// Owns the scene spec, the compiled model, the state, the integrator and the blow-up monitor.
/// Edits are validated like a scene: a rejected edit throws SceneError and changes nothing;
/// an accepted edit builds a new model revision and keeps the state (remapped by particle id).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "hooke/auto_select.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/integrator.hpp"
#include "hooke/model.hpp"
#include "hooke/readouts.hpp"
#include "hooke/scene.hpp"

namespace hooke {

enum class RunStatus { ok, unstable };

/// A detected blow-up: the run stopped at the last good state.
struct BlowUp {
    double t_detected = 0;   ///< time at which the bad state was seen [s]
    double t_good = 0;       ///< time of the restored last good state [s]
    double h = 0;            ///< step in use [s]
    double omega_max = 0;    ///< [rad/s]
    double stable_dt = 0;    ///< largest stable step for the integrator in use [s]
    std::string reason;      ///< "non-finite state" or "energy grew by ... J"
    std::string message;     ///< the full report (instability_message)
    /// `message` as a code and its numbers (docs/protocol.md, "Message codes"): an
    /// instability_report() code, or "step_failed"; the reason's code in reason_code
    /// ("non_finite", "energy_grew" with params excess and excess_limit, or "step_failed").
    std::string code;
    std::string reason_code;
    MessageParams params;
};

/// A copy of everything needed to come back to this moment (state and model revision).
struct Snapshot {
    SceneSpec spec;
    State state;
    double energy_reference = 0;
    std::uint64_t revision = 0;
    double user_work = 0;  ///< Simulation::user_work() [J]
};

/// The user's drag spring as the Simulation keeps it (by particle id, so it survives edits).
struct DragState {
    std::string id;        ///< the dragged particle
    Vec3 target{0, 0, 0};  ///< [m]
    double k = 0;          ///< [N/m]
    double c = 0;          ///< [kg/s]
};

class Simulation {
public:
    /// A scene whose integrator is "auto" runs with the integrator the accuracy dial picks
    /// (hooke/auto_select.hpp); spec() then names the chosen one and auto_choice() says why.
    explicit Simulation(SceneSpec spec, Limits limits = {});
    /// Parse + compile; throws SceneError.
    static Simulation from_json_text(std::string_view text, Limits limits = {});

    Simulation(Simulation&&) noexcept;
    Simulation& operator=(Simulation&&) noexcept;
    ~Simulation();

    const SceneSpec& spec() const { return spec_; }
    const Model& model() const { return model_; }
    const State& state() const { return state_; }
    const Limits& limits() const { return limits_; }
    const Integrator& integrator() const { return *integrator_; }
    double dt() const { return spec_.integrator.dt; }
    std::uint64_t revision() const { return revision_; }

    /// Advance `n` steps (stops early on a blow-up). Returns the status after stepping.
    RunStatus step(std::size_t n = 1);
    /// Advance until state().t >= t_end (last step not shortened); stops early on a blow-up.
    RunStatus run_until(double t_end);
    RunStatus status() const { return blowup_ ? RunStatus::unstable : RunStatus::ok; }
    const std::optional<BlowUp>& blowup() const { return blowup_; }
    /// Clear the blow-up flag (after the user changed dt or the model) so stepping may resume.
    void clear_blowup() { blowup_.reset(); }

    /// Accumulated statistics since load/reset.
    std::uint64_t steps_taken() const { return steps_; }
    std::uint64_t force_evals() const { return force_evals_; }
    std::uint64_t rejected_steps() const { return rejected_; }
    std::uint64_t solver_iterations() const { return solver_iterations_; }
    /// Largest relative constraint residual left after a step (rattle, rattle4; 0 for the others).
    double max_constraint_residual() const { return max_constraint_residual_; }

    Diagnostics diagnostics() const { return compute_diagnostics(model_, state_); }
    /// The advisor's report: with its pilots (warnings, implicit limits) for the state the model
    /// was installed in, computed on the first call after a load, edit or reset; during a run it is
    /// re-linearised (warm-started, no pilots, warnings kept) whenever the state has moved far
    /// from where it last looked (strain or rotation rate), and advice_revision() then moves on.
    const StabilityReport& advisor() const;
    /// Counts the advisor's re-evaluations (a front end refreshes its gauge when it changes).
    std::uint64_t advice_revision() const { return advice_revision_; }
    std::uint64_t hash() const { return state_hash(state_); }
    /// E0 plus work injected by edits: the monitor's reference for E + W [J].
    double energy_reference() const { return energy_reference_; }

    Snapshot snapshot() const;
    void restore(const Snapshot& snap);
    /// Back to the scene's initial state (with the current, possibly edited, parameters).
    void reset();
    /// Replace the whole scene (validated first; on error nothing changes).
    void load(SceneSpec spec);

    // ---- live edits (particles by id; springs by scene index, spring_index() resolves an id) ----
    void set_particle_mass(std::string_view id, double m);
    void set_particle_position(std::string_view id, const Vec3& x);
    void set_particle_velocity(std::string_view id, const Vec3& v);
    void set_particle_pinned(std::string_view id, bool pinned);
    /// Adds a particle at the end of the scene order; returns its id.
    std::string add_particle(const ParticleSpec& p);
    /// Removes the particle and every spring attached to it.
    void remove_particle(std::string_view id);
    void set_spring(std::size_t index, std::optional<double> k, std::optional<double> c,
                    std::optional<double> rest);
    /// Adds a spring; rest length defaults to the particles' current distance. `id` (default: a
    /// free "s<k>") must be unused; `at` is its scene index (default: the end; the springs from
    /// there on move up by one). Returns its index.
    std::size_t add_spring(std::string_view a, std::string_view b, double k, double c,
                           std::optional<double> rest = std::nullopt, std::string_view id = {},
                           std::optional<std::size_t> at = std::nullopt);
    void remove_spring(std::size_t index);
    /// Scene index of the spring with this id; throws SceneError at `pointer` when there is none.
    std::size_t spring_index(std::string_view id, const std::string& pointer = "/id") const;
    void set_gravity(const Vec3& g);
    void set_integrator(std::string_view name);
    void set_dt(double dt);
    /// One edit as JSON, e.g. {"op":"set_spring","index":3,"k":2e5}. Errors name the field
    /// ("/k: must be > 0, got -5"). See docs/scene-format.md, "Live edits".
    void apply_edit(const nlohmann::json& edit);
    /// What accepted edits changed, as the model now has it (the page shows these values and
    /// applies nothing itself): {dt, integrator, springs: [{index, id, k, c, rest}],
    /// particles: [{index (model order), id, m, pinned}]}, one entry per spring or particle
    /// that an edit named and that still exists.
    nlohmann::json edited_values(const nlohmann::json& edits) const;

    // ---- bulk edits (core/sim/bulk_edits.cpp): one install, all or nothing ----
    /// Springs by scene index: k and c set, or scaled by scale_k / scale_c (not both per field).
    void set_springs(const std::vector<std::size_t>& indices, std::optional<double> k, std::optional<double> c,
                     std::optional<double> scale_k, std::optional<double> scale_c);
    /// Particles by id: mass set or scaled, pinned set.
    void set_particles(const std::vector<std::string>& ids, std::optional<double> m, std::optional<double> scale_m,
                       std::optional<bool> pinned);
    /// A plane by scene index; a given normal is normalised by compile().
    struct PlaneEdit {
        std::optional<double> friction, strength, damping, reach;
        std::optional<Vec3> normal, point;
    };
    void set_plane(std::size_t index, const PlaneEdit& edit);

    // ---- the user's drag spring (core/sim/drag.cpp, docs/protocol.md "grab") ----
    /// Attach a spring (rest length 0, dashpot c) from free particle `id` to `target`. k defaults
    /// to drag_stiffness(id), c to critical damping of the particle alone, 2 sqrt(k m). The spring's
    /// energy at the grab is work done by the user: energy_reference() and user_work() move by it.
    /// Throws SceneError (pointers "/particle", "/target", "/k", "/c").
    void grab(std::string_view id, const Vec3& target, std::optional<double> k = std::nullopt,
              std::optional<double> c = std::nullopt);
    /// Move the spring's end: the change of its energy at the current positions is the user's work.
    void drag_to(const Vec3& target);
    /// Detach the spring (its energy leaves with it, as negative user work). No-op without one.
    void release();
    const std::optional<DragState>& drag() const { return drag_; }
    /// The default stiffness for particle `id`: m omega^2 with omega = min(drag_omega_max, 0.1 / dt),
    /// so h sqrt(k/m) <= 0.1 at the current dt, far inside every explicit method's limit.
    double drag_stiffness(std::string_view id) const;
    static constexpr double drag_omega_max = 25.0;  ///< [rad/s], a hand's soft pull (4 Hz)
    /// Largest h sqrt(k/m) a grab accepts with an explicit k [-].
    static constexpr double drag_h_omega_max = 1.0;
    /// Work done on the system by the user's drag spring since load (moves of its end) [J].
    double user_work() const { return user_work_; }

    /// The live readouts (period, top's nutation and precession), fed every step while enabled.
    void enable_readouts(bool on) { readouts_on_ = on; }
    Readouts& readouts() { return readouts_; }
    const Readouts& readouts() const { return readouts_; }

    /// The accuracy dial's choice when the scene asked for "auto" (nullopt otherwise).
    const std::optional<AutoChoice>& auto_choice() const { return auto_choice_; }

private:
    void install(SceneSpec spec, State state, bool keep_energy_reference);
    /// Put the drag spring (drag_) into a freshly compiled model; drops it when its particle is gone or pinned.
    void attach_drag(Model& model);
    /// The drag spring changed in model_: caches and the monitor's checkpoint start here.
    void drag_changed();
    void edit_spec(const std::function<void(SceneSpec&)>& change, const char* what);
    /// Checks the state; energy growth only when `energy` (every few steps). Restores the last good state on a blow-up.
    void check_monitor(bool energy);
    /// Why `s` is not a good state (empty when it is): non-finite, or (with `energy`) E + W too high.
    std::string problem(const State& s, bool energy) const;
    /// problem() as a code ("non_finite", "energy_grew"; empty: none) with its numbers.
    CodedMessage problem_report(const State& s, bool energy) const;
    /// The integrator could not take a step: stop at the last good state with its reason.
    void fail_step(const std::string& why);
    /// Common end of a stop: the current state becomes the checkpoint; fills `b` from the advisor.
    StabilityReport stop(BlowUp& b, const std::string& reason);
    /// The stepping loop of step() (may throw from the integrator).
    void step_unguarded(std::size_t n);
    /// Re-linearise the advice at the current state when it has moved far from the last look.
    void follow_advice();

    // Configuration: what is simulated (set by install(), changed by edits and restore).
    SceneSpec spec_;                          ///< the scene as loaded, with every edit applied
    Limits limits_;                           ///< the particle and spring limits scenes are checked against
    Model model_;                             ///< compiled from spec_
    std::unique_ptr<Integrator> integrator_;  ///< the method of spec_.integrator

    // Run-time state: where the run is.
    State state_;                  ///< the current state
    Workspace ws_;                 ///< the integrator's scratch arrays (sized by the first steps)
    State checkpoint_;             ///< the last state the monitor accepted; a blow-up goes back to it
    double energy_reference_ = 0;  ///< E + W at install, moved by the work edits inject [J]
    double energy_scale_ = 1;      ///< the size of the energies; the monitor's margin is relative to it [J]
    std::optional<BlowUp> blowup_; ///< set while the run is stopped by a blow-up
    std::optional<AutoChoice> auto_choice_;  ///< the accuracy dial's choice, when the scene asked for "auto"
    std::uint64_t revision_ = 0;   ///< counts installs (load, edit, restore)
    std::uint64_t steps_ = 0, force_evals_ = 0, rejected_ = 0, solver_iterations_ = 0;  ///< totals of the run
    double max_constraint_residual_ = 0;  ///< largest constraint residual of the run (constraint methods) [m]
    std::uint64_t steps_since_check_ = 0;  ///< steps since the monitor's last check
    mutable std::optional<StabilityReport> advice_;  ///< the advisor's report, empty until asked for after an install
    mutable std::uint64_t advice_revision_ = 0;      ///< counts the reports advice_ has held
    std::uint64_t steps_since_advice_ = 0;           ///< steps since the advice was last re-linearised
    /// The last re-linearisation's work, and the run's force evaluations and solver iterations
    /// when the advice was last made: follow_advice() bounds its share of the stepping.
    mutable double last_refresh_work_ = 0;
    mutable std::uint64_t advice_evals_ = 0, advice_solves_ = 0;
    std::optional<DragState> drag_;  ///< the user's drag spring, while one is attached
    double user_work_ = 0;           ///< work of the drag spring's moves [J]
    bool readouts_on_ = false;       ///< feed readouts_ every step
    Readouts readouts_;              ///< period and top readouts of the run since the last install
};

}  // namespace hooke
