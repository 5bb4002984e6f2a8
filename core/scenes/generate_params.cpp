// `hooke generate KIND --key value ...`: parameter tables for each builder, so the CLI, the help
// text and the validation of values come from one place.
#include <algorithm>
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

template <>
std::vector<Param> table(SpringParams& p) {
    return {{"mass", "mass of each oscillator [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"length", "spring rest length [m]", [&](double x) { p.length = x; }, p.length},
            {"zeta", "damping ratio of the underdamped oscillator m1 (0 < zeta < 1)", [&](double x) { p.zeta = x; }, p.zeta},
            {"stretch", "initial pull below equilibrium [m]", [&](double x) { p.stretch = x; }, p.stretch},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt}};
}

template <>
std::vector<Param> table(PendulumParams& p) {
    return {{"length", "rod length L [m]", [&](double x) { p.length = x; }, p.length},
            {"mass", "bob mass [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"k", "rod stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt}};
}

template <>
std::vector<Param> table(OscillatorParams& p) {
    return {{"mass", "mass [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"length", "spring rest length [m]", [&](double x) { p.length = x; }, p.length},
            {"stretch", "initial pull [m]", [&](double x) { p.stretch = x; }, p.stretch},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt}};
}

template <>
std::vector<Param> table(ChainParams& p) {
    return {{"n", "moving masses (>= 2)", [&](double x) { p.n = int(x); }, double(p.n), true},
            {"spacing", "spacing a [m]", [&](double x) { p.spacing = x; }, p.spacing},
            {"mass", "mass of each [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"pulse", "pulse amplitude [m]", [&](double x) { p.pulse = x; }, p.pulse},
            {"width", "pulse width [spacings]", [&](double x) { p.width = x; }, p.width},
            {"centre", "pulse centre [mass number]", [&](double x) { p.centre = x; }, p.centre},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt}};
}

template <>
std::vector<Param> table(RacketParams& p) {
    return {{"a", "longest side (axis 1) [m]", [&](double x) { p.a = x; }, p.a},
            {"b", "middle side (axis 2) [m]", [&](double x) { p.b = x; }, p.b},
            {"c", "shortest side (axis 3) [m]", [&](double x) { p.c = x; }, p.c},
            {"mass", "mass of each box [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"omega", "spin [rad/s]", [&](double x) { p.omega = x; }, p.omega},
            {"perturbation", "extra spin of the middle-axis box, relative", [&](double x) { p.perturbation = x; }, p.perturbation},
            {"wobble", "extra spin of the other boxes, relative", [&](double x) { p.wobble = x; }, p.wobble},
            {"dt", "time step [s]", [&](double x) { p.dt = x; }, p.dt}};
}

template <>
std::vector<Param> table(InclineParams& p) {
    return {{"angle", "incline angle theta [deg] (0..80)", [&](double x) { p.angle_deg = x; }, p.angle_deg},
            {"friction", "friction coefficient mu", [&](double x) { p.friction = x; }, p.friction},
            {"mass", "box mass [kg]", [&](double x) { p.mass = x; }, p.mass},
            {"size", "base edge [m]", [&](double x) { p.size = x; }, p.size},
            {"height", "box height [m]", [&](double x) { p.height = x; }, p.height},
            {"k", "spring stiffness [N/m]", [&](double x) { p.k = x; }, p.k},
            {"c", "spring damping [kg/s]", [&](double x) { p.c = x; }, p.c},
            {"stop", "distance downhill to the stop plane [m]", [&](double x) { p.stop = x; }, p.stop},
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
            key != "angle" && key != "friction" && key != "height" && key != "pulse")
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
    if (kind == "spring") {
        SpringParams p;
        apply(kind, p, args);
        if (!(p.zeta < 1)) throw std::invalid_argument("generate spring: --zeta must be < 1 (the underdamped oscillator), got " + std::to_string(p.zeta));
        return make_spring(p);
    }
    if (kind == "pendulum") {
        PendulumParams p;
        apply(kind, p, args);
        return make_pendulum(p);
    }
    if (kind == "oscillator") {
        OscillatorParams p;
        apply(kind, p, args);
        return make_oscillator(p);
    }
    if (kind == "chain") {
        ChainParams p;
        apply(kind, p, args);
        if (p.n < 2) throw std::invalid_argument("generate chain: --n must be >= 2, got " + std::to_string(p.n));
        // Neighbours must stay apart: the pulse may squeeze a spring to at most half its length.
        double squeeze = 0;
        for (int i = 0; i <= p.n; ++i) {
            auto u = [&](int j) { return j < 1 || j > p.n ? 0.0 : p.pulse * std::exp(-std::pow((j - p.centre) / p.width, 2)); };
            squeeze = std::max(squeeze, std::fabs(u(i + 1) - u(i)));
        }
        if (!(squeeze < 0.5 * p.spacing))
            throw std::invalid_argument("generate chain: --pulse is too large for --width and --spacing (it would squeeze a spring below half its length)");
        return make_chain(p);
    }
    if (kind == "racket") {
        RacketParams p;
        apply(kind, p, args);
        if (!(p.a > p.b && p.b > p.c))
            throw std::invalid_argument("generate racket: the sides must satisfy --a > --b > --c (three unequal moments)");
        return make_racket(p);
    }
    if (kind == "incline") {
        InclineParams p;
        apply(kind, p, args);
        if (!(p.angle_deg >= 0 && p.angle_deg <= 80)) throw std::invalid_argument("generate incline: --angle must be in [0, 80] deg");
        return make_incline(p);
    }
    throw std::invalid_argument("generate: unknown kind '" + kind + "' (known: cube, top, irregular, rope, spring, pendulum, oscillator, chain, racket, incline)");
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
    if (kind == "spring") keys_of(SpringParams{});
    if (kind == "pendulum") keys_of(PendulumParams{});
    if (kind == "oscillator") keys_of(OscillatorParams{});
    if (kind == "chain") keys_of(ChainParams{});
    if (kind == "racket") keys_of(RacketParams{});
    if (kind == "incline") keys_of(InclineParams{});
    return keys;
}

std::string generate_help() {
    std::ostringstream out;
    out << "hooke generate KIND [--key value ...]  (scene JSON on stdout)\n";
    help_for<CubeParams>(out, "cube");
    help_for<TopParams>(out, "top");
    help_for<IrregularParams>(out, "irregular");
    help_for<RopeParams>(out, "rope");
    help_for<SpringParams>(out, "spring");
    help_for<PendulumParams>(out, "pendulum");
    help_for<OscillatorParams>(out, "oscillator");
    help_for<ChainParams>(out, "chain");
    help_for<RacketParams>(out, "racket");
    help_for<InclineParams>(out, "incline");
    return out.str();
}

}  // namespace hooke
