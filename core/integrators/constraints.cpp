// Which springs become constraints (hooke/constraints.hpp).
#include "hooke/constraints.hpp"

#include <cstdio>

namespace hooke {

bool is_constraint_method(std::string_view integrator) {
    return integrator == "rattle" || integrator == "rattle4" || integrator == "xpbd";
}

bool planes_are_constraints(std::string_view integrator, std::string_view planes_option) {
    if (integrator == "xpbd") return true;
    return (integrator == "rattle" || integrator == "rattle4") && planes_option != "penalty";
}

std::vector<std::uint8_t> select_constraints(const ConstraintSelection& sel, const std::vector<double>& k,
                                             const std::vector<RigidMark>& marks) {
    using Mode = ConstraintSelection::Mode;
    auto mark = [&](std::size_t s) -> RigidMark { return s < marks.size() ? marks[s] : RigidMark(-1); };
    Mode mode = sel.mode;
    if (mode == Mode::unset) {
        mode = Mode::all;
        for (std::size_t s = 0; s < k.size(); ++s)
            if (mark(s) == 1) mode = Mode::marked;
    }
    std::vector<std::uint8_t> out(k.size(), 0);
    for (std::size_t s = 0; s < k.size(); ++s) {
        bool on = mode == Mode::all || (mode == Mode::k_min && k[s] >= sel.k_min);
        if (mark(s) == 1) on = true;
        if (mark(s) == 0) on = false;
        out[s] = on ? 1 : 0;
    }
    return out;
}

std::string constraint_selection_text(const ConstraintSelection& sel) {
    switch (sel.mode) {
        case ConstraintSelection::Mode::unset: return "";
        case ConstraintSelection::Mode::all: return "\"all\"";
        case ConstraintSelection::Mode::none: return "\"none\"";
        case ConstraintSelection::Mode::marked: return "\"marked\"";
        case ConstraintSelection::Mode::k_min: {
            char buf[64];
            std::snprintf(buf, sizeof buf, "{\"k_min\":%.17g}", sel.k_min);
            return buf;
        }
    }
    return "";
}

}  // namespace hooke
