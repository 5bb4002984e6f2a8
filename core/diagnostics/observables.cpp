// Measuring lesson observables from a run (periods, nutation, precession, energy drift, ...).
#include "hooke/observables.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Dense>

#include "hooke/simulation.hpp"
#include "hooke/theory.hpp"
#include "hooke/vec3.hpp"

namespace hooke {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Vec3 particle(const Simulation& sim, long j) {
    const auto& x = sim.state().x;
    return {x[3 * std::size_t(j)], x[3 * std::size_t(j) + 1], x[3 * std::size_t(j) + 2]};
}
double mat_quad(const Mat3& I, const Vec3& n) {
    double s = 0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) s += n[r] * I[3 * r + c] * n[c];
    return s;
}

/// Times of upward zero crossings of a sampled signal (linear interpolation between samples).
std::vector<double> upward_crossings(const std::vector<double>& t, const std::vector<double>& s) {
    std::vector<double> out;
    for (std::size_t i = 1; i < s.size(); ++i)
        if (s[i - 1] < 0 && s[i] >= 0) out.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-s[i - 1]) / (s[i] - s[i - 1]));
    return out;
}

/// Mean spacing of successive event times (NaN with fewer than two).
double mean_spacing(const std::vector<double>& e) {
    if (e.size() < 2) return kNaN;
    return (e.back() - e.front()) / double(e.size() - 1);
}

/// Maxima of a noisy oscillating signal: one per excursion above the mid level (hysteresis of 10 %
/// of the range so stiff-spring jitter cannot split an excursion), refined by a parabola through the
/// largest sample and its neighbours. Returns (time, value) pairs.
std::vector<std::pair<double, double>> excursion_maxima(const std::vector<double>& t, const std::vector<double>& s) {
    std::vector<std::pair<double, double>> out;
    if (s.size() < 3) return out;
    const auto [mn, mx] = std::minmax_element(s.begin(), s.end());
    const double mid = 0.5 * (*mn + *mx), eps = 0.1 * (*mx - *mn);
    bool above = s[0] > mid;
    std::size_t best = 0;
    bool have = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (!above && s[i] > mid + eps) {
            above = true;
            best = i;
            have = true;
        }
        if (above) {
            if (s[i] > s[best]) best = i;
            if (s[i] < mid - eps) {
                above = false;
                if (have && best > 0 && best + 1 < s.size()) {
                    const double y0 = s[best - 1], y1 = s[best], y2 = s[best + 1];
                    const double den = y0 - 2 * y1 + y2;
                    const double off = den != 0 ? 0.5 * (y0 - y2) / den : 0.0;
                    const double dt = t[best + 1] - t[best];
                    out.emplace_back(t[best] + off * dt, y1 - 0.25 * (y0 - y2) * off);
                }
                have = false;
            }
        }
    }
    return out;
}

/// True when every plane is horizontal and frictionless (the horizontal centre-of-mass motion is free).
bool frictionless(const Model& m) {
    for (const Plane& pl : m.planes)
        if (pl.friction > 0 || std::fabs(pl.normal[2]) != 1) return false;
    return !m.planes.empty() && m.gravity[0] == 0 && m.gravity[1] == 0;
}

/// Energy and angular-momentum bookkeeping common to every lesson.
struct Invariants {
    double e0 = 0, max_drift = 0, lz0 = 0, max_lz_drift = 0;
    void start(const Diagnostics& d) {
        e0 = d.total;
        lz0 = d.angular_momentum[2];
    }
    void sample(const Diagnostics& d) {
        max_drift = std::max(max_drift, std::fabs(d.total - e0));
        max_lz_drift = std::max(max_lz_drift, std::fabs(d.angular_momentum[2] - lz0));
    }
};

void add(LessonReport& r, const char* key, const char* label, const char* unit, double value, double theory = kNaN) {
    r.observables.push_back({key, label, unit, value, theory});
}

/// Step the simulation to `duration`, calling `sample` after every step; records invariants.
template <class F>
void run(Simulation& sim, double duration, LessonReport& r, Invariants& inv, F&& sample) {
    inv.start(sim.diagnostics());
    sample();
    while (sim.state().t < duration) {
        if (sim.step(1) == RunStatus::unstable) break;
        inv.sample(sim.diagnostics());
        sample();
    }
    r.steps = sim.steps_taken();
    if (sim.blowup()) {
        r.status = "unstable";
        r.message = sim.blowup()->message;
    }
}

void analyze_pendulum(Simulation& sim, double duration, LessonReport& r) {
    const theory::RigidParams rp = theory::rigid_params(sim.model(), sim.state());
    const Vec3 g = sim.model().gravity;
    const Vec3 d = sub(rp.com, rp.pivot);
    // Swing plane: vertical plane through the pivot and the centre of mass; e is its horizontal axis.
    const Vec3 gdir = scale(g, 1 / norm(g));
    Vec3 e = sub(d, scale(gdir, dot(d, gdir)));
    e = scale(e, 1 / norm(e));
    const double theta0 = std::acos(std::clamp(dot(d, gdir) / norm(d), -1.0, 1.0));
    Vec3 axis = cross(d, gdir);
    axis = scale(axis, 1 / norm(axis));
    const double T_theory = theory::pendulum_period(mat_quad(rp.inertia_pivot, axis), rp.mass * norm(g) * norm(d), theta0);

    std::vector<double> ts, ss;
    Invariants inv;
    run(sim, duration, r, inv, [&] {
        const Diagnostics dg = sim.diagnostics();
        ts.push_back(dg.t);
        ss.push_back(dot(sub(dg.com, rp.pivot), e));
    });
    add(r, "period", "pendulum period", "s", mean_spacing(upward_crossings(ts, ss)), T_theory);
    add(r, "amplitude", "release angle", "deg", theta0 * 180 / std::numbers::pi);
    add(r, "energy_drift", "max |E + W - E0|", "J", inv.max_drift, 0.0);
    add(r, "lz_drift", "max |Lz - Lz0|", "kg m^2/s", inv.max_lz_drift, 0.0);
}

/// The symmetric-top theory for the current state (tip = the pivot role's particle, figure axis from it to the axis role's).
theory::TopMotion top_theory(const Simulation& sim, long iv, long ip, double* spin_momentum) {
    const theory::RigidParams rp = theory::rigid_params(sim.model(), sim.state());
    const Vec3 axis_vec = sub(particle(sim, ip), particle(sim, iv));
    const Vec3 e3 = scale(axis_vec, 1 / norm(axis_vec));
    const double I3 = mat_quad(rp.inertia_pivot, e3);
    const double trace = rp.inertia_pivot[0] + rp.inertia_pivot[4] + rp.inertia_pivot[8];
    const double I1 = 0.5 * (trace - I3);
    const double mgl = rp.mass * norm(sim.model().gravity) * dot(sub(rp.com, rp.pivot), e3);
    // Angular velocity of the (nearly rigid) body: omega = I^-1 L about the tip.
    Eigen::Matrix3d I;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) I(a, b) = rp.inertia_pivot[3 * a + b];
    const Vec3 L = sim.diagnostics().angular_momentum;
    const Eigen::Vector3d w = I.inverse() * Eigen::Vector3d(L[0], L[1], L[2]);
    const Vec3 omega{w[0], w[1], w[2]};
    const double spin3 = dot(omega, e3);
    const double u0 = e3[2];
    // omega = phi' z + psi' e3 (theta' = 0): the part off e3 is phi' (z - u0 e3).
    const Vec3 zperp = sub(Vec3{0, 0, 1}, scale(e3, u0));
    const double phidot0 = dot(omega, zperp) / dot(zperp, zperp);
    if (spin_momentum) *spin_momentum = I3 * std::fabs(spin3);
    return theory::symmetric_top(I1, I3, mgl, std::acos(u0), spin3, phidot0);
}

void analyze_top(Simulation& sim, double duration, LessonReport& r, bool symmetric) {
    const long iv = sim.model().role_pivot, ip = sim.model().role_axis;
    if (iv < 0 || ip < 0) throw std::invalid_argument("a top lesson needs the roles 'pivot' and 'axis' (scene \"roles\")");
    double spin_L = 0;
    const theory::TopMotion th = top_theory(sim, iv, ip, &spin_L);
    std::vector<double> ts, tilt, az;
    double vibration = 0;
    Invariants inv;
    AngleUnwrap unwrap;
    run(sim, duration, r, inv, [&] {
        vibration = std::max(vibration, sim.diagnostics().vibration);
        const TopAxis u = *top_axis(sim.model(), sim.state().x.data());
        ts.push_back(sim.state().t);
        tilt.push_back(u.tilt);
        az.push_back(unwrap.next(u.azimuth));
    });
    const auto maxima = excursion_maxima(ts, tilt);
    double t_nut = kNaN, prec = kNaN;
    if (maxima.size() >= 2) {
        t_nut = (maxima.back().first - maxima.front().first) / double(maxima.size() - 1);
        // Mean precession between same-phase points (first and last tilt maxima), phi interpolated.
        auto phi_at = [&](double t) {
            auto it = std::lower_bound(ts.begin(), ts.end(), t);
            const std::size_t i = std::size_t(std::clamp<long>(it - ts.begin(), 1, long(ts.size()) - 1));
            const double f = (t - ts[i - 1]) / (ts[i] - ts[i - 1]);
            return az[i - 1] + f * (az[i] - az[i - 1]);
        };
        prec = (phi_at(maxima.back().first) - phi_at(maxima.front().first)) / (maxima.back().first - maxima.front().first);
    }
    double max_tilt = 0;
    for (const auto& m : maxima) max_tilt = std::max(max_tilt, m.second);
    const double nan = kNaN;
    add(r, "nutation_period", "nutation period", "s", t_nut, symmetric ? th.nutation_period : nan);
    add(r, "mean_precession", "mean precession rate", "rad/s", prec, symmetric ? th.mean_precession : nan);
    add(r, "max_tilt", "max tilt", "deg", max_tilt * 180 / std::numbers::pi, symmetric ? th.theta_max * 180 / std::numbers::pi : nan);
    add(r, "energy_drift", "max |E + W - E0|", "J", inv.max_drift, 0.0);
    add(r, "lz_drift_rel", "max |Lz - Lz0| / (I3 omega3)", "-", inv.max_lz_drift / spin_L, 0.0);
    add(r, "max_vibration", "max energy in the spring vibrations", "J", vibration);
}

void analyze_drop(Simulation& sim, double duration, LessonReport& r) {
    const Model& m = sim.model();
    const Diagnostics d0 = sim.diagnostics();
    const Vec3 v0 = scale(d0.momentum, 1 / d0.mass), g = m.gravity;
    // Free fall of the centre of mass until the first particle comes within reach of a plane.
    double fall_error = 0, first_contact = kNaN, min_gap = std::numeric_limits<double>::infinity();
    Vec3 com_xy0 = d0.com;
    double lateral = 0;
    Invariants inv;
    run(sim, duration, r, inv, [&] {
        const Diagnostics d = sim.diagnostics();
        bool contact = false;
        for (const Plane& pl : m.planes)
            for (std::size_t p = 0; p < m.n_free; ++p) {
                const Vec3 x = particle(sim, long(p));
                const double dist = dot(sub(x, pl.point), pl.normal);
                contact = contact || dist < pl.reach;
                min_gap = std::min(min_gap, dist / pl.reach);
            }
        if (contact && std::isnan(first_contact)) first_contact = d.t;
        if (std::isnan(first_contact)) {
            for (int c = 0; c < 3; ++c) {
                const double expect = d0.com[c] + v0[c] * d.t + 0.5 * g[c] * d.t * d.t;
                fall_error = std::max(fall_error, std::fabs(d.com[c] - expect));
            }
        }
        // horizontal deviation from the initial uniform motion of the centre of mass
        lateral = std::max(lateral, std::hypot(d.com[0] - com_xy0[0] - v0[0] * d.t, d.com[1] - com_xy0[1] - v0[1] * d.t));
    });
    const Diagnostics d = sim.diagnostics();
    add(r, "free_fall_error", "centre of mass vs free fall before contact", "m", fall_error, 0.0);
    add(r, "first_contact", "first contact", "s", first_contact);
    add(r, "min_gap", "closest approach / reach (barrier at 0.1)", "-", min_gap);
    // Without friction the floor pushes only along its normal (vertical): no horizontal force.
    add(r, "lateral_com", "max horizontal deviation of the centre of mass from uniform motion", "m", lateral,
        frictionless(m) ? 0.0 : kNaN);
    add(r, "final_kinetic", "kinetic energy at the end", "J", d.kinetic);
    add(r, "energy_drift", "max |E + W - E0|", "J", inv.max_drift, 0.0);
}

void analyze_free_top(Simulation& sim, double duration, LessonReport& r) {
    const long iv = sim.model().role_pivot, ip = sim.model().role_axis;
    if (iv < 0 || ip < 0) throw std::invalid_argument("a top lesson needs the roles 'pivot' and 'axis' (scene \"roles\")");
    const Vec3 c0 = sim.diagnostics().com, v0 = particle(sim, iv);
    double com_travel = 0, vertex_travel = 0, tilt = 0, vibration = 0;
    Invariants inv;
    run(sim, duration, r, inv, [&] {
        vibration = std::max(vibration, sim.diagnostics().vibration);
        const Vec3 c = sim.diagnostics().com, v = particle(sim, iv);
        com_travel = std::max(com_travel, std::hypot(c[0] - c0[0], c[1] - c0[1]));
        vertex_travel = std::max(vertex_travel, std::hypot(v[0] - v0[0], v[1] - v0[1]));
        tilt = top_axis(sim.model(), sim.state().x.data())->tilt;
    });
    add(r, "com_travel", "max horizontal travel of the centre of mass", "m", com_travel, frictionless(sim.model()) ? 0.0 : kNaN);
    add(r, "vertex_travel", "max horizontal travel of the vertex", "m", vertex_travel);
    add(r, "final_tilt", "tilt at the end", "deg", tilt * 180 / std::numbers::pi);
    add(r, "energy_drift", "max |E + W - E0|", "J", inv.max_drift, 0.0);
    add(r, "max_vibration", "max energy in the spring vibrations", "J", vibration);
}

void analyze_stability(Simulation& sim, double duration, LessonReport& r) {
    const StabilityReport adv = sim.advisor();
    const auto* lim = adv.find(sim.spec().integrator.name);
    Invariants inv;
    run(sim, duration, r, inv, [] {});
    add(r, "omega_max", "omega_max (advisor)", "rad/s", adv.omega_max);
    add(r, "h_omega", "dt * omega_max", "-", sim.dt() * adv.omega_max, lim ? lim->h_omega : kNaN);
    add(r, "stable_dt", "largest stable dt", "s", lim ? lim->stable_dt : kNaN);
    add(r, "blowup_t", "blow-up detected at", "s", sim.blowup() ? sim.blowup()->t_detected : kNaN);
}

}  // namespace

std::optional<TopAxis> top_axis(const Model& m, const double* x) {
    if (m.role_pivot < 0 || m.role_axis < 0) return std::nullopt;
    const double* xv = x + 3 * std::size_t(m.role_pivot);
    const double* xp = x + 3 * std::size_t(m.role_axis);
    const Vec3 u = sub(Vec3{xp[0], xp[1], xp[2]}, Vec3{xv[0], xv[1], xv[2]});
    return TopAxis{std::acos(std::clamp(u[2] / norm(u), -1.0, 1.0)), std::atan2(u[1], u[0])};
}

double AngleUnwrap::next(double phi) {
    if (started_) {
        while (phi + unwrap_ - last_ > std::numbers::pi) unwrap_ -= 2 * std::numbers::pi;
        while (phi + unwrap_ - last_ < -std::numbers::pi) unwrap_ += 2 * std::numbers::pi;
    }
    started_ = true;
    last_ = phi + unwrap_;
    return last_;
}

std::array<double, 2> TopTrace::sample(const Model& model, const State& state) {
    const auto u = top_axis(model, state.x.data());
    if (!u) return {kNaN, kNaN};
    if (state.t < t_last_) unwrap_.reset();
    t_last_ = state.t;
    return {u->tilt, unwrap_.next(u->azimuth)};
}

double Observable::error() const {
    if (std::isnan(theory)) return kNaN;
    return theory == 0 ? std::fabs(value - theory) : std::fabs(value - theory) / std::fabs(theory);
}

const Observable* LessonReport::find(std::string_view key) const {
    for (const auto& o : observables)
        if (o.key == key) return &o;
    return nullptr;
}

LessonReport analyze_lesson(const SceneSpec& spec, const std::string& kind, double duration) {
    Simulation sim(spec);
    LessonReport r;
    if (kind == "pendulum") analyze_pendulum(sim, duration, r);
    else if (kind == "top") analyze_top(sim, duration, r, true);
    else if (kind == "top_unbalanced") analyze_top(sim, duration, r, false);
    else if (kind == "drop") analyze_drop(sim, duration, r);
    else if (kind == "free_top") analyze_free_top(sim, duration, r);
    else if (kind == "stability") analyze_stability(sim, duration, r);
    else throw std::invalid_argument("unknown analysis kind '" + kind + "' (pendulum, top, top_unbalanced, drop, free_top, stability)");
    return r;
}

}  // namespace hooke
