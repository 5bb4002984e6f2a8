// Integrators by name. Each entry: the name used in scenes, the CLI and the protocol, and its factory.
#include <stdexcept>

#include "integrators/methods.hpp"
#include "integrators/constraint_methods.hpp"
#include "integrators/xpbd.hpp"

namespace hooke {

namespace {
struct Entry {
    const char* name;
    std::unique_ptr<Integrator> (*make)(const IntegratorSpec&);
    bool implicit;
};

const std::vector<Entry>& entries() {
    static const std::vector<Entry> table = {
        {"explicit_euler", make_explicit_euler, false},
        {"symplectic_euler", make_symplectic_euler, false},
        {"verlet", make_verlet, false},
        {"rk4", make_rk4, false},
        {"rk45", make_rk45, false},
        {"dop853", make_dop853, false},
        {"implicit_euler", make_implicit_euler, true},
        {"implicit_midpoint", make_implicit_midpoint, true},
        {"rattle", make_rattle, false},
        {"rattle4", make_rattle4, false},
        {"xpbd", make_xpbd, true},
    };
    return table;
}
}  // namespace

const std::vector<std::string>& integrator_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const auto& e : entries()) n.emplace_back(e.name);
        return n;
    }();
    return names;
}

const std::vector<IntegratorInfo>& integrator_infos() {
    static const std::vector<IntegratorInfo> infos = [] {
        std::vector<IntegratorInfo> out;
        for (const auto& e : entries()) {
            const auto made = e.make(IntegratorSpec{});
            out.push_back({e.name, std::string(made->label()), made->adaptive(), e.implicit});
        }
        return out;
    }();
    return infos;
}

bool is_integrator(std::string_view name) {
    for (const auto& e : entries())
        if (name == e.name) return true;
    return false;
}

std::unique_ptr<Integrator> make_integrator(std::string_view name, const IntegratorSpec& spec) {
    for (const auto& e : entries())
        if (name == e.name) return e.make(spec);
    std::string known;
    for (const auto& e : entries()) known += (known.empty() ? "" : ", ") + std::string(e.name);
    throw std::invalid_argument("unknown integrator '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace hooke
