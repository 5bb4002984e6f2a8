#pragma once
/// Lesson observables measured from a run, next to the rigid-body theory they should reproduce.
/// Used by the lesson table (`hooke lessons`), expected.json (golden values) and the physics tests.
#include <array>
#include <cstdint>
#include <optional>
#include <limits>
#include <string>
#include <vector>

#include "hooke/model.hpp"

namespace hooke {

/// A top's figure axis u = x_axis - x_pivot (the particles of the scene's roles).
struct TopAxis {
    double tilt;     ///< angle of u from the vertical +z: acos(u_z / |u|) [rad]
    double azimuth;  ///< atan2(u_y, u_x), in (-pi, pi] [rad]
};
/// The top's axis at positions x (model order); nullopt when the model lacks the pivot or axis role.
std::optional<TopAxis> top_axis(const Model& model, const double* x);

/// Unwraps an angle sampled along a run into a continuous one: each sample is moved by whole
/// turns to within pi of the previous one (the precession angle of a top).
class AngleUnwrap {
public:
    double next(double phi);
    void reset() { *this = AngleUnwrap(); }
private:
    bool started_ = false;
    double last_ = 0, unwrap_ = 0;
};

/// Tilt and continuous precession angle of a top along a run, one sample per call (frames of the
/// protocol). The precession restarts when the time goes back (reset, restore, a new scene).
class TopTrace {
public:
    /// {tilt, precession} [rad], both NaN when the model is not a top (no pivot and axis roles).
    std::array<double, 2> sample(const Model& model, const State& state);
private:
    AngleUnwrap unwrap_;
    double t_last_ = -std::numeric_limits<double>::infinity();
};

struct Observable {
    std::string key;      ///< e.g. "nutation_period"
    std::string label;    ///< e.g. "nutation period"
    std::string unit;     ///< e.g. "s"
    double value = 0;     ///< measured on the flexible model
    double theory = std::numeric_limits<double>::quiet_NaN();  ///< rigid theory, NaN when there is none
    /// |value - theory| / |theory|, or |value - theory| when theory == 0.
    double error() const;
};

/// Analysis kinds: "pendulum", "top", "top_unbalanced", "drop", "free_top", "stability", and for
/// the course lessons "spring", "pendulums", "euler_energy", "chain", "racket", "incline".
struct LessonReport {
    std::vector<Observable> observables;
    std::string status = "ok";   ///< "ok" or "unstable"
    std::string message;         ///< the blow-up report
    std::uint64_t steps = 0;
    const Observable* find(std::string_view key) const;
};

/// Run `spec` for `duration` seconds and measure the observables of `kind`.
/// Throws std::invalid_argument for an unknown kind.
LessonReport analyze_lesson(const SceneSpec& spec, const std::string& kind, double duration);

}  // namespace hooke
