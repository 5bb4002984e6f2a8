#pragma once
/// The accuracy dial: integrator "auto" with options {"target": error [m], "horizon": [s]} stands
/// for the cheapest registered integrator, step (or tolerance) that keeps the largest particle
/// position error over the horizon within the target, found by short pilot runs of every
/// candidate against the DOP853 reference (rtol = atol = 1e-12) of the same scene.
///
/// The ladder per candidate: fixed-step methods at dt = scene dt * 2^j, j = 6 .. -6, largest
/// first, stopping at the first step that meets the target; adaptive methods at rtol = atol =
/// 1e-3 .. 1e-12. A ladder also stops as soon as its next rung cannot be cheaper than the best
/// run found so far (halving the step doubles the work). Cost is work per simulated second:
/// force evaluations + solver iterations (each about one pass over the springs), so the choice
/// is deterministic; the pilot's wall time is reported beside it.
///
/// Option "measure": "position" (the default, above) or "observable": the error is then the
/// relative error of the scene's observables against the same observables of the DOP853
/// reference: a top's (roles pivot and axis) nutation period and mean precession rate (the worse
/// of the two), any other scene's period of its centre of mass along the axis it moves most (the
/// page's readouts, hooke/readouts.hpp). The horizon follows the "cycles" rule: the reference runs
/// until each observable has counted `cycles` whole cycles (default 3, at most max_horizon), each
/// run's observables are read when it has counted that many, and the pilots run to 1.1 times the
/// reference's time (so a run whose period is off by a few percent still counts them).
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hooke/scene.hpp"

namespace hooke {

struct AutoOptions {
    /// The error accepted, > 0: measure "position": the largest particle position error over the
    /// horizon [m]; "observable": the largest relative error of the observables [-].
    double target = 1e-3;
    double horizon = 0.2;   ///< pilot horizon [s], > 0 (measure "position"; "observable" sets its own)
    int samples = 10;       ///< times the error is measured at (horizon k / samples; measure "position")
    std::string measure = "position";  ///< "position" or "observable"
    int cycles = 3;                    ///< measure "observable": whole cycles the observables are read over
    double max_horizon = 30;           ///< measure "observable": the reference looks this long for them [s]
    std::vector<std::string> candidates;  ///< default: every registered integrator
    std::uint64_t max_steps = 400000;     ///< a pilot longer than this is not tried
    /// All pilots together: at most this many spring evaluations (work x springs); a pilot that
    /// would pass it is not tried, so "auto" on a large scene costs seconds, not hours.
    double max_spring_evals = 2e9;
};

/// A bad option of "auto" (or a measure the scene cannot give): `option` names it ("measure", "cycles").
struct AutoOptionError : std::invalid_argument {
    AutoOptionError(std::string option_name, const std::string& what)
        : std::invalid_argument(what), option(std::move(option_name)) {}
    std::string option;
};

/// Options of an "auto" integrator block: target (required), horizon, samples, measure (a text
/// option), cycles. Throws std::invalid_argument naming the bad option (AutoOptionError for
/// measure and cycles).
AutoOptions auto_options(const IntegratorSpec& spec);

struct AutoPilot {
    IntegratorSpec spec;           ///< name, dt, options (rtol/atol for adaptive methods)
    bool stable = true;
    double error = 0;              ///< max particle position error over the samples [m]
    std::uint64_t work = 0;        ///< force evaluations + solver iterations over the horizon
    double work_per_second = 0;    ///< work / horizon
    double wall_s = 0;             ///< wall time of the pilot [s]
    bool meets = false;            ///< stable and error <= target
    std::vector<double> values;    ///< measure "observable": its observables (NaN: not counted)
};

struct AutoChoice {
    IntegratorSpec spec;           ///< what "auto" runs as
    double target = 0, horizon = 0;
    double predicted_error = 0;    ///< the chosen pilot's error over the horizon [m]
    double work_per_second = 0;    ///< its work per simulated second
    double wall_per_second = 0;    ///< its wall time per simulated second [s]
    bool met = false;              ///< false: no candidate met the target; the most accurate is used
    std::uint64_t reference_work = 0;
    std::vector<AutoPilot> pilots; ///< every pilot run, in the order tried
    std::string measure = "position";      ///< what predicted_error and target measure
    /// measure "observable": the observables' names ("period", "nutation_period",
    /// "precession_rate"), the reference's values, the chosen pilot's, and the cycles read over.
    std::vector<std::string> observables;
    std::vector<double> reference_values, predicted_values;
    int cycles = 0;
    /// One line, e.g. "auto: rk4 dt 1e-3 s, predicted error 2.1e-5 m over 0.2 s (target 1e-4 m), 4000 evals/s".
    std::string summary() const;
};

/// Measures integrator runs against one DOP853 reference of a scene (reused across runs).
class AutoReference {
public:
    AutoReference(const SceneSpec& spec, const AutoOptions& options);
    ~AutoReference();
    AutoReference(const AutoReference&) = delete;
    AutoReference& operator=(const AutoReference&) = delete;
    /// One pilot of `spec` (spec.dt is the fixed step) over the horizon.
    AutoPilot measure(const IntegratorSpec& spec) const;
    std::uint64_t reference_work() const;
    const AutoOptions& options() const;
    /// The pilots' horizon [s]: options().horizon, or for measure "observable" the cycles rule's.
    double horizon() const;
    /// measure "observable": the observables' names and the reference's values (else empty).
    const std::vector<std::string>& observables() const;
    const std::vector<double>& reference_values() const;

private:
    struct Impl;
    Impl* impl_;
};

/// The dial: run the pilots and pick. Throws std::invalid_argument for bad options.
AutoChoice choose_integrator(const SceneSpec& spec, const AutoOptions& options);

/// A scene whose integrator is "auto": the same scene with the chosen integrator (and the choice).
/// Any other scene is returned unchanged (choice.spec = the scene's integrator, pilots empty).
SceneSpec resolve_auto(SceneSpec spec, AutoChoice* choice = nullptr);

}  // namespace hooke
