#pragma once
/// The compiled Model (what the scene is; constant during a step) and the State ({t, x, v}).
/// Particles are stored in *model order*: free particles first (scene order), then pinned ones,
/// so the integrators' unknowns are the contiguous first 3 * n_free entries of x and v.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hooke/scene.hpp"

namespace hooke {

struct Plane {
    Vec3 point;          ///< [m]
    Vec3 normal;         ///< unit normal [-]
    double reach;        ///< Delta [m]
    double strength;     ///< K [N m^2]
    double friction;     ///< mu [-]
    double damping;      ///< c_n [kg/s]
};

/// Which force terms this model contains; compile() keeps only these.
struct ForceTerms {
    bool gravity = false;         ///< g != 0
    bool spring_damping = false;  ///< some spring has c > 0
    bool planes = false;          ///< at least one plane
    bool plane_friction = false;  ///< some plane has mu > 0
    bool plane_damping = false;   ///< some plane has c_n > 0
    bool drag = false;            ///< the user's drag spring is attached (DragSpring)
};

/// The user's drag spring ("grab", docs/protocol.md): a spring of rest length 0 and a dashpot from
/// one free particle to a fixed point, F = -k (x_p - target) - c v_p, potential k |x_p - target|^2 / 2.
/// Present only while a user drags (ForceTerms::drag); moving the target is work done by the user.
struct DragSpring {
    long particle = -1;   ///< model index of the dragged (free) particle; -1: none
    Vec3 target{0, 0, 0}; ///< where the pointer holds the spring's other end [m]
    double k = 0;         ///< stiffness [N/m]
    double c = 0;         ///< dashpot [kg/s]
};

/// For each particle (model order), the springs that touch it, in spring order: entry 2 s for end
/// a of spring s, 2 s + 1 for end b; particle p's entries are [offsets[p], offsets[p + 1]).
/// compile() builds it; the multi-threaded force evaluation sums each particle's spring forces
/// through it in exactly the order of the single-threaded loop.
struct SpringIncidence {
    std::vector<std::uint32_t> offsets;  ///< n + 1
    std::vector<std::uint32_t> entries;  ///< 2 n_springs
};

struct Model {
    std::size_t n = 0;        ///< particles
    std::size_t n_free = 0;   ///< free particles (the first n_free in model order)

    // particles, model order
    std::vector<std::string> ids;            ///< id of each particle (n)
    std::vector<std::uint32_t> scene_index;  ///< model index -> scene index (n)
    std::vector<std::uint32_t> model_index;  ///< scene index -> model index (n)
    std::vector<double> mass;                ///< m [kg] (n)
    std::vector<double> inv_mass;            ///< 1/m [1/kg], 0 for pinned (n)

    // springs, scene order
    std::vector<std::string> spring_ids;  ///< id of each spring (n_springs)
    std::vector<std::uint32_t> spring_a;  ///< first end, model order (n_springs)
    std::vector<std::uint32_t> spring_b;  ///< second end, model order (n_springs)
    std::vector<double> spring_k;         ///< stiffness k [N/m] (n_springs)
    std::vector<double> spring_c;         ///< dashpot c [kg/s] (n_springs)
    std::vector<double> spring_rest;      ///< rest length L0 [m] (n_springs)
    std::vector<RigidMark> spring_rigid;  ///< each spring's "rigid" mark (n_springs; empty: none marked)

    /// Springs per particle (built by compile(); absent in hand-made models, which then always
    /// evaluate on one thread). Shared between copies: the spring ends never change after compile().
    std::shared_ptr<const SpringIncidence> incidence;

    std::vector<Plane> planes;        ///< floors and walls, scene order
    Vec3 gravity{0, 0, 0};            ///< g [m/s^2]
    ForceTerms terms;                 ///< the force terms present
    DragSpring drag;                  ///< the user's drag spring (terms.drag)
    IntegratorSpec integrator;        ///< method and step of the scene

    /// Pivot for angular momentum: the first pinned particle in scene order (model index), or -1.
    long pivot = -1;
    /// The particles with the scene's roles (model index, -1 when the scene names none):
    /// role_pivot the top's vertex, role_axis the far end of its figure axis.
    long role_pivot = -1, role_axis = -1;

    std::size_t n_springs() const { return spring_k.size(); }
    /// Model index of a particle id, or -1.
    long index_of(std::string_view id) const;
    /// Names of the active force terms, e.g. {"springs", "spring_damping", "gravity"}.
    std::vector<std::string> active_terms() const;
};

/// A compiled plane (unit normal) as scene JSON, the keys of plane_to_json(const PlaneSpec&).
nlohmann::json plane_to_json(const Plane& plane);

/// Validate once and build the Model. Throws SceneError (JSON pointers into the scene).
Model compile(const SceneSpec& spec, const Limits& limits = {});

/// The spring incidence of a model (what compile() stores in Model::incidence).
SpringIncidence spring_incidence(const Model& model);

/// Simulation state in model order: time, positions, velocities, dissipated work.
struct State {
    double t = 0;                 ///< time [s]
    std::vector<double> x;        ///< positions [m] (3n)
    std::vector<double> v;        ///< velocities [m/s] (3n); zero for pinned particles
    double dissipated = 0;        ///< W: work removed by dampers, friction and the barrier [J]
};

/// Initial state of a compiled scene (positions and velocities from the spec; pinned at rest).
State initial_state(const SceneSpec& spec, const Model& model);

/// FNV-1a 64-bit hash over the bytes of t, x, v and W: equal hashes mean bit-identical states.
std::uint64_t state_hash(const State& state);
/// The hash as 16 lowercase hex digits.
std::string hash_hex(std::uint64_t hash);

}  // namespace hooke
