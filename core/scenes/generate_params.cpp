// `hooke generate KIND --key value ...`: parameter tables for each builder, so the CLI, the help
// text and the validation of values come from one place.
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "hooke/generators.hpp"

namespace hooke {

namespace {

struct Param {
    const char* key;
    const char* help;
    std::function<void(double)> set;
    double value;      // default, for the help text
    bool integer = false;
    bool flag = false;  // 0 or 1
};

double to_number(const std::string& kind, const std::string& key, const std::string& text) {
    if (text == "true" || text == "yes") return 1;
    if (text == "false" || text == "no") return 0;
    std::size_t used = 0;
    double x = 0;
    try {
        x = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != text.size() || !std::isfinite(x))
        throw std::invalid_argument("generate " + kind + ": --" + key + " expects a number, got '" + text + "'");
    return x;
}

template <class P>
std::vector<Param> table(P& p);

template <>
std::vector<Param> table(CubeParams& p) {
    return {{"size", "edge length b [m]", [&](double x) { p.size = x; }, p.size},
            {"mass", "total mass [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"c", "spring damping [kg/s]", [&](double x) { p.c = x; }, p.c},
            {"lattice", "cells per edge (1: the 8-corner cube)", [&](double x) { p.lattice = int(x); }, double(p.lattice), true},
            {"pinned", "pin corner p0 at the origin (0/1)", [&](double x) { p.pinned = x != 0; }, 1, false, true},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt}};
}

template <>
std::vector<Param> table(TopParams& p) {
    return {{"mass", "total mass M [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"radius", "ring radius r [m]", [&](double x) { p.radius = x; }, p.radius},
            {"height", "ring height h [m]", [&](double x) { p.height = x; }, p.height},
            {"n", "ring particles (>= 3)", [&](double x) { p.n = int(x); }, double(p.n), true},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"c", "spring damping [kg/s]", [&](double x) { p.c = x; }, p.c},
            {"omega", "spin about the axis [rad/s]", [&](double x) { p.omega = x; }, p.omega},
            {"tilt", "tilt delta about y [deg]", [&](double x) { p.tilt_deg = x; }, p.tilt_deg},
            {"precession", "initial precession about z [rad/s]", [&](double x) { p.precession = x; }, p.precession},
            {"unbalance", "mass factor of ring particle r0", [&](double x) { p.unbalance = x; }, p.unbalance},
            {"pinned", "pin the vertex v (0/1)", [&](double x) { p.pinned = x != 0; }, 1, false, true},
            {"floor", "add a floor under the vertex (0/1)", [&](double x) { p.floor = x != 0; }, 0, false, true},
            {"friction", "floor friction coefficient (with --floor 1)", [&](double x) { p.friction = x; }, p.friction},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt},
            {"equilibrium", "start stretched as the spin (and gravity) need, not at rest length (0/1)", [&](double x) { p.equilibrium = x != 0; }, 0, false, true}};
}

template <>
std::vector<Param> table(IrregularParams& p) {
    return {{"vertices", "hull vertices (>= 4)", [&](double x) { p.vertices = int(x); }, double(p.vertices), true},
            {"size", "typical radius [m]", [&](double x) { p.size = x; }, p.size},
            {"mass", "total mass [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"c", "spring damping [kg/s]", [&](double x) { p.c = x; }, p.c},
            {"height", "drop height of the centre [m]", [&](double x) { p.height = x; }, p.height},
            {"friction", "floor friction coefficient", [&](double x) { p.friction = x; }, p.friction},
            {"seed", "shape seed", [&](double x) { p.seed = unsigned(x); }, double(p.seed), true},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt},
            {"equilibrium", "start stretched as the tumble needs, not at rest length (0/1)", [&](double x) { p.equilibrium = x != 0; }, 0, false, true}};
}

template <>
std::vector<Param> table(RopeParams& p) {
    return {{"links", "chain particles below the anchor (>= 1)", [&](double x) { p.links = int(x); }, double(p.links), true},
            {"length", "rope length [m]", [&](double x) { p.length = x; }, p.length},
            {"link-mass", "mass of each link particle [kg]", [&](double x) { p.link_mass = x; }, p.link_mass},
            {"end-mass", "mass of the weight [kg]", [&](double x) { p.end_mass = x; }, p.end_mass},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"c", "spring damping [kg/s]", [&](double x) { p.c = x; }, p.c},
            {"angle", "initial angle from the vertical [deg]", [&](double x) { p.angle_deg = x; }, p.angle_deg},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt}};
}

template <class P>
void apply(const std::string& kind, P& params, const std::vector<std::pair<std::string, std::string>>& args) {
    auto t = table(params);
    for (const auto& [key, text] : args) {
        const Param* found = nullptr;
        for (const auto& e : t)
            if (key == e.key) found = &e;
        if (!found) {
            std::string known;
            for (const auto& e : t) known += (known.empty() ? "--" : ", --") + std::string(e.key);
            throw std::invalid_argument("generate " + kind + ": unknown parameter --" + key + " (known: " + known + ")");
        }
        const double x = to_number(kind, key, text);
        if (found->integer && x != std::floor(x))
            throw std::invalid_argument("generate " + kind + ": --" + key + " expects an integer, got " + text);
        if (!found->flag && !(x > 0) && key != "tilt" && key != "precession" && key != "omega" && key != "c" &&
            key != "angle" && key != "friction" && key != "height")
            throw std::invalid_argument("generate " + kind + ": --" + key + " must be > 0, got " + text);
        found->set(x);
    }
}

template <class P>
void help_for(std::ostringstream& out, const char* kind) {
    P p;
    out << "  " << kind << "\n";
    for (const auto& e : table(p)) out << "    --" << e.key << " (" << e.value << "): " << e.help << "\n";
}

}  // namespace

SceneSpec generate(const std::string& kind, const std::vector<std::pair<std::string, std::string>>& args) {
    if (kind == "cube") {
        CubeParams p;
        apply(kind, p, args);
        return make_cube(p);
    }
    if (kind == "top") {
        TopParams p;
        apply(kind, p, args);
        if (p.n < 3) throw std::invalid_argument("generate top: --n must be >= 3, got " + std::to_string(p.n));
        return make_top(p);
    }
    if (kind == "irregular") {
        IrregularParams p;
        apply(kind, p, args);
        if (p.vertices < 4) throw std::invalid_argument("generate irregular: --vertices must be >= 4");
        return make_irregular(p);
    }
    if (kind == "rope") {
        RopeParams p;
        apply(kind, p, args);
        return make_rope(p);
    }
    throw std::invalid_argument("generate: unknown kind '" + kind + "' (known: cube, top, irregular, rope)");
}

std::vector<std::string> generate_parameters(const std::string& kind) {
    std::vector<std::string> keys;
    auto keys_of = [&](auto params) {
        for (const auto& e : table(params)) keys.emplace_back(e.key);
    };
    if (kind == "cube") keys_of(CubeParams{});
    if (kind == "top") keys_of(TopParams{});
    if (kind == "irregular") keys_of(IrregularParams{});
    if (kind == "rope") keys_of(RopeParams{});
    return keys;
}

std::string generate_help() {
    std::ostringstream out;
    out << "hooke generate KIND [--key value ...]  (scene JSON on stdout)\n";
    help_for<CubeParams>(out, "cube");
    help_for<TopParams>(out, "top");
    help_for<IrregularParams>(out, "irregular");
    help_for<RopeParams>(out, "rope");
    return out.str();
}

}  // namespace hooke
