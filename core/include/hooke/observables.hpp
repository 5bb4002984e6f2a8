#pragma once
/// Lesson observables measured from a run, next to the rigid-body theory they should reproduce.
/// Used by the lesson table (`hooke lessons`), expected.json (golden values) and the physics tests.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hooke/scene.hpp"

namespace hooke {

struct Observable {
    std::string key;      ///< e.g. "nutation_period"
    std::string label;    ///< e.g. "nutation period"
    std::string unit;     ///< e.g. "s"
    double value = 0;     ///< measured on the flexible model
    double theory = std::numeric_limits<double>::quiet_NaN();  ///< rigid theory, NaN when there is none
    /// |value - theory| / |theory|, or |value - theory| when theory == 0.
    double error() const;
};

/// Analysis kinds: "pendulum", "top", "top_unbalanced", "drop", "free_top", "stability".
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
