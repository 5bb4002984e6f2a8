// The stability advisor: omega_max of M^-1 K over the free particles by power iteration, the damping
// ratio of that mode, and the largest stable step of every integrator (PHYSICS.md section 3).
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "forces/forces.hpp"

#include "hooke/diagnostics.hpp"
#include "hooke/integrator.hpp"
#include "hooke/vec3.hpp"
#include "diagnostics/advisor_work.hpp"
#include "diagnostics/constraint_advice.hpp"

namespace hooke {

namespace {

/// y = M^-1/2 (K or C) M^-1/2 z over the free particles at the current geometry. A spring's block
/// is w [n n^T + g (I - n n^T)]: for K, w = k and g = 1 - L0/L (geometric stiffness: tension
/// stiffens the transverse directions, compression softens them); for C, w = c and g = 0.
void apply_matrix(const Model& m, const std::vector<double>& n_dir, const std::vector<double>& geo,
                  const std::vector<double>& inv_sqrt_m, const std::vector<double>& w, const std::vector<double>& z,
                  std::vector<double>& y) {
    std::fill(y.begin(), y.end(), 0.0);
    const std::size_t nf = m.n_free;
    for (std::size_t s = 0; s < m.n_springs(); ++s) {
        const std::size_t i = m.spring_a[s], j = m.spring_b[s];
        const double* n = &n_dir[3 * s];
        double ui[3] = {0, 0, 0}, uj[3] = {0, 0, 0};
        if (i < nf)
            for (int c = 0; c < 3; ++c) ui[c] = z[3 * i + c] * inv_sqrt_m[i];
        if (j < nf)
            for (int c = 0; c < 3; ++c) uj[c] = z[3 * j + c] * inv_sqrt_m[j];
        const double d[3] = {uj[0] - ui[0], uj[1] - ui[1], uj[2] - ui[2]};
        const double dn = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
        const double g = geo.empty() ? 0.0 : geo[s];
        double f[3];
        for (int c = 0; c < 3; ++c) f[c] = w[s] * (dn * n[c] + g * (d[c] - dn * n[c]));
        if (i < nf)
            for (int c = 0; c < 3; ++c) y[3 * i + c] -= f[c] * inv_sqrt_m[i];
        if (j < nf)
            for (int c = 0; c < 3; ++c) y[3 * j + c] += f[c] * inv_sqrt_m[j];
    }
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
    return s;
}

enum class Basis { linear, pilot };
/// How each integrator's limit is found (see diagnostics.hpp). A new method adds itself here.
Basis method_basis(std::string_view name) {
    if (name == "implicit_euler" || name == "implicit_midpoint") return Basis::pilot;
    return Basis::linear;
}
/// Methods that damp by design (their E + W may fall, only a rise breaks a pilot); every other
/// method's pilot fails on a loss of E + W as on a gain. A new dissipative method adds itself here.
bool dissipative(std::string_view name) { return name == "implicit_euler"; }

/// What one advise call has spent, in spring evaluations (one spring's force, or one particle's
/// term: a force evaluation costs n_springs + n of them), and where pilots must stop: the call's
/// budget (kAdviseWork; unbounded for the Verlet pilots before the methods' own).
struct WorkMeter {
    double used = 0;
    double stop = INFINITY;
    bool cut = false;  ///< a pilot of the current method ran out of budget
};

/// Multiply-adds per spring evaluation: what one multiply-add of the sparse LDLT factorisation
/// costs next to one spring's force (measured by bench/advisor_cost.cpp).
constexpr double kMaddsPerSpringEval = 8;

double solve_work(const Model& m) { return detail::advisor_solve_work(m); }
}  // namespace

/// Cost of one linear solve of an implicit pilot step in spring evaluations: the Jacobian's
/// assembly (one pass over the springs) plus the sparse LDLT factorisation and its two triangular
/// solves in natural order (the implicit methods' direct solver: pilots run only on models small
/// enough for it). Row i of the factor fills from its first non-zero column to the diagonal (the
/// envelope), so column j holds count_j = #{i > j : first(i) <= j} entries and the factorisation
/// costs sum count_j^2 multiply-adds: an upper bound, close for lattices.
double detail::advisor_solve_work(const Model& m) {
    const std::size_t nf = m.n_free, dofs = 3 * nf;
    std::vector<std::size_t> first(nf);
    for (std::size_t p = 0; p < nf; ++p) first[p] = p;
    for (std::size_t k = 0; k < m.n_springs(); ++k) {
        const std::size_t i = m.spring_a[k], j = m.spring_b[k];
        if (i >= nf || j >= nf) continue;
        const std::size_t lo = std::min(i, j), hi = std::max(i, j);
        first[hi] = std::min(first[hi], lo);
    }
    std::vector<double> starts(dofs + 1, 0.0);  // count_j = (rows whose envelope starts at or before j) - (rows <= j)
    for (std::size_t row = 0; row < dofs; ++row) starts[3 * first[row / 3]] += 1;
    double madds = 0, open = 0;
    for (std::size_t j = 0; j < dofs; ++j) {
        open += starts[j];
        const double count = open - double(j + 1);  // rows i > j whose envelope covers column j
        madds += count * count + 4 * count;       // the factorisation's column, two solves
    }
    return double(m.n_springs()) + madds / kMaddsPerSpringEval;
}

namespace {

/// The linearised part of the report: omega_max (warm-started power iteration), zeta, omega_body.
void linearise(const Model& m, const State& s, const StabilityReport* previous, StabilityReport& r,
               double* work = nullptr) {
    const std::size_t nf = m.n_free, ns = m.n_springs();
    r.omega_body = body_rotation_rate(m, s);
    if (ns > 0) spring_energy(m, s.x.data(), &r.max_strain);
    if (nf > 0 && ns > 0) {
        std::vector<double> n_dir(3 * ns), geo(ns), inv_sqrt_m(nf);
        for (std::size_t p = 0; p < nf; ++p) inv_sqrt_m[p] = 1.0 / std::sqrt(m.mass[p]);
        for (std::size_t k = 0; k < ns; ++k) {
            const std::size_t i = 3 * std::size_t(m.spring_a[k]), j = 3 * std::size_t(m.spring_b[k]);
            double u[3];
            sub(u, &s.x[j], &s.x[i]);
            const double len = norm(u);
            for (int c = 0; c < 3; ++c) n_dir[3 * k + c] = len > 0 ? u[c] / len : 0.0;
            geo[k] = len > 0 ? 1.0 - m.spring_rest[k] / len : 0.0;
        }
        // Power iteration with a Rayleigh quotient on the symmetric M^-1/2 K M^-1/2 (same spectrum as
        // M^-1 K). Start: the previous report's mode when it fits this model (a run moves the state
        // a little between calls, so a few iterations suffice), else a fixed linear congruential
        // sequence (deterministic).
        std::vector<double> z(3 * nf), y(3 * nf);
        if (previous && previous->mode.size() == z.size()) {
            z = previous->mode;
        } else {
            std::uint64_t seed = 0x9e3779b97f4a7c15ull;
            for (double& e : z) {
                seed = seed * 6364136223846793005ull + 1442695040888963407ull;
                e = double(seed >> 11) / double(1ull << 53) - 0.5;
            }
        }
        // y = (A + shift I) z; returns the converged Rayleigh quotient of A + shift I.
        auto iterate = [&](double shift) {
            double lambda = 0;
            const double zn0 = std::sqrt(dot(z, z));
            if (zn0 > 0)
                for (double& e : z) e /= zn0;
            for (int it = 0; it < 5000 && zn0 > 0; ++it) {
                apply_matrix(m, n_dir, geo, inv_sqrt_m, m.spring_k, z, y);
                if (work) *work += double(ns);
                if (shift != 0)
                    for (std::size_t i = 0; i < z.size(); ++i) y[i] += shift * z[i];
                const double next = dot(z, y);
                const double yn = std::sqrt(dot(y, y));
                if (yn == 0) break;
                for (std::size_t i = 0; i < z.size(); ++i) z[i] = y[i] / yn;
                const bool done = it > 10 && std::fabs(next - lambda) <= 1e-10 * std::fabs(next);
                lambda = next;
                if (done) break;
            }
            return lambda;
        };
        double lambda = iterate(0);
        if (lambda < 0) {
            // Compressed springs soften their transverse directions (negative geometric stiffness):
            // the eigenvalue of largest magnitude was a buckling mode. Shifted by its magnitude the
            // spectrum is non-negative and the iteration finds the largest (vibrating) eigenvalue.
            const double shift = -lambda;
            std::uint64_t seed = 0x9e3779b97f4a7c15ull;
            for (double& e : z) {
                seed = seed * 6364136223846793005ull + 1442695040888963407ull;
                e = double(seed >> 11) / double(1ull << 53) - 0.5;
            }
            lambda = iterate(shift) - shift;
        }
        r.omega_max = std::sqrt(std::max(lambda, 0.0));
        if (m.terms.spring_damping && r.omega_max > 0) {
            apply_matrix(m, n_dir, {}, inv_sqrt_m, m.spring_c, z, y);
            r.zeta = dot(z, y) / (2 * r.omega_max);  // gamma = z^T C~ z (|z| = 1), zeta = gamma / (2 omega)
        }
        r.mode = std::move(z);
    }
    if (previous) r.omega_contact = previous->omega_contact;  // measured by the last pilot
    r.omega_step = std::hypot(r.omega_max, r.omega_contact) + r.omega_body;
}

/// Energy scale of a state for the pilots' 1 % criterion: the sum of the energies' magnitudes.
double energy_scale(const Model& m, const State& s) {
    const Diagnostics d = compute_diagnostics(m, s);
    return std::max(d.kinetic + d.spring + std::fabs(d.gravity) + d.contact, 1e-300);
}

struct PilotRun {
    bool ok = true;            // finite, converged, E + W within the margin
    bool cut = false;          // stopped by the work budget (ok is then false)
    double max_strain = 0;     // [-]
    double omega_contact = 0;  // largest contact frequency met, sqrt(2 K / (m d^3)) [rad/s]
    State worst;               // the state of largest strain
};

/// Squared frequency of the stiffest plane contact at x: the barrier K (1/d + d/Delta^2 - 2/Delta)
/// has curvature 2 K / d^3 (d clamped at the force's Delta 1e-3) on a particle of mass m.
double contact_omega2(const Model& m, const double* x) {
    double w2 = 0;
    for (const Plane& pl : m.planes)
        for (std::size_t p = 0; p < m.n_free; ++p) {
            const double* xi = x + 3 * p;
            const double d = (xi[0] - pl.point[0]) * pl.normal[0] + (xi[1] - pl.point[1]) * pl.normal[1] +
                             (xi[2] - pl.point[2]) * pl.normal[2];
            if (d >= pl.reach) continue;
            const double dc = std::max(d, pl.reach * 1e-3);
            w2 = std::max(w2, 2 * pl.strength / (dc * dc * dc * m.mass[p]));
        }
    return w2;
}

/// Time until the first free particle enters a plane's reach on its ballistic path (gravity and
/// its velocity only) [s]; 0 when one is inside already, inf when none gets there.
double time_to_contact(const Model& m, const State& s) {
    double t = INFINITY;
    for (const Plane& pl : m.planes) {
        const double gn = -(m.gravity[0] * pl.normal[0] + m.gravity[1] * pl.normal[1] + m.gravity[2] * pl.normal[2]);
        for (std::size_t p = 0; p < m.n_free; ++p) {
            const double* xi = &s.x[3 * p];
            const double* vi = &s.v[3 * p];
            const double gap = (xi[0] - pl.point[0]) * pl.normal[0] + (xi[1] - pl.point[1]) * pl.normal[1] +
                               (xi[2] - pl.point[2]) * pl.normal[2] - pl.reach;
            if (gap <= 0) return 0;
            const double vn = -(vi[0] * pl.normal[0] + vi[1] * pl.normal[1] + vi[2] * pl.normal[2]);  // approach
            // gap = vn t + gn t^2 / 2
            double tp = INFINITY;
            if (gn > 0) tp = (-vn + std::sqrt(vn * vn + 2 * gn * gap)) / gn;
            else if (vn > 0 && gn == 0) tp = gap / vn;
            else if (vn > 0 && vn * vn + 2 * gn * gap >= 0) tp = (vn - std::sqrt(vn * vn + 2 * gn * gap)) / -gn;
            t = std::min(t, tp);
        }
    }
    return t;
}

/// `steps` steps of `name` at h from s0; E + W may exceed its start by `margin` [J]. A run that
/// needs more than `max_work` force evaluations plus solver iterations (an implicit step retaken as
/// thousands of sub-steps by its energy guard) fails too: such a step is not a practical one.
/// Every step's cost (force evaluations and linear solves, in spring evaluations) is added to
/// `meter`; the run ends as cut (not ok) before a step that would pass meter.stop at the cost of
/// the step before it (the first: one force evaluation per stage, one solve), or after a step
/// that did pass it.
PilotRun pilot_run(const Model& m, const State& s0, std::string_view name, double h, int steps, double margin,
                   WorkMeter& meter, double max_work = INFINITY, bool two_sided = false) {
    PilotRun p;
    const double eval_cost = double(m.n_springs() + m.n);
    const double solve_cost = method_basis(name) == Basis::pilot ? solve_work(m) : 0.0;
    auto integ = make_integrator(name);
    p.worst = s0;
    spring_energy(m, s0.x.data(), &p.max_strain);
    Workspace ws;
    State s = s0;
    const double e0 = mechanical_energy(m, s0.x.data(), s0.v.data()) + s0.dissipated;
    const bool planes = m.terms.planes;
    double work = 0, contact2 = planes ? contact_omega2(m, s.x.data()) : 0.0;
    double last_cost = eval_cost * integ->evals_per_step() + solve_cost;
    try {
        for (int i = 1; i <= steps; ++i) {
            if (meter.used + last_cost > meter.stop) {
                p.ok = false;
                p.cut = meter.cut = true;
                return p;
            }
            const StepStats st = advance(m, s, ws, *integ, h);
            work += st.force_evals + st.solver_iterations;
            last_cost = st.force_evals * eval_cost + st.solver_iterations * solve_cost;
            meter.used += last_cost;
            if (meter.used > meter.stop) {
                p.ok = false;
                p.cut = meter.cut = true;
                return p;
            }
            if (work > max_work) {
                p.ok = false;
                return p;
            }
            if (planes) contact2 = std::max(contact2, contact_omega2(m, s.x.data()));  // every step: impacts are short
            if (i % 8 != 0 && i != steps) continue;
            double strain = 0;
            const double e = mechanical_energy(m, s.x.data(), s.v.data()) + s.dissipated;
            spring_energy(m, s.x.data(), &strain);
            if (!std::isfinite(e) || !std::isfinite(strain) || e - e0 > margin || (two_sided && e0 - e > margin)) {
                p.ok = false;
                return p;
            }
            if (strain > p.max_strain) {
                p.max_strain = strain;
                p.worst = s;
            }
        }
    } catch (const std::runtime_error&) {  // Newton without convergence
        p.ok = false;
    }
    p.omega_contact = std::sqrt(contact2);
    return p;
}

/// Steps for a pilot at h: at least `base`, and long enough to pass the first contact (plus 20 %).
int pilot_length(double base, double t_contact, double h, double cap) {
    double n = base;
    if (std::isfinite(t_contact)) n = std::max(n, 1.2 * t_contact / h + 64);
    return int(std::min(n, cap));
}

constexpr double kStrainAtRest = 0.05;     // strain of the given state beyond which the body is not "rigid"
constexpr double kStrainInRun = 0.10;      // strain reached in the pilot run
constexpr double kSpinRatio = 10;          // omega_max / |omega_body| below this: soft relative to the spin
constexpr double kPilotWork = 4e6;         // spring evaluations per pilot run at most
constexpr int kCheckSteps = 3000;          // steps of the pilot that checks a fixed-step advice (capped by work)
constexpr double kBoundHOmega = 2;         // pilot-basis limit when no pilot was run
constexpr std::size_t kPilotMaxDofs = 600; // implicit pilots only up to this many unknowns (else the bound)
constexpr double kPilotStepWork = 40;      // force evaluations + solver iterations per implicit pilot step
/// The work one advise call with pilots may spend, in spring evaluations (about 1 s natively at
/// 5 to 8 ns each; docs/accuracy.md, "The work budget"). The power iterations and the Verlet
/// pilots for the warnings come first (each pilot at most 4 kPilotWork); the methods' pilots then
/// spend what is left in integrator order. The lessons need at most 1.03e8 (lesson 05).
constexpr double kAdviseWork = 1.5e8;

void warn(StabilityReport& r, const char* code, double value, double limit, const std::string& message,
          MessageParams params) {
    r.warnings.push_back(AdvisorWarning{code, message, value, limit, std::move(params)});
}

std::string pct(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g %%", 100 * x);
    return b;
}

}  // namespace

double body_rotation_rate(const Model& m, const State& s) {
    const std::size_t nf = m.n_free;
    if (nf < 2) return 0;
    double mt = 0, c[3] = {0, 0, 0}, vc[3] = {0, 0, 0};
    for (std::size_t p = 0; p < nf; ++p) {
        mt += m.mass[p];
        for (int k = 0; k < 3; ++k) {
            c[k] += m.mass[p] * s.x[3 * p + k];
            vc[k] += m.mass[p] * s.v[3 * p + k];
        }
    }
    for (int k = 0; k < 3; ++k) {
        c[k] /= mt;
        vc[k] /= mt;
    }
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    Eigen::Vector3d L = Eigen::Vector3d::Zero();
    for (std::size_t p = 0; p < nf; ++p) {
        const Eigen::Vector3d r(s.x[3 * p] - c[0], s.x[3 * p + 1] - c[1], s.x[3 * p + 2] - c[2]);
        const Eigen::Vector3d u(s.v[3 * p] - vc[0], s.v[3 * p + 1] - vc[1], s.v[3 * p + 2] - vc[2]);
        I += m.mass[p] * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
        L += m.mass[p] * r.cross(u);
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
    const double top = es.eigenvalues().cwiseAbs().maxCoeff();
    if (!(top > 0)) return 0;
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
        const double lam = es.eigenvalues()[k];
        if (lam > 1e-9 * top) {
            const Eigen::Vector3d e = es.eigenvectors().col(k);
            w += e * (e.dot(L) / lam);
        }
    }
    return std::isfinite(w.norm()) ? w.norm() : 0.0;
}

const StabilityReport::Limit* StabilityReport::find(std::string_view integrator) const {
    for (const auto& l : limits)
        if (l.integrator == integrator) return &l;
    return nullptr;
}

StabilityReport advise(const Model& m, const State& s, const AdviseOptions& opt) {
    StabilityReport r;
    WorkMeter meter;
    linearise(m, s, opt.previous, r, &meter.used);
    const bool pilots = opt.pilot && r.omega_step > 0 && m.n_free > 0;
    const int pilot_steps =
        int(std::clamp(kPilotWork / double(std::max<std::size_t>(m.n_springs() + m.n, 1)), 64.0, 2000.0));

    // The state the run will reach: a Verlet pilot at half Verlet's linear limit from this state
    // (gravity sag and the stretch of the spin develop within it). Where its most strained state
    // is stiffer (geometric stiffness), the advice is for that state.
    const double t_contact = m.terms.planes ? time_to_contact(m, s) : INFINITY;
    const double step_cap = std::max(double(pilot_steps), kPilotWork * 4 / double(std::max<std::size_t>(m.n_springs() + m.n, 1)));
    if (pilots) {
        const double h = 0.5 * stability_limit("verlet", r.zeta) / r.omega_step;
        const PilotRun run = pilot_run(m, s, "verlet", h, pilot_length(pilot_steps, t_contact, h, step_cap), INFINITY, meter);
        r.pilot_strain = run.ok ? run.max_strain : INFINITY;
        r.omega_contact = run.omega_contact;
        if (run.ok && run.max_strain > r.max_strain) {
            StabilityReport deformed;
            linearise(m, run.worst, &r, deformed, &meter.used);
            if (deformed.omega_max > r.omega_max) {
                r.omega_max = deformed.omega_max;
                r.zeta = deformed.zeta;
            }
        }
        r.omega_step = std::hypot(r.omega_max, r.omega_contact) + r.omega_body;
        // Warnings: where the linearisation the advice rests on does not describe the run.
        if (r.max_strain > kStrainAtRest)
            warn(r, "strain_at_rest", r.max_strain, kStrainAtRest,
                 "springs are strained by " + pct(r.max_strain) + " in the initial state (above " + pct(kStrainAtRest) +
                     "): the body is not near its rest shape; set the rest lengths to the current lengths or raise k",
                 {num_param("strain", r.max_strain), num_param("limit", kStrainAtRest)});
        if (r.pilot_strain > kStrainInRun) {
            // Which load: the same pilot without the initial velocities (gravity alone).
            bool sag = false;
            if (m.terms.gravity) {
                State still = s;
                std::fill(still.v.begin(), still.v.end(), 0.0);
                const PilotRun g = pilot_run(m, still, "verlet", h, pilot_length(pilot_steps, t_contact, h, step_cap), INFINITY, meter);
                sag = !g.ok || g.max_strain > kStrainInRun;
            }
            const std::string found = std::isfinite(r.pilot_strain) ? pct(r.pilot_strain) : std::string("without bound");
            if (sag)
                warn(r, "collapse_under_gravity", r.pilot_strain, kStrainInRun,
                     "the body sags under its own weight: springs stretch by " + found + " (above " + pct(kStrainInRun) +
                         "); raise k or lower the mass, or expect a soft body rather than a rigid one",
                     {num_param("strain", r.pilot_strain), num_param("limit", kStrainInRun)});
            else
                warn(r, "strain_under_spin", r.pilot_strain, kStrainInRun,
                     "the motion stretches the springs by " + found + " (above " + pct(kStrainInRun) +
                         "); raise k, lower the spin or the mass, or use implicit_euler with a small dt",
                     {num_param("strain", r.pilot_strain), num_param("limit", kStrainInRun)});
        }
    }
    if (r.omega_body > 0 && r.omega_max < kSpinRatio * r.omega_body) {
        char b[320];
        std::snprintf(b, sizeof b,
                      "omega_max = %.3g rad/s is only %.2g times the rotation rate %.3g rad/s (below %g): the body is "
                      "soft relative to its spin; raise k or lower the spin",
                      r.omega_max, r.omega_max / r.omega_body, r.omega_body, kSpinRatio);
        warn(r, "spin_near_omega_max", r.omega_max / r.omega_body, kSpinRatio, b,
             {num_param("omega_max", r.omega_max), num_param("ratio", r.omega_max / r.omega_body),
              num_param("omega_body", r.omega_body), num_param("limit", kSpinRatio)});
    }

    const double scale = energy_scale(m, s);
    // The methods' pilots spend the rest of the budget, in integrator order.
    const double budget = std::max(kAdviseWork, meter.used);
    meter.stop = budget;
    detail::ConstraintLoadMemo load_memo;  // the constraint methods' shared load frequency
    for (const auto& name : integrator_names()) {
        StabilityReport::Limit l;
        l.integrator = name;
        l.label = std::string(make_integrator(name)->label());
        meter.cut = false;
        if (is_constraint_method(name)) {
            // The constraint methods: the limit is set by the motion the constraints leave (soft
            // springs, the load they carry, contact, the body's rotation), not by the rigid springs'
            // omega_max.
            detail::constraint_limit(m, s, r.omega_max, r.omega_contact, l, &meter.used, &load_memo);
            l.basis = "constraints";
            r.limits.push_back(l);
            continue;
        }
        if (method_basis(name) == Basis::linear) {
            l.basis = "linear";
            l.h_omega = stability_limit(name, r.zeta);
            // Check by a pilot of 3000 steps at half the linear advice, through the first contact:
            // where E + W drifts by more than 1 % (undamped transverse modes under explicit Euler, impacts on
            // a floor, the nonlinearity of a soft rotating body), the advice is halved until it
            // holds (at most 8 times). Adaptive methods choose their own steps: not checked.
            l.linear_dt = r.omega_step > 0 ? l.h_omega / r.omega_step : std::numeric_limits<double>::infinity();
            if (pilots && l.h_omega > 0 && std::isfinite(l.h_omega) && !make_integrator(name)->adaptive()) {
                for (int j = 0; j < 8; ++j) {
                    const double h = 0.5 * l.h_omega / r.omega_step;
                    const int steps = pilot_length(kCheckSteps, t_contact, h, step_cap);
                    const PilotRun run = pilot_run(m, s, name, h, steps, 1e-2 * scale, meter, INFINITY, true);
                    if (run.cut) {
                        // Out of budget: the check is incomplete; the limit found so far stands.
                        l.work_limited = true;
                        break;
                    }
                    if (run.ok) break;
                    l.h_omega *= 0.5;
                    l.basis = "pilot";
                }
            } else if (const StabilityReport::Limit* old = opt.previous ? opt.previous->find(name) : nullptr;
                       !pilots && old && old->basis == "pilot" && old->h_omega < l.h_omega) {
                // Re-linearised during a run: the last pilot's lowered limit on h*omega_step holds.
                l.h_omega = old->h_omega;
                l.basis = "pilot";
            }
        } else if (pilots && 3 * m.n_free <= kPilotMaxDofs) {
            // Pilot ladder: h*omega_step = 1, 2, 4, ... 1024; the limit is the last rung whose run
            // held (E + W within 1 % of the energy scale, Newton converged within kPilotStepWork
            // per step); the top rung is the most it reports (a step no run has tried is never
            // advised). Where the first rung fails, the ladder goes down, 1/2 ... 1/16 (Newton
            // that needs more iterations than a practical step allows: k = 1e9 on 1e-3 kg).
            const bool two_sided = !dissipative(name);
            double failed = INFINITY;  // the lowest rung whose run failed (not cut by the budget)
            auto rung = [&](double z) {
                const double h = z / r.omega_step;
                const int steps = pilot_length(std::max(32, pilot_steps / 8), t_contact, h, step_cap / 4);
                const PilotRun run = pilot_run(m, s, name, h, steps, 1e-2 * scale, meter, kPilotStepWork * steps, two_sided);
                if (!run.ok && !run.cut) failed = std::min(failed, z);
                return run.ok;
            };
            l.basis = "pilot";
            l.h_omega = 0;
            if (rung(1)) {
                l.h_omega = 1;
                for (double z = 2; z <= 1024 && rung(z); z *= 2) l.h_omega = z;
            } else {
                for (double z = 0.5; z >= 1.0 / 16 && l.h_omega == 0; z *= 0.5)
                    if (rung(z)) l.h_omega = z;
            }
            // A rung's pilot covers a few hundred steps, a third or less of the time that the run
            // the advice is for (3000 steps at half the advice) covers: later impacts, the slow
            // growth of a soft rotating body. The advice is checked as a linear method's is, by a
            // pilot of 3000 steps at half of it through the first contact, and halved until that
            // holds (at most 8 times).
            for (int j = 0; j < 8 && l.h_omega > 0 && !meter.cut; ++j) {
                const double h = 0.5 * l.h_omega / r.omega_step;
                const int steps = pilot_length(kCheckSteps, t_contact, h, step_cap);
                if (pilot_run(m, s, name, h, steps, 1e-2 * scale, meter, kPilotStepWork * steps, two_sided).ok) break;
                if (meter.cut) break;
                l.h_omega *= 0.5;
            }
            if (meter.cut) {
                // Out of budget before the ladder and its check were done: the bound, or lower
                // where the ladder found less (the last rung that held, half the lowest that failed).
                l.basis = "bound";
                l.work_limited = true;
                l.h_omega = std::min({l.h_omega > 0 ? l.h_omega : kBoundHOmega, 0.5 * failed, kBoundHOmega});
            }
        } else if (const StabilityReport::Limit* old = opt.previous ? opt.previous->find(name) : nullptr;
                   old && old->basis == "pilot") {
            l.basis = "pilot";
            l.h_omega = old->h_omega;
        } else {
            l.basis = "bound";
            l.h_omega = kBoundHOmega;
        }
        if (r.omega_step <= 0) l.stable_dt = std::numeric_limits<double>::infinity();
        else l.stable_dt = l.h_omega / r.omega_step;
        r.limits.push_back(l);
    }
    r.work = meter.used;
    r.work_budget = pilots ? budget : 0.0;
    return r;
}

CodedMessage instability_report(double t, double h, const StabilityReport& r, std::string_view integrator) {
    const auto* l = r.find(integrator);
    const double ho = h * r.omega_step;
    char buf[768];
    const std::string label = l ? l->label : std::string(integrator);
    const std::string possessive = label + (label.back() == 's' ? "'" : "'s");
    CodedMessage out;
    out.params = {num_param("t", t), num_param("dt", h), num_param("h_omega", ho), text_param("integrator", label)};
    if (l && !l->note.empty()) {
        out.code = "unstable_constraint";
        out.params.push_back(num_param("stable_dt", l->stable_dt));
        out.params.insert(out.params.end(), l->note_params.begin(), l->note_params.end());
        std::snprintf(buf, sizeof buf, "unstable at t = %.6g: dt = %.3g against %s stable dt %.2e; %s", t, h,
                      possessive.c_str(), l->stable_dt, l->note.c_str());
    } else if (!l) {
        out.code = "unstable_unknown_integrator";
        std::snprintf(buf, sizeof buf, "unstable at t = %.6g: h*omega_step = %.3g with %s", t, ho, label.c_str());
    } else if (l->h_omega == 0) {
        out.code = "unstable_every_dt";
        std::snprintf(buf, sizeof buf,
                      "unstable at t = %.6g: %s is unstable at every dt on undamped springs (h*omega_step = %.3g); "
                      "use symplectic_euler, verlet or rk4",
                      t, label.c_str(), ho);
    } else if (ho > l->h_omega) {
        out.code = "unstable_above_limit";
        out.params.push_back(num_param("limit", l->h_omega));
        out.params.push_back(num_param("stable_dt", l->stable_dt));
        std::snprintf(buf, sizeof buf, "unstable at t = %.6g: h*omega_step = %.3g exceeds %s limit %.3g; stable for dt <= %.2e",
                      t, ho, possessive.c_str(), l->h_omega, l->stable_dt);
    } else {
        out.code = "unstable_within_limit";
        out.params.push_back(num_param("limit", l->h_omega));
        out.params.push_back(num_param("try_dt", 0.5 * h));
        std::snprintf(buf, sizeof buf,
                      "unstable at t = %.6g: h*omega_step = %.3g is within %s limit %.3g, so the growth comes from "
                      "contact or large deformation; try dt <= %.2e",
                      t, ho, possessive.c_str(), l->h_omega, 0.5 * h);
    }
    out.message = buf;
    return out;
}

std::string instability_message(double t, double h, const StabilityReport& r, std::string_view integrator) {
    return instability_report(t, h, r, integrator).message;
}

}  // namespace hooke
