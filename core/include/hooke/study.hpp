#pragma once
/// Work-precision study: every integrator at several steps (or tolerances) against a
/// DOP853 (rtol = atol = 1e-12) reference of the same spring model and against the rigid-body
/// reference; sweeps of the stiffness k and of the model resolution. Front ends (`hooke study`,
/// docs/accuracy.md) only format these rows.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "hooke/scene.hpp"

namespace hooke {

struct StudyOptions {
    std::vector<std::string> integrators;  ///< default: every registered name except dop853
    /// Steps of the fixed-step methods [s]; default: the scene's dt x {4, 2, 1, 1/2, 1/4}, and for the
    /// constraint methods (rattle, rattle4, xpbd) the scene's dt x {64, 32, ..., 2, 1}.
    std::vector<double> dts;
    std::vector<double> tols;              ///< rtol = atol of the adaptive methods; default 1e-4 .. 1e-10
    double duration = 1.0;                 ///< T [s]
    int samples = 50;                      ///< sample times T k / samples for the RMS error and drifts
    int repeats = 5;                       ///< wall time: median of this many runs (>= 1)
    /// Progress: fraction done in [0, 1] and what runs now.
    std::function<void(double, const std::string&)> progress;
};

/// One integrator at one dt (or tolerance).
struct StudyRow {
    std::string integrator;
    double dt = 0;              ///< fixed step [s] (0 for adaptive runs)
    double tol = 0;             ///< rtol = atol (0 for fixed-step runs)
    bool stable = true;         ///< false: non-finite state or E + W grew past E0 by the margin
    double t_end = 0;           ///< time reached [s] (< duration when unstable)
    double max_error = 0;       ///< max particle position error at T vs the DOP853 reference [m]
    double rms_error = 0;       ///< RMS particle position error over the samples [m]
    double rigid_error = 0;     ///< max particle position error at T vs the rigid reference [m] (NaN: none)
    double energy_drift = 0;    ///< max |E + W - E0| over the samples [J]
    double lz_drift = 0;        ///< max |L_z - L_z0| / |L0| over the samples [-] (absolute [kg m^2/s] when L0 = 0)
    std::uint64_t force_evals = 0;
    std::uint64_t steps = 0;
    std::uint64_t rejected = 0;
    std::uint64_t solver_iterations = 0;
    double wall_s = 0;          ///< median wall time of one run [s]
    std::vector<double> spin;   ///< |L(t_k)| / |L0| at each sample (empty when L0 = 0)
};

struct StudyResult {
    std::string scene;
    double duration = 0;
    std::vector<double> sample_times;  ///< [s]
    std::vector<StudyRow> rows;
    std::uint64_t reference_evals = 0;  ///< cost of the DOP853 reference
    std::string rigid_note;             ///< why there is no rigid reference ("" when there is one)
};

/// Run the study. Throws std::invalid_argument for unknown integrators or bad lists.
StudyResult run_study(const SceneSpec& spec, const StudyOptions& options);

/// `study.csv`: integrator,dt,tol,stable,t_end,max_error,rms_error,rigid_error,energy_drift,lz_drift,
/// force_evals,steps,rejected,solver_iterations,wall_s
std::string study_csv(const StudyResult& result);
/// `spin.csv`: integrator,dt,tol,t,L_over_L0 (one line per sample of every stable run with L0 != 0).
std::string spin_csv(const StudyResult& result);

/// Rigidity sweep: all spring stiffnesses set to k, every fixed-step method at 0.5 of its advised
/// stable dt (implicit ones at RK4's), error against the rigid reference after `duration`.
struct RigidityRow {
    double k = 0;               ///< [N/m]
    std::string integrator;
    double dt = 0;              ///< [s]
    bool stable = true;
    double rigid_error = 0;     ///< max particle position error vs rigid at T [m]
    double orientation_deg = 0; ///< Kabsch orientation difference vs rigid at T [deg]
    std::uint64_t force_evals = 0;
    double wall_s = 0;
};
std::vector<RigidityRow> rigidity_sweep(const SceneSpec& spec, const std::vector<double>& ks,
                                        const std::vector<std::string>& integrators, double duration,
                                        const std::function<void(double, const std::string&)>& progress = {});
/// `rigidity.csv`: k,integrator,dt,stable,rigid_error,orientation_deg,force_evals,wall_s
std::string rigidity_csv(const std::vector<RigidityRow>& rows);

/// Resolution sweep: the top with n ring particles (same M, r, h) or the cube with a finer lattice.
struct ResolutionRow {
    std::string model;          ///< e.g. "top n=12", "cube lattice=2"
    std::size_t particles = 0, springs = 0;
    std::string observable;     ///< e.g. "nutation_period"
    double value = 0, theory = 0, error = 0;  ///< measured, rigid theory, relative error
    double stable_dt = 0;       ///< RK4's advised stable dt [s]
    double cost_per_second = 0; ///< wall time to simulate 1 s with RK4 at 0.8 of the stable dt [s]
    std::uint64_t spring_evals_per_second = 0;  ///< springs x force evaluations per simulated second
};
/// kind: "top" (n = 3, 4, 6, 12, 24, 48) or "cube" (lattice 1, 2, 3).
std::vector<ResolutionRow> resolution_sweep(const std::string& kind, double duration,
                                            const std::function<void(double, const std::string&)>& progress = {});
/// `resolution.csv`: model,particles,springs,observable,value,theory,error,stable_dt,cost_per_second,spring_evals_per_second
std::string resolution_csv(const std::vector<ResolutionRow>& rows);

}  // namespace hooke
