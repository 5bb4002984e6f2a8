#pragma once
/// Scene specification: what a scene file says, parsed and validated, before compilation.
/// JSON never reaches the step loop: parse_scene() fills a SceneSpec, compile() builds the Model.
#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "hooke/constraints.hpp"
#include "hooke/vec3.hpp"

namespace hooke {

/// One validation problem: a JSON pointer into the scene (or edit) and the reason.
struct Issue {
    std::string pointer;  ///< e.g. "/springs/3/k"
    std::string message;  ///< e.g. "must be > 0, got -5"
    std::string to_string() const { return pointer + ": " + message; }
};

/// Thrown when a scene or an edit is rejected; carries every problem found.
class SceneError : public std::runtime_error {
public:
    explicit SceneError(std::vector<Issue> issues);
    /// One problem.
    SceneError(const std::string& pointer, const std::string& message) : SceneError(std::vector<Issue>{{pointer, message}}) {}
    const std::vector<Issue>& issues() const { return issues_; }
private:
    std::vector<Issue> issues_;
};

/// Size limits applied at parse, compile and edit time (the server makes them configurable).
struct Limits {
    std::size_t max_particles = 200000;
    std::size_t max_springs = 2000000;
    std::size_t max_planes = 64;
};

struct ParticleSpec {
    std::string id;          ///< unique; defaults to the index as text
    Vec3 x{0, 0, 0};         ///< position [m]
    Vec3 v{0, 0, 0};         ///< velocity [m/s]
    double m = 1.0;          ///< mass [kg], > 0
    bool pinned = false;     ///< held fixed; not an unknown of the integrator
};

struct SpringSpec {
    std::size_t a = 0, b = 0;        ///< particle indices in scene order (resolved from id or index)
    double k = 0;                    ///< stiffness [N/m], > 0
    double c = 0;                    ///< dashpot [kg/s], >= 0
    std::optional<double> rest;      ///< rest length [m]; default: initial distance of a and b
    std::string id;                  ///< unique among springs; parse_scene() gives "s<index>" when absent
    RigidMark rigid = -1;            ///< "rigid": -1 absent, 1 true, 0 false (hooke/constraints.hpp)
};

struct PlaneSpec {
    Vec3 point{0, 0, 0};     ///< a point on the plane [m]
    Vec3 normal{0, 0, 1};    ///< outward normal (normalised at compile) [-]
    double reach = 0.05;     ///< Delta: range of the repulsion [m], > 0
    double strength = 1e-3;  ///< K: repulsion strength [N m^2], > 0
    double friction = 0.0;   ///< mu: Coulomb coefficient [-], >= 0
    double damping = 0.0;    ///< c_n: normal damping [kg/s], >= 0
};

struct IntegratorSpec {
    std::string name = "rk4";              ///< see integrator_names()
    double dt = 2.5e-4;                    ///< step (initial step for adaptive methods) [s], > 0
    std::map<std::string, double> options; ///< method options (rtol, atol, min_step, max_step, ...)
    ConstraintSelection constraints;       ///< options.constraints: springs a constraint method makes rigid
    std::map<std::string, std::string> text_options;  ///< options that are words: auto's "measure"
};

/// Particle roles (docs/scene-format.md, "Roles"): role name -> particle id. The known roles are
/// role_names(); a top's observables, the page's trail and axis arrow follow these particles.
using Roles = std::map<std::string, std::string>;

/// The roles a scene may name, in documentation order: "pivot" (the top's vertex, the tip it
/// turns about) and "axis" (the particle at the far end of its figure axis).
const std::vector<std::string>& role_names();

/// The particle ids that give the default roles to a scene file without "roles" (files from
/// before roles existed): {"pivot": "v", "axis": "p"}, when both particles exist.
const Roles& legacy_roles();

struct SceneSpec {
    std::string name;
    std::string description;
    Vec3 gravity{0, 0, -9.81};             ///< [m/s^2]
    std::vector<ParticleSpec> particles;   ///< scene order
    std::vector<SpringSpec> springs;
    std::vector<PlaneSpec> planes;
    IntegratorSpec integrator;
    Roles roles;                           ///< role -> particle id (each names an existing particle)

    /// Index of the particle with this id, or nullopt.
    std::optional<std::size_t> find(std::string_view id) const;
    /// Index (scene order) of the spring with this id, or nullopt.
    std::optional<std::size_t> find_spring(std::string_view id) const;
    /// A spring id not used yet: "s<k>" with the smallest k >= springs.size() that is free.
    std::string free_spring_id() const;
};

/// Give every spring without an id "s<index>"; where a named spring has that, the smallest free
/// "s<k>" with k >= the spring count.
void fill_spring_ids(SceneSpec& spec);

/// Parse scene JSON text. Throws SceneError listing every problem with its JSON pointer.
SceneSpec parse_scene(std::string_view json_text, const Limits& limits = {});
/// Parse an already-parsed JSON document (pointers are relative to it).
SceneSpec parse_scene_json(const nlohmann::json& doc, const Limits& limits = {});
/// Validation only: the problems of a scene (empty when it is valid). Never throws.
std::vector<Issue> validate_scene(std::string_view json_text, const Limits& limits = {});
/// Serialise back to the scene format (explicit coordinates, ids on springs' ends).
std::string scene_to_json_text(const SceneSpec& spec, int indent = 2);
nlohmann::json scene_to_json(const SceneSpec& spec);
/// One plane as scene JSON: {"point", "normal", "reach", "strength", "friction", "damping"}.
nlohmann::json plane_to_json(const PlaneSpec& plane);
/// Validation problems as JSON: [{"pointer": prefix + pointer, "message": ...}, ...].
nlohmann::json issues_to_json(const std::vector<Issue>& issues, const std::string& prefix = "");

}  // namespace hooke
