#pragma once
/// Which springs a constraint integrator (rattle, rattle4, xpbd) treats as constraints instead of
/// force elements (docs/scene-format.md, "Constraints").
///
/// Scene: `integrator.options.constraints` is "all", "none", "marked" or {"k_min": K}, and a spring
/// may carry `"rigid": true` (always a constraint) or `"rigid": false` (never one). Without the
/// option a constraint method makes every spring a constraint, unless some spring says
/// `"rigid": true`: then only the marked ones. Other integrators ignore the selection.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace hooke {

struct ConstraintSelection {
    enum class Mode { unset, all, none, marked, k_min };
    Mode mode = Mode::unset;  ///< unset: "all", or "marked" when some spring has "rigid": true
    double k_min = 0;         ///< Mode::k_min: springs with k >= k_min [N/m]
    bool operator==(const ConstraintSelection&) const = default;
};

/// A spring's own mark: -1 none, 0 "rigid": false, 1 "rigid": true.
using RigidMark = std::int8_t;

/// True for the integrators that turn selected springs into constraints.
bool is_constraint_method(std::string_view integrator);

/// True when `integrator` (rattle or rattle4) treats planes as inequality constraints: its
/// option planes is "constraint" (or absent: the default) rather than "penalty". xpbd always
/// does; the other methods never.
bool planes_are_constraints(std::string_view integrator, std::string_view planes_option);

/// For each spring (k, mark), whether the selection makes it a constraint. `marks` may be empty
/// (no spring marked) or shorter than `k` (the rest unmarked).
std::vector<std::uint8_t> select_constraints(const ConstraintSelection& selection, const std::vector<double>& k,
                                             const std::vector<RigidMark>& marks);

/// The selection as scene JSON text: "all", "none", "marked" or {"k_min":K} ("" when unset).
std::string constraint_selection_text(const ConstraintSelection& selection);

}  // namespace hooke
