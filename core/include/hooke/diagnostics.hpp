#pragma once
/// Diagnostics (PHYSICS.md section 2) and the stability advisor (section 3).
#include <array>
#include <string>
#include <vector>

#include "hooke/model.hpp"

namespace hooke {

using Mat3 = std::array<double, 9>;  ///< row-major 3x3

struct Diagnostics {
    double t = 0;            ///< [s]
    double kinetic = 0;      ///< sum m v^2 / 2 [J]
    double spring = 0;       ///< sum k (L - L0)^2 / 2 [J]
    double gravity = 0;      ///< -sum m g . x [J]
    double contact = 0;      ///< sum K (1/d + d/Delta^2 - 2/Delta) [J]
    double dissipated = 0;   ///< W [J]
    double total = 0;        ///< E + W [J]
    Vec3 momentum{};         ///< sum m v [kg m/s]
    Vec3 angular_momentum{}; ///< about the pivot (first pinned particle), else the centre of mass [kg m^2/s]
    Vec3 com{};              ///< centre of mass [m]
    Mat3 inertia{};          ///< inertia tensor about the centre of mass [kg m^2]
    double max_strain = 0;   ///< max |L - L0| / L0 [-]
    double mass = 0;         ///< total mass [kg]
    /// Energy in the spring vibrations [J], a modal estimate: twice the kinetic energy that no rigid
    /// motion explains, 2 (kinetic - K_rigid), K_rigid = L . I^+ L / 2 about the pivot (pinned), or
    /// P^2 / 2M + L . I^+ L / 2 about the centre of mass (free); I^+ the pseudo-inverse. A body that
    /// moves rigidly while it deforms quasi-statically has ~0; a vibrating mode carries on average
    /// half its energy as this kinetic part, hence the factor 2.
    double vibration = 0;
};

Diagnostics compute_diagnostics(const Model& model, const State& state);
/// Total mechanical energy E = kinetic + spring + gravity + contact [J] (the step loop's own
/// function: the same operations in the same order).
double mechanical_energy(const Model& model, const State& state);
/// Strain of spring s (scene order) at positions x (model order): (L - L0) / L0 [-], L = |x_b - x_a|.
double spring_strain(const Model& model, const double* x, std::size_t s);
/// Inertia tensor of the particles about a point [kg m^2].
Mat3 inertia_about(const Model& model, const State& state, const Vec3& point);

/// The stability advisor's findings for one model (springs at the current geometry).
struct StabilityReport {
    double omega_max = 0;       ///< largest eigenfrequency of M^-1 K over the free particles [rad/s]
    double zeta = 0;            ///< damping ratio of that mode [-]
    struct Limit {
        std::string integrator; ///< name
        std::string label;      ///< e.g. "RK4"
        double h_omega = 0;     ///< stability limit on h * omega_max for that mode (inf: unconditional, 0: never)
        double stable_dt = 0;   ///< largest stable step [s] (inf: any step, 0: none)
    };
    std::vector<Limit> limits;  ///< one per integrator name
    const Limit* find(std::string_view integrator) const;
};

StabilityReport advise(const Model& model, const State& state);

/// How close a step is to its integrator's stability limit: h_omega / limit (0 when the limit is
/// infinite: unconditionally stable; inf when no step is stable).
double stability_ratio(double h_omega, double limit);
/// The gauge's level for a ratio: "ok" up to 0.8, "warning" up to 1, "unstable" above.
enum class StabilityLevel { ok = 0, warning = 1, unstable = 2 };
StabilityLevel stability_level(double ratio);
const char* stability_level_name(StabilityLevel level);

/// Limit on h*omega for the linear mode x'' = -omega^2 x - 2 zeta omega x' of a named integrator,
/// found by bisection on the spectral radius of the method's amplification matrix.
/// +inf for unconditionally stable methods, 0 when no step is stable (explicit Euler, zeta = 0).
double stability_limit(std::string_view integrator, double zeta);

/// Text of the blow-up report, e.g.
/// "unstable at t = 0.0085: h*omega_max = 4.73 exceeds RK4's limit 2.83; stable for dt <= 3.07e-04".
std::string instability_message(double t, double h, const StabilityReport& report, std::string_view integrator);

}  // namespace hooke
