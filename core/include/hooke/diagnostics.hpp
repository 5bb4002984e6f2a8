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
    double drag = 0;         ///< the user's drag spring k |x_p - target|^2 / 2 (part of E) [J]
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

/// One parameter of a coded message: a page formats the message in its own language from the
/// message's code and these (docs/protocol.md, "Message codes"). A number, or a text (a name).
struct MessageParam {
    std::string name;
    double number = 0;
    std::string text;     ///< the value of a text parameter (is_text)
    bool is_text = false;
};
using MessageParams = std::vector<MessageParam>;
inline MessageParam num_param(std::string name, double x) { return {std::move(name), x, {}, false}; }
inline MessageParam text_param(std::string name, std::string s) { return {std::move(name), 0, std::move(s), true}; }

/// Why the advisor's prediction may not hold for a scene, with what to do about it.
struct AdvisorWarning {
    std::string code;     ///< "strain_at_rest", "collapse_under_gravity", "strain_under_spin", "spin_near_omega_max"
    std::string message;  ///< one sentence: what was found and what to do
    double value = 0;     ///< the measured quantity (strain, or omega_max / |omega_body|) [-]
    double limit = 0;     ///< the threshold it crossed [-]
    MessageParams params; ///< the numbers of `message`, by name (docs/protocol.md, "Message codes")
};

/// The stability advisor's findings for one model at one state.
///
/// The advisor linearises about the state it is given: the spring stiffness blocks are the full
/// Jacobian k [n n^T + (1 - L0/L) (I - n n^T)] at the current lengths (geometric stiffness of
/// stretched or compressed springs), and the body's rotation rate |omega_body| (from L = I omega
/// about the centre of mass) adds to omega_max: a mode of frequency omega in the rotating body is
/// seen by the integrator at up to omega + |omega_body|, so every step limit is on
/// h * omega_step with omega_step = hypot(omega_max, omega_contact) + |omega_body|, omega_contact
/// being the stiffest floor contact the pilot run met (the barrier's curvature at its closest
/// approach; the pilot runs past the first ballistic contact).
///
/// How each method's limit is found (the interface a new integrator plugs into):
///  - `linear`: a method with a one-step map on the scalar damped mode, written out under its name
///    in stability_limits.cpp (amplification()); the limit is the first h*omega where that map's
///    spectral radius exceeds 1 (stability_limit()). Explicit methods. With a pilot, a fixed-step
///    method is then run for 3000 steps at half that advice from the state (and through the first
///    floor contact); if E + W drifts by more than 1 % of the energy scale the advice is halved until it holds (basis
///    becomes `pilot`): impacts, undamped transverse modes under explicit Euler and soft rotating
///    bodies limit the step below the linear map's limit.
///  - `pilot`: methods whose stability on the real model is not that of their linear map (the
///    implicit methods: Newton convergence and energy on the nonlinear rotating system; methods
///    with constraint projections such as rattle or xpbd belong here too). With a pilot
///    (AdviseOptions::pilot) the method itself is run from the state at h*omega_step = 1, 2, 4, ...
///    (down to 1/2 ... 1/16 where 1 fails; a few hundred steps each, through the first floor
///    contact) and the limit is the largest step whose pilot run keeps E + W within 1 % of its
///    start and converges within a practical number of Newton iterations; that limit is then
///    checked as a linear one is, by 3000 steps at half of it, and halved until it holds. Without
///    a pilot (during a run) the last pilot's h_omega is kept, or the bound h*omega_step = 2 is
///    reported. A new method registers its basis in method_basis() in advisor.cpp.
/// Every pilot fails on a loss of E + W as on a gain, except for the methods that damp by design
/// (implicit Euler), which fail only on a gain: a new dissipative method registers itself in
/// dissipative() in advisor.cpp.
/// The ladder's top rung, h*omega_step = 1024, is the most a pilot reports: no method is advised as
/// stable for "any step" (infinite stable_dt is left for a model without springs).
struct StabilityReport {
    double omega_max = 0;       ///< largest eigenfrequency of M^-1 K over the free particles [rad/s]
    double omega_body = 0;      ///< |omega| of the body's rotation about its centre of mass [rad/s]
    double omega_contact = 0;   ///< stiffest plane contact met in the pilot run, sqrt(2 K / (m d^3)) [rad/s]
    double omega_step = 0;      ///< hypot(omega_max, omega_contact) + omega_body: limits the step [rad/s]
    double zeta = 0;            ///< damping ratio of that mode [-]
    double max_strain = 0;      ///< max |L - L0| / L0 at the state [-]
    double pilot_strain = 0;    ///< max strain over the pilot run (0: no pilot) [-]
    struct Limit {
        std::string integrator; ///< name
        std::string label;      ///< e.g. "RK4"
        double h_omega = 0;     ///< stability limit on h * omega_step (inf: unconditional, 0: never)
        double stable_dt = 0;   ///< largest stable step [s] (inf: any step, 0: none)
        std::string basis;      ///< "linear", "pilot" or "bound" (see above)
        double linear_dt = 0;   ///< the linear map's limit / omega_step (linear-map methods; 0 otherwise) [s]
        std::string note;       ///< what sets the limit, where it is not omega_max (constraint methods)
        MessageParams note_params;  ///< the numbers of `note` (code "constraint_limit")
        /// The advise call's work budget ran out before this method's pilots were done: an
        /// implicit method then reports basis "bound", a checked linear one its limit as far as
        /// its checks got (see AdviseOptions and docs/accuracy.md, "The work budget").
        bool work_limited = false;
    };
    std::vector<Limit> limits;  ///< one per integrator name
    std::vector<AdvisorWarning> warnings;  ///< model outside the regime where the advice is reliable
    std::vector<double> mode;   ///< the fastest mode (3 n_free, unit), to warm-start the next call
    double work = 0;            ///< what this call spent: power iterations and pilots [spring evaluations]
    double work_budget = 0;     ///< what its pilots were allowed (0: no pilots) [spring evaluations]
    const Limit* find(std::string_view integrator) const;
};

struct AdviseOptions {
    /// Run the pilots: a short Verlet run for the warnings (strain under gravity and spin) and the
    /// implicit methods' pilot ladders. The whole call spends at most a fixed work budget (1.5e8
    /// spring evaluations, about 1 s natively; StabilityReport::work): where it runs out, the
    /// methods still to be piloted report basis "bound" (implicit) or their limit unchecked, with
    /// Limit::work_limited set.
    bool pilot = false;
    /// An earlier report for the same model: its mode warm-starts the power iteration and (without
    /// a pilot) its pilot limits are kept.
    const StabilityReport* previous = nullptr;
};

StabilityReport advise(const Model& model, const State& state, const AdviseOptions& options = {});

/// |omega| of the free particles' rotation about their centre of mass, omega = I^-1 L (pseudo-
/// inverse: a collinear body has no rotation about its axis) [rad/s].
double body_rotation_rate(const Model& model, const State& state);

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

/// A message as a code with its parameters (for a page's string tables) and its English text.
struct CodedMessage {
    std::string code;
    MessageParams params;
    std::string message;
};

/// The blow-up report: code "unstable_above_limit", "unstable_within_limit", "unstable_every_dt",
/// "unstable_constraint" or "unstable_unknown_integrator" with its numbers (docs/protocol.md, "Message
/// codes"), and its text, e.g.
/// "unstable at t = 0.0085: h*omega_max = 4.73 exceeds RK4's limit 2.83; stable for dt <= 3.07e-04".
CodedMessage instability_report(double t, double h, const StabilityReport& report, std::string_view integrator);
/// The text of instability_report().
std::string instability_message(double t, double h, const StabilityReport& report, std::string_view integrator);

}  // namespace hooke
