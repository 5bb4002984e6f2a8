// Stability at the extremes: advisor vs measured thresholds over a k x m grid, explicit
// Euler, implicit methods at dt = 0.1 with k = 1e9, the monitor, rk45 on a stiff case.
#include <cmath>
#include <numbers>
#include <cstdio>
#include <cstdlib>
#include <doctest/doctest.h>

#include "support/accuracy.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/simulation.hpp"
#include "study/sampled_run.hpp"

using namespace hooke;

namespace {
SceneSpec spring_scene(double k, double m) {
    SceneSpec spec;
    spec.name = "spring";
    spec.gravity = {0, 0, -9.81};
    // Hanging spring stretched by 0.1 % of its length: small enough that an unstable mode grows
    // far past the initial energy before the particle can swing through the anchor (where the
    // |L| nonlinearity would bound the growth).
    spec.particles = {ParticleSpec{"anchor", {0, 0, 0}, {}, m, true}, ParticleSpec{"m", {0, 0, -1.001}, {}, m, false}};
    spec.springs = {SpringSpec{0, 1, k, 0, 1.0, {}}};
    return spec;
}
SceneSpec cube_scene(double k, double m) {
    CubeParams p;
    p.k = k;
    p.mass = m;
    return make_cube(p);
}
SceneSpec top_scene(double k, double m) {
    TopParams p;
    p.k = k;
    p.mass = m;
    return make_top(p);
}

// One fixed-step run of `steps` steps at dt, checked every 50 steps. Every step is exactly dt
// (no step shortened to land on a sample time: a changed h would refresh Verlet's cached force
// and so change the very map whose stability is measured).
struct RunCheck {
    bool stable = true;       // finite, and E + W never above E0 + margin
    double max_strain = 0;    // max |L - L0| / L0 over the checks [-]
    double motion_scale = 0;  // max of kinetic + spring + |gravity - gravity0| over the checks [J]
};
RunCheck run_check(const Model& model, const State& s0, const std::string& name, double dt, int steps, double margin) {
    RunCheck r;
    auto integ = make_integrator(name);
    Workspace ws;
    State s = s0;
    const Diagnostics d0 = compute_diagnostics(model, s);
    for (int i = 1; i <= steps; ++i) {
        advance(model, s, ws, *integ, dt);
        if (i % 50 != 0) continue;
        bool finite = std::isfinite(s.dissipated);
        for (std::size_t k = 0; k < s.x.size() && finite; ++k) finite = std::isfinite(s.x[k]) && std::isfinite(s.v[k]);
        const Diagnostics d = finite ? compute_diagnostics(model, s) : Diagnostics{};
        if (!finite || !(d.total <= d0.total + margin)) {
            r.stable = false;
            return r;
        }
        r.max_strain = std::max(r.max_strain, d.max_strain);
        r.motion_scale = std::max(r.motion_scale, d.kinetic + d.spring + std::fabs(d.gravity - d0.gravity));
    }
    return r;
}

// Largest stable dt by bisection between 0.5 and 1.5 of the prediction (8 halvings: 0.4 %).
// Each run is 2000 steps (so that every run sees the same number of periods of the fastest
// mode): an unstable mode grows by >= 1.07 per step at 1 % above the threshold, from round-off
// to the margin well inside 2000 steps.
// Margin: 100 x the energy scale, the larger of the initial one (sum of the magnitudes of the
// energies) and the one the motion itself reaches in a reference run at half the prediction.
// The second matters where the state is far from its static equilibrium (the spring with
// k = 1e2, m = 1e3 sags 98 m: its motion has ~200 times the initial energy scale, and symplectic
// Euler's bounded energy oscillation, ~ 1 / (1 - (h omega / 2)^2) times that, would otherwise
// cross a margin tied to t0 from h omega = 1.4 on). Unbounded growth passes either within a few
// e-foldings.
struct Threshold {
    double dt = 0;          // measured threshold [s] (0: unstable at half the prediction)
    double max_strain = 0;  // of the reference run at half the prediction [-]
};
Threshold measured_threshold(const Model& model, const State& s0, const std::string& name, double predicted) {
    const int steps = 2000;
    double lo = 0.5 * predicted, hi = 1.5 * predicted;
    const RunCheck ref = run_check(model, s0, name, lo, steps, INFINITY);
    Threshold t;
    t.max_strain = ref.max_strain;
    if (!ref.stable) return t;
    const double margin = 100 * std::max(study_detail::energy_margin(model, s0, 1.0), ref.motion_scale);
    auto stable = [&](double dt) { return run_check(model, s0, name, dt, steps, margin).stable; };
    if (stable(hi)) {
        t.dt = INFINITY;
        return t;
    }
    for (int it = 0; it < 8; ++it) {
        const double mid = 0.5 * (lo + hi);
        (stable(mid) ? lo : hi) = mid;
    }
    t.dt = 0.5 * (lo + hi);
    return t;
}
}  // namespace

namespace {
using Maker = SceneSpec (*)(double, double);

// A grid point is no longer a body when its springs stretch by more than 10 % (in the reference
// run at half the predicted step): the top with k = 1e2, M = 1e3 cannot carry its own weight
// (sag ~ M g / k ~ 100 m on a 1 m body) and collapses, and so does the cube with the same k, M; the stiffness matrix the advisor
// linearises at t0 no longer describes it, so the advisor's t0 prediction does not apply. Only
// multi-spring bodies are judged so: a single spring stays a linear spring along its axis at any
// stretch (its axial omega = sqrt(k/m) is exact), so it is always compared.
constexpr double body_strain_limit = 0.10;

struct GridResult {
    int compared = 0, excluded = 0;
    std::vector<std::string> excluded_points;
};

GridResult check_grid() {
    GridResult res;
    const double ks[] = {1e2, 1e5, 1e9}, ms[] = {1e-4, 1.0, 1e3};
    const std::pair<const char*, Maker> scenes[] = {{"spring", spring_scene}, {"cube", cube_scene}, {"top", top_scene}};
    for (const auto& [scene, make] : scenes) {
        for (double k : ks) {
            for (double m : ms) {
                // The corners and the centre of the grid.
                if ((k == 1e5) != (m == 1.0)) continue;
                auto c = hooke::test::compiled(make(k, m));
                const StabilityReport adv = advise(c.model, c.state);
                for (const char* name : {"symplectic_euler", "verlet", "rk4"}) {
                    const auto* lim = adv.find(name);
                    REQUIRE(lim != nullptr);
                    const Threshold measured = measured_threshold(c.model, c.state, name, lim->stable_dt);
                    const std::string where = std::string(scene) + " " + name;
                    CAPTURE(where);
                    CAPTURE(k);
                    CAPTURE(m);
                    CAPTURE(adv.zeta);
                    CAPTURE(lim->stable_dt);
                    CAPTURE(measured.dt);
                    CAPTURE(measured.max_strain);
                    const bool body = c.model.n_springs() > 1;
                    const bool excluded = body && measured.max_strain > body_strain_limit;
                    if (std::getenv("HOOKE_STABILITY_TABLE"))
                        std::printf("%-8s %-17s k %-6.0e m %-6.0e zeta %-9.3g predicted %-11.4e measured %-11.4e ratio %.4f strain %.3g%s\n",
                                    scene, name, k, m, adv.zeta, lim->stable_dt, measured.dt, measured.dt / lim->stable_dt,
                                    measured.max_strain, excluded ? "  (excluded: not a body)" : "");
                    if (excluded) {
                        ++res.excluded;
                        res.excluded_points.push_back(where + " k " + std::to_string(int(k)) + " m " + std::to_string(m));
                        continue;
                    }
                    ++res.compared;
                    CHECK(std::fabs(measured.dt / lim->stable_dt - 1) < 0.10);
                }
            }
        }
    }
    return res;
}
}  // namespace

TEST_CASE("advisor's stable dt within 10 % of the measured threshold over k = 1e2..1e9, m = 1e-4..1e3") {
    const GridResult r = check_grid();
    // Excluded for the stated reason only (max strain > 10 % of a multi-spring body), and only
    // where expected: the cube and the top with k = 1e2, M = 1e3 (static sag M g / k ~ 100 m, a
    // hundred times their size; measured strains 13 to 72), each with all three integrators.
    CHECK(r.compared + r.excluded == 45);
    REQUIRE(r.excluded == 6);
    for (const auto& p : r.excluded_points) {
        CAPTURE(p);
        CHECK((p.starts_with("top ") || p.starts_with("cube ")));
        CHECK(p.find(" k 100 m 1000.") != std::string::npos);
    }
}

TEST_CASE("explicit Euler: reported unstable on undamped springs, and its energy grows at every dt") {
    for (double k : {1e2, 1e6, 1e9}) {
        auto c = hooke::test::compiled(spring_scene(k, 1.0));
        const StabilityReport adv = advise(c.model, c.state);
        CHECK(adv.find("explicit_euler")->stable_dt == 0);
        const double omega = adv.omega_max;
        for (double hw : {1e-3, 1e-2, 0.1, 1.0}) {
            auto integ = make_integrator("explicit_euler");
            Workspace ws;
            State s = c.state;
            const double e0 = mechanical_energy(c.model, s);
            const double period = 2 * std::numbers::pi / omega;
            while (s.t < 3 * period) advance(c.model, s, ws, *integ, hw / omega);
            CAPTURE(k);
            CAPTURE(hw);
            CHECK(mechanical_energy(c.model, s) > e0);
        }
    }
}

namespace {
void check_implicit_bounded(const char* scene, Maker make) {
    for (const char* name : {"implicit_euler", "implicit_midpoint"}) {
        const std::string where = std::string(scene) + " " + name;
        CAPTURE(where);
        auto c = hooke::test::compiled(make(1e9, 1.0));
        auto integ = make_integrator(name);
        Workspace ws;
        State s = c.state;
        const double e0 = mechanical_energy(c.model, s) + s.dissipated;
        const double scale = study_detail::energy_margin(c.model, s) / 10;
        double worst = -INFINITY;
        bool finite = true;
        for (int i = 0; i < 10; ++i) {
            advance(c.model, s, ws, *integ, 0.1);
            for (double x : s.x) finite = finite && std::isfinite(x);
            worst = std::max(worst, mechanical_energy(c.model, s) + s.dissipated - e0);
        }
        CHECK(finite);
        // Energy never above E0 (no work is injected), up to round-off of k (L - L0)^2 at k = 1e9.
        CHECK(worst <= 1e-6 * scale);
    }
}
}  // namespace

TEST_CASE("implicit Euler and implicit midpoint stay bounded at dt = 0.1 with k = 1e9: spring") {
    check_implicit_bounded("spring", spring_scene);
}

// Rotating bodies at dt = 0.1: the cube turns by ~0.3 rad per step, the top by 10 rad. Without
// the energy guard of the implicit methods (integrators/newton.hpp) Baraff-Witkin's single
// linearisation stretched the k = 1e9 springs by O((h omega)^2) (cube +3e4 J, top +2.5e11 J)
// and the midpoint rule landed on an energy-raising root (cube +6e5 J) or did not converge (top).
TEST_CASE("implicit Euler and implicit midpoint stay bounded at dt = 0.1 with k = 1e9: rotating cube and top") {
    check_implicit_bounded("cube", cube_scene);
    check_implicit_bounded("top", top_scene);
}

TEST_CASE("the monitor catches every explicit blow-up of the grid and no NaN reaches the caller") {
    for (double k : {1e2, 1e5, 1e9}) {
        for (double m : {1e-4, 1e3}) {
            for (const char* name : {"symplectic_euler", "verlet", "rk4"}) {
                Simulation sim(top_scene(k, m));
                // The springs' own limit at t0 (no spin, no pilot): 1.5 times it is unstable from the start.
                const StabilityReport adv = advise(sim.model(), sim.state());
                const double stable = adv.find(name)->h_omega / adv.omega_max;
                sim.set_integrator(name);
                sim.set_dt(1.5 * stable);
                const double t_end = 3000 * 1.5 * stable;  // 3000 steps
                sim.run_until(t_end);
                const std::string who = name;
                CAPTURE(k);
                CAPTURE(m);
                CAPTURE(who);
                REQUIRE(sim.status() == RunStatus::unstable);
                CHECK(sim.blowup()->message.find("unstable at t = ") != std::string::npos);
                bool finite = true;
                for (double x : sim.state().x) finite = finite && std::isfinite(x);
                for (double v : sim.state().v) finite = finite && std::isfinite(v);
                CHECK(finite);
                const Diagnostics d = sim.diagnostics();
                CHECK(std::isfinite(d.total));
            }
        }
    }
}

TEST_CASE("rk45 on a stiff spring: a bounded number of steps, or a clear underflow error; never a hang") {
    auto c = hooke::test::compiled(spring_scene(1e9, 1.0));
    const double omega = advise(c.model, c.state).omega_max;
    SUBCASE("finishes: steps bounded by the stability limit on the imaginary axis") {
        IntegratorSpec is;
        is.options = {{"rtol", 1e-3}, {"atol", 1e-3}};
        auto integ = make_integrator("rk45", is);
        Workspace ws;
        State s = c.state;
        std::uint64_t steps = 0, rejected = 0;
        while (s.t < 0.05) {
            const StepStats st = advance(c.model, s, ws, *integ, 0.05 - s.t);
            steps += std::uint64_t(st.accepted);
            rejected += std::uint64_t(st.rejected);
        }
        // No step longer than ~3.3/omega survives on an oscillation: at least omega T / 3.3 steps,
        // and the controller settles below 4 omega T (with fewer rejections than steps).
        CHECK(double(steps) >= omega * 0.05 / 3.4);
        CHECK(double(steps) <= 4 * omega * 0.05);
        CHECK(rejected < steps);
    }
    SUBCASE("a minimum step above what the problem needs: step size underflow at t = ...") {
        IntegratorSpec is;
        is.options = {{"rtol", 1e-10}, {"atol", 1e-10}, {"min_step", 10.0 / omega}};
        auto integ = make_integrator("rk45", is);
        Workspace ws;
        State s = c.state;
        CHECK_THROWS_WITH(
            [&] {
                while (s.t < 0.05) advance(c.model, s, ws, *integ, 0.05 - s.t);
            }(),
            doctest::Contains("step size underflow at t = "));
    }
}

TEST_CASE("a particle fired at the floor at 100 m/s never ends below the barrier, every integrator") {
    SceneSpec spec;
    spec.gravity = {0, 0, -9.81};
    spec.particles = {ParticleSpec{"ball", {0, 0, 0.5}, {3, 0, -100}, 1.0, false}};
    PlaneSpec floor;
    floor.reach = 0.05;
    floor.strength = 1e-3;
    floor.friction = 0.3;
    floor.damping = 1.0;
    spec.planes = {floor};
    auto c = hooke::test::compiled(spec);
    for (const auto& name : integrator_names()) {
        CAPTURE(name);
        IntegratorSpec is;
        if (name == "dop853") is.options = {{"rtol", 1e-8}, {"atol", 1e-8}};
        auto integ = make_integrator(name, is);
        Workspace ws;
        State s = c.state;
        double lowest = INFINITY;
        while (s.t < 0.05) {
            advance(c.model, s, ws, *integ, 1e-3);
            lowest = std::min(lowest, s.x[2]);
        }
        CHECK(lowest >= floor.reach / 10 - 1e-12);
        CHECK(std::isfinite(s.v[2]));
    }
}

TEST_CASE("dop853: its limit comes from its 12-stage polynomial (h omega about 6), as fixed steps of the real integrator show") {
    // The stability polynomial of DOP853's published tableau, evaluated on the imaginary axis, stays
    // within the unit circle up to h omega = 5.9604 (computed separately from the same coefficients);
    // the Taylor series of e^w cut at order 8 would give 3.3952, the real axis 6.39.
    const double limit = stability_limit("dop853", 0.0);
    CHECK(limit == doctest::Approx(5.9604).epsilon(2e-3));
    // The real integrator at a fixed step (h0 = max_step = h, tolerances that accept every step) on a
    // stiff hanging spring: the vibration about the equilibrium stays bounded 3 % below the limit
    // and grows 3 % above it.
    const double k = 1e9, m = 1.0, g = 9.81;
    auto c = hooke::test::compiled(spring_scene(k, m));
    const double omega = std::sqrt(k / m);
    const double z_eq = -(1.0 + m * g / k);  // the free particle comes first in the state (pinned last)
    auto amplitude_after = [&](double h_omega, int steps) {
        IntegratorSpec is;
        const double h = h_omega / omega;
        is.options = {{"rtol", 1e30}, {"atol", 1e30}, {"h0", h}, {"max_step", h}};
        auto integ = make_integrator("dop853", is);
        Workspace ws;
        State s = c.state;
        double a = 0;
        for (int i = 0; i < steps; ++i) {
            advance(c.model, s, ws, *integ, h);
            if (i >= steps - 50) a = std::max(a, std::fabs(s.x[2] - z_eq));
        }
        return a;
    };
    const double a0 = std::fabs(c.state.x[2] - z_eq);
    CAPTURE(a0);
    const double below = amplitude_after(0.97 * limit, 3000), above = amplitude_after(1.03 * limit, 3000);
    CAPTURE(below);
    CAPTURE(above);
    CHECK(below <= 1.01 * a0);
    CHECK(above >= 10 * a0);
}
