// Measuring lesson observables from a run (periods, nutation, precession, energy drift, ...).
#include "hooke/observables.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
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

// ---- Course lessons 09..14 -------------------------------------------------------------------

Vec3 velocity(const Simulation& sim, long j) {
    const auto& v = sim.state().v;
    return {v[3 * std::size_t(j)], v[3 * std::size_t(j) + 1], v[3 * std::size_t(j) + 2]};
}

/// E + W of the current state [J] (cheaper than the full diagnostics).
double energy_plus_work(const Simulation& sim) { return mechanical_energy(sim.model(), sim.state()) + sim.state().dissipated; }

/// Step to `duration` (or the blow-up), calling `sample` before the first step and after every one.
/// Records the run's status and the largest |E + W - E0| in `max_drift`.
template <class F>
void run_light(Simulation& sim, double duration, LessonReport& r, double& max_drift, F&& sample) {
    const double e0 = energy_plus_work(sim);
    sample();
    while (sim.state().t < duration) {
        if (sim.step(1) == RunStatus::unstable) break;
        max_drift = std::max(max_drift, std::fabs(energy_plus_work(sim) - e0));
        sample();
    }
    r.steps = sim.steps_taken();
    if (sim.blowup()) {
        r.status = "unstable";
        r.message = sim.blowup()->message;
    }
}

/// Local maxima of a smooth sampled signal above `floor`, refined by a parabola through the
/// largest sample and its neighbours: (time, value) pairs.
std::vector<std::pair<double, double>> local_maxima(const std::vector<double>& t, const std::vector<double>& s, double floor) {
    std::vector<std::pair<double, double>> out;
    for (std::size_t i = 1; i + 1 < s.size(); ++i) {
        if (!(s[i] > s[i - 1] && s[i] >= s[i + 1] && s[i] > floor)) continue;
        const double y0 = s[i - 1], y1 = s[i], y2 = s[i + 1];
        const double den = y0 - 2 * y1 + y2;
        const double off = den != 0 ? 0.5 * (y0 - y2) / den : 0.0;
        out.emplace_back(t[i] + off * (t[i + 1] - t[i]), y1 - 0.25 * (y0 - y2) * off);
    }
    return out;
}

/// Least-squares slope of y against x (NaN with fewer than two points).
double ls_slope(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = x.size();
    if (n < 2) return kNaN;
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < n; ++i) mx += x[i] / double(n), my += y[i] / double(n);
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < n; ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
    return sxy / sxx;
}

/// The pinned and the free end of a spring of the scene (model indices), or false when the spring
/// does not join a pinned particle to a free one.
bool anchor_and_bob(const Simulation& sim, const SpringSpec& sp, long& anchor, long& bob) {
    const SceneSpec& spec = sim.spec();
    const auto& pa = spec.particles[sp.a];
    const auto& pb = spec.particles[sp.b];
    if (pa.pinned == pb.pinned) return false;
    anchor = sim.model().index_of(pa.pinned ? pa.id : pb.id);
    bob = sim.model().index_of(pa.pinned ? pb.id : pa.id);
    return true;
}

double rest_length(const SceneSpec& spec, const SpringSpec& sp) {
    if (sp.rest) return *sp.rest;
    return norm(sub(spec.particles[sp.b].x, spec.particles[sp.a].x));
}

/// Vertical masses on springs (generate spring): period, decay rate, settling times (PHYSICS.md 7).
void analyze_spring(Simulation& sim, double duration, LessonReport& r) {
    const SceneSpec& spec = sim.spec();
    const double gz = sim.model().gravity[2];
    struct Osc {
        long anchor = -1, bob = -1;
        double omega0 = 0, zeta = 0, z_eq = 0;
        std::string id;
        std::vector<double> s;
    };
    std::vector<Osc> osc;
    for (const SpringSpec& sp : spec.springs) {
        Osc o;
        if (!anchor_and_bob(sim, sp, o.anchor, o.bob)) continue;
        const double m = sim.model().mass[std::size_t(o.bob)];
        o.omega0 = std::sqrt(sp.k / m);
        o.zeta = sp.c / (2 * std::sqrt(sp.k * m));
        if (std::fabs(o.zeta - 1) < 1e-12) o.zeta = 1;
        // Equilibrium: the spring hangs below its anchor, stretched by m g / k.
        o.z_eq = particle(sim, o.anchor)[2] - rest_length(spec, sp) + m * gz / sp.k;
        o.id = spec.particles[sp.a].pinned ? spec.particles[sp.b].id : spec.particles[sp.a].id;
        osc.push_back(std::move(o));
    }
    if (osc.empty()) throw std::invalid_argument("a spring lesson needs springs from a pinned anchor to a free mass");
    std::vector<double> ts;
    double drift = 0;
    run_light(sim, duration, r, drift, [&] {
        ts.push_back(sim.state().t);
        for (Osc& o : osc) o.s.push_back(particle(sim, o.bob)[2] - o.z_eq);
    });
    for (const Osc& o : osc) {
        const std::string who = " (" + o.id + ", zeta " + [&] {
            char b[16];
            std::snprintf(b, sizeof b, "%.3g", o.zeta);
            return std::string(b);
        }() + ")";
        if (o.zeta < 1) {
            // Peaks below 1e-6 of the pull are left out: there the round-off of the positions
            // (1e-16 of the spring's length) starts to shift the parabola through the samples.
            const auto peaks = local_maxima(ts, o.s, 1e-6 * std::fabs(o.s[0]));
            double period = kNaN;
            if (peaks.size() >= 2) period = (peaks.back().first - peaks.front().first) / double(peaks.size() - 1);
            const bool free = o.zeta == 0;
            r.observables.push_back({free ? "period_" + o.id : "damped_period_" + o.id, (free ? "period" : "damped period") + who, "s",
                                     period, theory::damped_period(o.omega0, o.zeta)});
            if (!free) {
                std::vector<double> pt, lv;
                for (const auto& [t, v] : peaks) pt.push_back(t), lv.push_back(std::log(v));
                r.observables.push_back({"decay_rate_" + o.id, "amplitude decay rate" + who, "1/s", -ls_slope(pt, lv), o.zeta * o.omega0});
            }
        } else {
            // First time the displacement falls to 1 % of the release (linear interpolation).
            double settle = kNaN;
            for (std::size_t i = 1; i < o.s.size() && std::isnan(settle); ++i) {
                const double f0 = o.s[i - 1] / o.s[0], f1 = o.s[i] / o.s[0];
                if (f0 > 0.01 && f1 <= 0.01) settle = ts[i - 1] + (ts[i] - ts[i - 1]) * (f0 - 0.01) / (f0 - f1);
            }
            double overshoot = 0;
            for (double v : o.s) overshoot = std::max(overshoot, -v / o.s[0]);
            r.observables.push_back({"settle_" + o.id, "time to 1 % of the pull" + who, "s", settle,
                                     theory::damped_settle_time(o.omega0, o.zeta, 0.01)});
            r.observables.push_back({"overshoot_" + o.id, "overshoot past equilibrium / pull" + who, "-", overshoot, 0.0});
        }
    }
    add(r, "energy_drift", "max |E + W - E0|", "J", drift, 0.0);
}

/// Simple pendulums, one spring each from a pinned pivot (generate pendulum): period vs amplitude.
void analyze_pendulums(Simulation& sim, double duration, LessonReport& r) {
    const SceneSpec& spec = sim.spec();
    const Vec3 g = sim.model().gravity;
    const Vec3 gdir = scale(g, 1 / norm(g));
    struct Bob {
        long pivot = -1, bob = -1;
        double length = 0, theta0 = 0;
        Vec3 e{};
        std::vector<double> s;
    };
    std::vector<Bob> bobs;
    for (const SpringSpec& sp : spec.springs) {
        Bob b;
        if (!anchor_and_bob(sim, sp, b.pivot, b.bob)) continue;
        b.length = rest_length(spec, sp);
        const Vec3 d = sub(particle(sim, b.bob), particle(sim, b.pivot));
        b.theta0 = std::acos(std::clamp(dot(d, gdir) / norm(d), -1.0, 1.0));
        b.e = sub(d, scale(gdir, dot(d, gdir)));
        if (norm(b.e) == 0) throw std::invalid_argument("a pendulum lesson's bob must start off the vertical");
        b.e = scale(b.e, 1 / norm(b.e));
        bobs.push_back(std::move(b));
    }
    if (bobs.empty()) throw std::invalid_argument("a pendulum lesson needs springs from a pinned pivot to a free bob");
    std::vector<double> ts;
    double drift = 0;
    run_light(sim, duration, r, drift, [&] {
        ts.push_back(sim.state().t);
        for (Bob& b : bobs) b.s.push_back(dot(sub(particle(sim, b.bob), particle(sim, b.pivot)), b.e));
    });
    const double gn = norm(g);
    add(r, "small_angle_period", "small-angle period 2 pi sqrt(L/g) (first rod)", "s",
        2 * std::numbers::pi * std::sqrt(bobs.front().length / gn));
    for (const Bob& b : bobs) {
        const double deg = b.theta0 * 180 / std::numbers::pi;
        char key[32], label[64];
        std::snprintf(key, sizeof key, "period_%ld", std::lround(deg));
        std::snprintf(label, sizeof label, "period, released at %.4g deg", deg);
        r.observables.push_back({key, label, "s", mean_spacing(upward_crossings(ts, b.s)),
                                 theory::simple_pendulum_period(b.length, gn, b.theta0)});
    }
    add(r, "energy_drift", "max |E + W - E0|", "J", drift, 0.0);
}

/// One undamped spring (generate oscillator) under explicit Euler, symplectic Euler and Verlet.
void analyze_euler_energy(Simulation& sim, double duration, LessonReport& r) {
    const SceneSpec& spec = sim.spec();
    long anchor = -1, bob = -1;
    if (spec.springs.size() != 1 || !anchor_and_bob(sim, spec.springs[0], anchor, bob))
        throw std::invalid_argument("an integrator lesson needs one spring from a pinned anchor to a free mass");
    const double omega = std::sqrt(spec.springs[0].k / sim.model().mass[std::size_t(bob)]);
    const double h = sim.dt();
    // The scene's own integrator: the energy factor per step, from the last good state.
    const double e0 = energy_plus_work(sim);
    double drift = 0;
    run_light(sim, duration, r, drift, [] {});
    const double steps = std::round(sim.state().t / h);
    const double growth = std::expm1(std::log(energy_plus_work(sim) / e0) / steps);
    const bool euler = spec.integrator.name == "explicit_euler";
    char label[96];
    std::snprintf(label, sizeof label, "%s: energy gain per step (over %.0f steps)", spec.integrator.name.c_str(), steps);
    add(r, "growth_per_step", label, "-", growth, euler ? theory::explicit_euler_growth(h, omega) : kNaN);
    add(r, "caught_at", "blow-up monitor stopped the run at", "s", sim.blowup() ? sim.blowup()->t_detected : kNaN);
    add(r, "h_omega", "dt * omega", "-", h * omega);
    // The same scene under the two symplectic methods, for the same duration.
    for (const char* name : {"symplectic_euler", "verlet"}) {
        SceneSpec s2 = spec;
        s2.integrator.name = name;
        Simulation other(s2);
        const double f0 = energy_plus_work(other);
        double worst = 0;
        LessonReport ignored;
        run_light(other, duration, ignored, worst, [] {});
        const bool verlet = std::string(name) == "verlet";
        r.observables.push_back({std::string("max_deviation_") + name, std::string(name) + ": max |E - E0| / E0", "-", worst / f0,
                                 verlet ? theory::verlet_max_deviation(h, omega) : theory::symplectic_euler_max_deviation(h, omega)});
    }
}

/// A chain of equal masses between two walls (generate chain): normal-mode frequencies from the
/// modal coordinates of the run, and the speed of the pulse.
void analyze_chain(Simulation& sim, double duration, LessonReport& r) {
    const SceneSpec& spec = sim.spec();
    std::vector<std::size_t> free_ids, walls;
    for (std::size_t i = 0; i < spec.particles.size(); ++i) (spec.particles[i].pinned ? walls : free_ids).push_back(i);
    if (walls.size() != 2 || free_ids.size() < 2 || spec.springs.size() != free_ids.size() + 1)
        throw std::invalid_argument("a chain lesson needs n free masses, two pinned walls and n + 1 springs");
    // Masses in order along the chain, from the wall listed first.
    const Vec3 w0 = spec.particles[walls[0]].x, w1 = spec.particles[walls[1]].x;
    const Vec3 dir = scale(sub(w1, w0), 1 / norm(sub(w1, w0)));
    std::sort(free_ids.begin(), free_ids.end(),
              [&](std::size_t a, std::size_t b) { return dot(sub(spec.particles[a].x, w0), dir) < dot(sub(spec.particles[b].x, w0), dir); });
    const int n = int(free_ids.size());
    const double a = norm(sub(w1, w0)) / (n + 1);
    const double k = spec.springs[0].k, m = spec.particles[free_ids[0]].m;
    std::vector<long> idx;
    for (std::size_t i : free_ids) idx.push_back(sim.model().index_of(spec.particles[i].id));
    auto displacement = [&](int i) { return dot(sub(particle(sim, idx[std::size_t(i)]), w0), dir) - (i + 1) * a; };
    // The pulse: the mass displaced most at the start; watched 4 and 14 masses further on.
    int centre = 0;
    for (int i = 0; i < n; ++i)
        if (std::fabs(displacement(i)) > std::fabs(displacement(centre))) centre = i;
    const double amp = displacement(centre);
    const int w1i = centre + 4, w2i = centre + 14;
    const int modes = std::min(n, 3);
    std::vector<double> ts;
    std::vector<std::vector<double>> q(static_cast<std::size_t>(modes));
    std::vector<double> u1, u2;
    double drift = 0;
    run_light(sim, duration, r, drift, [&] {
        ts.push_back(sim.state().t);
        for (int j = 1; j <= modes; ++j) {
            double s = 0;
            for (int i = 0; i < n; ++i) s += displacement(i) * std::sin(j * std::numbers::pi * (i + 1) / (n + 1));
            q[std::size_t(j - 1)].push_back(s);
        }
        if (w2i < n) u1.push_back(displacement(w1i) / amp), u2.push_back(displacement(w2i) / amp);
    });
    for (int j = 1; j <= modes; ++j) {
        char key[16], label[48];
        std::snprintf(key, sizeof key, "omega_%d", j);
        std::snprintf(label, sizeof label, "normal mode %d frequency", j);
        const double T = mean_spacing(upward_crossings(ts, q[std::size_t(j - 1)]));
        r.observables.push_back({key, label, "rad/s", 2 * std::numbers::pi / T, theory::chain_mode_frequency(k, m, n, j)});
    }
    double speed = kNaN;
    if (w2i < n) {
        const auto p1 = local_maxima(ts, u1, 0.3), p2 = local_maxima(ts, u2, 0.3);
        if (!p1.empty() && !p2.empty()) speed = (w2i - w1i) * a / (p2.front().first - p1.front().first);
    }
    add(r, "pulse_speed", "pulse speed (peak at 4 and 14 masses on)", "m/s", speed, a * std::sqrt(k / m));
    add(r, "energy_drift", "max |E + W - E0|", "J", drift, 0.0);
}

/// Three free boxes spun about their three principal axes (generate racket).
void analyze_racket(Simulation& sim, double duration, LessonReport& r) {
    struct Body {
        std::array<long, 8> idx{};
        Vec3 lhat{};
        double I[3]{}, omega = 0;
        std::vector<double> s;  // axis 1, 3: L.e of a transverse axis; axis 2: the angle of e2 from L
        double max_angle = 0;
        std::vector<double> ls;  // body 2: L.e2, for the flips
    };
    std::array<Body, 3> bodies;
    const Model& model = sim.model();
    for (int b = 0; b < 3; ++b) {
        Body& B = bodies[std::size_t(b)];
        for (int i = 0; i < 8; ++i) {
            B.idx[std::size_t(i)] = model.index_of("s" + std::to_string(b + 1) + "_" + std::to_string(i));
            if (B.idx[std::size_t(i)] < 0) throw std::invalid_argument("a racket lesson needs particles s1_0..s3_7");
        }
        Vec3 c{0, 0, 0};
        double M = 0;
        for (long j : B.idx) {
            const double mj = model.mass[std::size_t(j)];
            c = {c[0] + mj * particle(sim, j)[0], c[1] + mj * particle(sim, j)[1], c[2] + mj * particle(sim, j)[2]};
            M += mj;
        }
        c = scale(c, 1 / M);
        Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
        Vec3 L{0, 0, 0};
        for (long j : B.idx) {
            const double mj = model.mass[std::size_t(j)];
            const Vec3 d = sub(particle(sim, j), c);
            const Vec3 l = scale(cross(d, velocity(sim, j)), mj);
            L = {L[0] + l[0], L[1] + l[1], L[2] + l[2]};
            const Eigen::Vector3d e(d[0], d[1], d[2]);
            I += mj * (e.squaredNorm() * Eigen::Matrix3d::Identity() - e * e.transpose());
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
        for (int i = 0; i < 3; ++i) B.I[i] = es.eigenvalues()[i];
        B.omega = (I.inverse() * Eigen::Vector3d(L[0], L[1], L[2])).norm();
        B.lhat = scale(L, 1 / norm(L));
    }
    auto axis = [&](const Body& B, int k) {  // body axis k (0: x, 1: y, 2: z) from its corners
        const Vec3 d = sub(particle(sim, B.idx[std::size_t(1) << k]), particle(sim, B.idx[0]));
        return scale(d, 1 / norm(d));
    };
    std::vector<double> ts;
    double drift = 0;
    run_light(sim, duration, r, drift, [&] {
        ts.push_back(sim.state().t);
        for (int b = 0; b < 3; ++b) {
            Body& B = bodies[std::size_t(b)];
            const Vec3 spin = axis(B, b);
            const double along = dot(B.lhat, spin);
            const double angle = std::atan2(norm(cross(B.lhat, spin)), std::fabs(along));
            B.max_angle = std::max(B.max_angle, angle);
            if (b == 1) {
                B.s.push_back(angle);
                B.ls.push_back(along);
            } else {
                B.s.push_back(dot(B.lhat, axis(B, b == 0 ? 1 : 0)));
            }
        }
    });
    // Growth: least-squares slope of ln(angle) while it grows from 10 times its start to 0.05 rad.
    const Body& mid = bodies[1];
    std::vector<double> wt, wl;
    for (std::size_t i = 0; i < ts.size() && mid.s[i] < 0.05; ++i)
        if (mid.s[i] > 10 * mid.s[0]) wt.push_back(ts[i]), wl.push_back(std::log(mid.s[i]));
    add(r, "growth_rate", "axis 2: growth rate of the wobble", "1/s", ls_slope(wt, wl),
        theory::spin_perturbation_rate(mid.I[0], mid.I[1], mid.I[2], mid.omega, 2));
    double first_flip = kNaN;
    int flips = 0;
    for (std::size_t i = 1; i < mid.ls.size(); ++i)
        if ((mid.ls[i - 1] > 0) != (mid.ls[i] > 0)) {
            if (flips == 0) first_flip = ts[i];
            ++flips;
        }
    add(r, "first_flip", "axis 2: first flip (the axis turns past 90 deg)", "s", first_flip);
    add(r, "flips", "axis 2: flips in the run", "-", flips);
    for (int b : {0, 2}) {
        const Body& B = bodies[std::size_t(b)];
        const std::string n = std::to_string(b + 1);
        const double T = mean_spacing(upward_crossings(ts, B.s));
        r.observables.push_back({"wobble_" + n, "axis " + n + ": wobble frequency", "rad/s", 2 * std::numbers::pi / T,
                                 theory::spin_perturbation_rate(B.I[0], B.I[1], B.I[2], B.omega, b + 1)});
        r.observables.push_back({"max_angle_" + n, "axis " + n + ": largest angle of the axis from L", "deg", B.max_angle * 180 / std::numbers::pi});
    }
    add(r, "max_angle_2", "axis 2: largest angle of the axis from L", "deg", mid.max_angle * 180 / std::numbers::pi);
    add(r, "energy_drift", "max |E + W - E0|", "J", drift, 0.0);
}

/// A body on an inclined plane with friction (generate incline): sliding acceleration, and the
/// creep of the same body at twice the friction it needs to stick.
void analyze_incline(Simulation& sim, double duration, LessonReport& r) {
    const SceneSpec& spec = sim.spec();
    // planes[0] is the incline (a stop plane may follow, out of reach during the run).
    if (spec.planes.empty()) throw std::invalid_argument("an incline lesson needs a plane");
    const Vec3 g = sim.model().gravity;
    const double gn = norm(g);
    Vec3 n = spec.planes[0].normal;
    n = scale(n, 1 / norm(n));
    const Vec3 along_g = sub(g, scale(n, dot(g, n)));
    const double theta = std::atan2(norm(along_g), -dot(g, n));
    if (norm(along_g) == 0) throw std::invalid_argument("an incline lesson's plane must be tilted");
    const Vec3 down = scale(along_g, 1 / norm(along_g));
    const double mu = spec.planes[0].friction;
    auto slide = [&](Simulation& s, LessonReport& rep, double& drift, std::vector<double>& ts, std::vector<double>& pos) {
        run_light(s, duration, rep, drift, [&] {
            ts.push_back(s.state().t);
            pos.push_back(dot(compute_diagnostics(s.model(), s.state()).com, down));
        });
    };
    // Acceleration: least-squares fit of p0 + v0 t + a t^2 / 2 over the second half of the run
    // (after the contact has settled).
    auto fit_acceleration = [&](const std::vector<double>& ts, const std::vector<double>& pos) {
        Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        for (std::size_t i = 0; i < ts.size(); ++i) {
            if (ts[i] < 0.5 * duration) continue;
            const double t = ts[i] - 0.5 * duration;
            const Eigen::Vector3d row(1, t, 0.5 * t * t);
            A += row * row.transpose();
            b += row * pos[i];
        }
        return Eigen::Vector3d(A.ldlt().solve(b))[2];
    };
    std::vector<double> ts, pos;
    double drift = 0;
    slide(sim, r, drift, ts, pos);
    const bool slides = std::tan(theta) > mu;
    add(r, "angle", "incline angle", "deg", theta * 180 / std::numbers::pi);
    add(r, "acceleration", slides ? "acceleration down the slope" : "acceleration down the slope (sticks: tan theta <= mu)", "m/s^2",
        fit_acceleration(ts, pos), slides ? theory::incline_acceleration(gn, theta, mu) : 0.0);
    add(r, "energy_drift", "max |E + W - E0|", "J", drift, 0.0);
    // The sticking case: mu = 2 tan(theta). The friction cap m |v_t| / (2h) of each particle in
    // contact then balances gravity at the creep speed v = 2 h g sin(theta) M / (mass in contact).
    SceneSpec stick = spec;
    stick.planes[0].friction = 2 * std::tan(theta);
    Simulation s2(stick);
    std::vector<double> t2, p2;
    double drift2 = 0;
    LessonReport ignored;
    slide(s2, ignored, drift2, t2, p2);
    double in_contact = 0, total = 0;
    for (std::size_t p = 0; p < s2.model().n_free; ++p) {
        const double d = dot(sub(particle(s2, long(p)), spec.planes[0].point), n);
        total += s2.model().mass[p];
        if (d < spec.planes[0].reach) in_contact += s2.model().mass[p];
    }
    std::vector<double> late_t, late_p;
    for (std::size_t i = 0; i < t2.size(); ++i)
        if (t2[i] >= 0.5 * duration) late_t.push_back(t2[i]), late_p.push_back(p2[i]);
    add(r, "creep_speed", "creep speed at mu = 2 tan(theta)", "m/s", ls_slope(late_t, late_p),
        in_contact > 0 ? 2 * sim.dt() * gn * std::sin(theta) * total / in_contact : kNaN);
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
    else if (kind == "spring") analyze_spring(sim, duration, r);
    else if (kind == "pendulums") analyze_pendulums(sim, duration, r);
    else if (kind == "euler_energy") analyze_euler_energy(sim, duration, r);
    else if (kind == "chain") analyze_chain(sim, duration, r);
    else if (kind == "racket") analyze_racket(sim, duration, r);
    else if (kind == "incline") analyze_incline(sim, duration, r);
    else
        throw std::invalid_argument("unknown analysis kind '" + kind +
                                    "' (pendulum, top, top_unbalanced, drop, free_top, stability, spring, pendulums, euler_energy, chain, racket, incline)");
    return r;
}

}  // namespace hooke
