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

/// Mass on a spring (course lesson): four vertical oscillators side by side, each a particle
/// hanging from a pinned anchor by one spring: undamped, underdamped (damping ratio `zeta`),
/// critically damped and overdamped (zeta = 2). Each starts at rest `stretch` below its
/// equilibrium. Ids: anchors a0..a3, masses m0..m3 (in that order of damping).
struct SpringParams {
    double mass = 1.0;       ///< m [kg]
    double k = 100;          ///< [N/m]
    double length = 1.0;     ///< rest length [m]
    double zeta = 0.1;       ///< damping ratio of oscillator 1 (0 < zeta < 1)
    double stretch = 0.1;    ///< initial pull below equilibrium [m]
    double dt = 1e-3;        ///< [s]
};

/// Simple pendulums (course lesson): four point masses, each on a stiff rod (one spring) from its
/// own pinned pivot, released from rest at 10, 30, 54.7356 (the cube lesson's release angle) and
/// 90 degrees. Ids: pivots o0..o3, bobs b0..b3. Each rod starts stretched by the static tension
/// m g cos(theta0) / k of its release.
struct PendulumParams {
    double length = 1.4433756729740645;  ///< rod rest length L [m] (default: the cube pendulum's equivalent length 5/(2 sqrt 3))
    double mass = 1.0;       ///< bob mass [kg]
    double k = 1e6;          ///< rod stiffness [N/m]
    double dt = 2.5e-4;      ///< [s]
};

/// One mass on a horizontal spring, no gravity, integrated with explicit Euler (course lesson
/// "Euler gains energy"). Ids: anchor a (pinned), mass m; starts at rest `stretch` from rest length.
struct OscillatorParams {
    double mass = 1.0;       ///< [kg]
    double k = 100;          ///< [N/m]
    double length = 1.0;     ///< rest length [m]
    double stretch = 0.1;    ///< initial pull [m]
    double dt = 1e-4;        ///< [s]
};

/// A chain of n equal masses joined by n + 1 springs between two pinned walls, no gravity,
/// with a Gaussian longitudinal pulse travelling to the right (course lesson). Ids: left, c1..cn, right.
struct ChainParams {
    int n = 24;              ///< moving masses
    double spacing = 0.1;    ///< a [m]
    double mass = 0.1;       ///< [kg]
    double k = 10;           ///< [N/m]
    double pulse = 0.03;     ///< pulse amplitude [m]
    double width = 3;        ///< pulse width [spacings]
    double centre = 6;       ///< pulse centre [mass index]
    double dt = 2e-3;        ///< [s]
};

/// Three free boxes of corner masses (sides a > b > c, so I1 < I2 < I3 about the axes along a, b, c),
/// no gravity, each spun at omega: s1 about its axis 1, s2 about its middle axis 2, s3 about axis 3,
/// each with a small extra spin on the other two axes (`perturbation` for s2, `wobble` for s1, s3).
/// All 28 springs of each box; started stretched as the spin needs. Ids: s1_0..s1_7, s2_*, s3_*,
/// corner i at (+-a/2, +-b/2, +-c/2) with bit 0, 1, 2 of i the sign of x, y, z.
struct RacketParams {
    double a = 1.0, b = 0.6, c = 0.3;  ///< box sides [m]
    double mass = 1.0;       ///< per box [kg]
    double k = 1e5;          ///< [N/m]
    double omega = 4;        ///< spin [rad/s]
    double perturbation = 1e-4;  ///< relative extra spin of the middle-axis box
    double wobble = 0.02;    ///< relative extra spin of the other two boxes
    double dt = 5e-4;        ///< [s]
};

/// A box of corner masses resting on an inclined plane with friction (course lesson). The plane
/// through the origin has normal (sin theta, 0, cos theta): downhill is +x. The box starts at rest
/// with its bottom corners at the height where the plane carries their share of the weight; a
/// second plane across the slope, `stop` downhill, stops it. Ids: q0..q7 (bit 2 of the index set: the top layer).
struct InclineParams {
    double angle_deg = 30;   ///< theta [deg]
    double friction = 0.3;   ///< mu
    double mass = 1.0;       ///< [kg]
    double size = 0.2;       ///< base edge [m]
    double height = 0.1;     ///< box height [m]
    double k = 1e5;          ///< [N/m]
    double c = 5;            ///< spring damping [kg/s]
    double stop = 4;         ///< distance downhill from the box's centre to the stop plane [m]
    double dt = 2e-4;        ///< [s]
};

SceneSpec make_spring(const SpringParams& p);
SceneSpec make_pendulum(const PendulumParams& p);
SceneSpec make_oscillator(const OscillatorParams& p);
SceneSpec make_chain(const ChainParams& p);
SceneSpec make_racket(const RacketParams& p);
SceneSpec make_incline(const InclineParams& p);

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
