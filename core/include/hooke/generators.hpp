#pragma once
/// Scene builders for the lesson presets (PHYSICS.md section 5). Builders may use sin/cos;
/// the lessons store the explicit coordinates they produce.
#include <optional>
#include <string>
#include <vector>

#include "hooke/scene.hpp"

namespace hooke {

struct CubeParams {
    double size = 1.0;       ///< edge b [m]
    double mass = 1.0;       ///< total M [kg], split over 8 corners
    double k = 1e5;          ///< [N/m]
    double c = 10;           ///< [kg/s]
    int lattice = 1;         ///< particles per edge - 1 (1: the paper's 8-corner cube)
    bool pinned = true;      ///< corner p0 pinned at the origin
    double dt = 5e-4;        ///< [s]
};

struct TopParams {
    double mass = 1.0;       ///< M [kg]
    double radius = 0.5;     ///< r [m]
    double height = 1.0;     ///< h [m]
    int n = 12;              ///< ring particles
    double k = 1e6;          ///< [N/m]
    double c = 0;            ///< [kg/s]
    double omega = 100;      ///< spin about the axis [rad/s]
    double tilt_deg = 30;    ///< delta: tilt about the y axis [deg]
    double precession = 0;   ///< initial precession rate about z [rad/s]
    double unbalance = 1;    ///< mass factor of ring particle 0 (2: the unbalanced top)
    bool pinned = true;      ///< vertex v pinned at the origin
    bool floor = false;      ///< add a floor plane under the vertex
    double friction = 0.3;   ///< floor mu (with floor)
    double dt = 2.5e-4;      ///< [s]
    bool equilibrium = false; ///< start deformed as the initial spin (and gravity, pinned) need: start_in_rigid_motion
};

struct IrregularParams {
    int vertices = 10;       ///< hull vertices
    double size = 0.5;       ///< typical radius [m]
    double mass = 1.0;       ///< [kg]
    double k = 1e5;          ///< [N/m]
    double c = 5;            ///< [kg/s]
    double height = 1.5;     ///< drop height of the centre [m]
    double friction = 0.5;   ///< floor mu
    unsigned seed = 7;       ///< deterministic shape
    double dt = 2e-4;        ///< [s]
    bool equilibrium = false; ///< start deformed as the initial tumble needs: start_in_rigid_motion
};

struct RopeParams {
    int links = 20;          ///< chain particles (excluding the anchor)
    double length = 2.0;     ///< [m]
    double link_mass = 0.1;  ///< [kg]
    double end_mass = 70;    ///< [kg]
    double k = 1e5;          ///< [N/m]
    double c = 50;           ///< [kg/s]
    double angle_deg = 30;   ///< initial angle from the vertical [deg]
    double dt = 2e-4;        ///< [s]
};

/// What start_in_rigid_motion did: Newton iterations, max |R| [N] before and after, the largest
/// force on a free particle [N] (the scale of R's round-off) and the largest position change [m].
struct EquilibriumReport {
    int iterations = 0;
    double initial_residual = 0;
    double residual = 0;
    double load = 0;
    double max_shift = 0;
};

/// Deform `spec` so that, moving rigidly with velocity v(x) = origin_velocity + omega x (x - origin),
/// every spring already carries the force that rigid motion needs at t = 0 (centripetal load of
/// the spin, and the load of gravity, planes and the pin). Newton on the free positions with the
/// rigid displacements held out (the body deforms in place); springs without a rest length get
/// the distance of the undeformed scene; velocities are set to v(x) at the new positions.
/// At most one pinned particle (the pivot: then origin is its position and origin_velocity 0);
/// throws std::invalid_argument, leaving `spec` as it was, when no shape carries the motion.
/// See core/scenes/equilibrium.cpp for the equations.
EquilibriumReport start_in_rigid_motion(SceneSpec& spec, const Vec3& origin, const Vec3& origin_velocity, const Vec3& omega);

/// A rigid motion: velocity v(x) = velocity + omega x (x - origin).
struct RigidMotion {
    Vec3 origin{0, 0, 0};
    Vec3 velocity{0, 0, 0};
    Vec3 omega{0, 0, 0};
};

/// The rigid motion `spec` starts in, when its initial velocities are a rigid motion with a spin
/// (omega = I^-1 L about the pivot or the centre of mass) and its particles already sit in the
/// quasi-static shape of start_in_rigid_motion for it; nullopt otherwise. Lets a sweep that
/// changes the springs (the rigidity sweep over k) start each variant in equilibrium too.
std::optional<RigidMotion> equilibrium_motion(const SceneSpec& spec);

SceneSpec make_cube(const CubeParams& p);
SceneSpec make_top(const TopParams& p, EquilibriumReport* report = nullptr);
SceneSpec make_irregular(const IrregularParams& p, EquilibriumReport* report = nullptr);
SceneSpec make_rope(const RopeParams& p);

/// `hooke generate KIND --key value ...`: builds a scene from command-line style parameters.
/// Throws std::invalid_argument naming the bad parameter.
SceneSpec generate(const std::string& kind, const std::vector<std::pair<std::string, std::string>>& params);
/// Help text listing each kind's parameters and defaults.
std::string generate_help();
/// The parameter names `generate` takes for `kind` (without "--"); empty for an unknown kind.
std::vector<std::string> generate_parameters(const std::string& kind);

}  // namespace hooke
