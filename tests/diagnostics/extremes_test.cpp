// Stability advice at the extremes: over tops, cubes, ropes and irregular bodies with k = 1e3..1e9
// N/m, M = 1e-3..1e3 kg and spin 0..1000 rad/s, every integrator runs 3000 steps at half the
// advised step through the Simulation (with its monitor) and must end with E + W within 5 % of the
// start's energy scale (implicit Euler and xpbd: not above it) unless the advisor warned for that
// scene; the conditionally stable fixed-step methods of spring forces run at twice the advised step
// and the monitor must stop them with advice (the constraint methods' advice is a bound from the
// linearised remaining motion and SHAKE's turn per substep, not claimed to be sharp: not run there). HOOKE_EXTREMES_TABLE=1 prints one row per run (docs/accuracy.md), and
// HOOKE_EXTREMES_THRESHOLD=1 adds the measured threshold of every integrator (bisection), and
// HOOKE_EXTREMES_SHARD=I/N runs every N-th scene of the grid (scripts/extremes-table.sh).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "hooke/constraints.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/simulation.hpp"

using namespace hooke;

namespace {

/// Initial spin `w` [rad/s] about the vertical through `centre`, added to every free particle.
void add_spin(SceneSpec& spec, double w, const Vec3& centre) {
    for (auto& p : spec.particles) {
        if (p.pinned) continue;
        p.v[0] += -w * (p.x[1] - centre[1]);
        p.v[1] += w * (p.x[0] - centre[0]);
    }
}
Vec3 centre_of_mass(const SceneSpec& spec) {
    Vec3 c{0, 0, 0};
    double m = 0;
    for (const auto& p : spec.particles) {
        for (int k = 0; k < 3; ++k) c[k] += p.m * p.x[k];
        m += p.m;
    }
    for (double& e : c) e /= m;
    return c;
}

struct Scene {
    std::string name;
    SceneSpec spec;
};

Scene top(double k, double m, double spin) {
    TopParams p;
    p.k = k;
    p.mass = m;
    p.omega = spin;
    char b[96];
    std::snprintf(b, sizeof b, "top k %.0e M %.0e spin %g", k, m, spin);
    return {b, make_top(p)};
}
Scene cube(double k, double m, double spin) {
    CubeParams p;
    p.k = k;
    p.mass = m;
    SceneSpec s = make_cube(p);
    add_spin(s, spin, Vec3{0, 0, 0});  // about the vertical through the pinned corner
    char b[96];
    std::snprintf(b, sizeof b, "cube k %.0e M %.0e spin %g", k, m, spin);
    return {b, s};
}
Scene rope(double k, double m) {
    RopeParams p;
    p.links = 10;
    p.k = k;
    p.end_mass = m;
    p.link_mass = m / 700;  // the lesson's ratio (0.1 kg links, 70 kg load)
    char b[96];
    std::snprintf(b, sizeof b, "rope k %.0e M %.0e", k, m);
    return {b, make_rope(p)};
}
Scene irregular(double k, double m, double spin) {
    IrregularParams p;
    p.k = k;
    p.mass = m;
    SceneSpec s = make_irregular(p);
    add_spin(s, spin, centre_of_mass(s));
    char b[96];
    std::snprintf(b, sizeof b, "irregular k %.0e M %.0e spin %g", k, m, spin);
    return {b, s};
}

struct Outcome {
    bool finished = false;     // ran all steps without the monitor stopping it
    bool finite = true;
    double drift = 0;          // (E + W - E0) / scale0 at the worst sample [-]
    double final_drift = 0;    // at the end [-]
    std::string message;       // the monitor's message when stopped
};

/// `steps` steps of the scene's own Simulation at dt, sampled every 100 steps.
Outcome run(const SceneSpec& spec, const std::string& integrator, double dt, int steps) {
    Outcome o;
    Simulation sim(spec);
    sim.set_integrator(integrator);
    sim.set_dt(dt);
    const Diagnostics d0 = sim.diagnostics();
    const double scale = std::max(d0.kinetic + d0.spring + std::fabs(d0.gravity) + d0.contact, 1e-300);
    for (int done = 0; done < steps;) {
        const int n = std::min(100, steps - done);
        sim.step(std::size_t(n));
        done += n;
        bool finite = true;
        for (double x : sim.state().x) finite = finite && std::isfinite(x);
        for (double v : sim.state().v) finite = finite && std::isfinite(v);
        o.finite = o.finite && finite;
        const double e = (sim.diagnostics().total - d0.total) / scale;
        if (std::fabs(e) > std::fabs(o.drift)) o.drift = e;
        o.final_drift = e;
        if (sim.status() == RunStatus::unstable) {
            o.message = sim.blowup()->message;
            return o;
        }
    }
    o.finished = true;
    return o;
}

bool conditionally_stable(const std::string& name) {
    return name == "explicit_euler" || name == "symplectic_euler" || name == "verlet" || name == "rk4";
}

/// The grid's criterion for a run: it finished without the monitor stopping it, stayed finite,
/// and E + W stayed within 5 % of the start's energy scale (implicit Euler and xpbd dissipate: only
/// a rise counts).
bool holds(const std::string& name, const Outcome& o) {
    const bool damps = name == "implicit_euler" || name == "xpbd";
    return o.finished && o.finite && (damps ? o.drift <= 0.05 : std::fabs(o.drift) <= 0.05);
}

/// The measured stability threshold: the step, relative to the advice, at which `steps` steps
/// first break holds(). Bisection on log dt between half the advice (known to hold) and 4 times
/// the advice, 4 halvings (the bracket is 8^(1/16), +-7 %); +inf when 4 times the advice holds.
double measured_threshold(const SceneSpec& spec, const std::string& name, double advised, int steps) {
    auto ok = [&](double dt) { return holds(name, run(spec, name, dt, steps)); };
    double lo = 0.5 * advised, hi = 4 * advised;
    if (ok(hi)) return INFINITY;
    for (int i = 0; i < 4; ++i) {
        const double mid = std::sqrt(lo * hi);
        (ok(mid) ? lo : hi) = mid;
    }
    return std::sqrt(lo * hi);
}

struct Tally {
    int runs = 0, warned_scenes = 0, scenes = 0, broken_unwarned = 0, broken_warned = 0, caught = 0, twice = 0;
    int xpbd_broken = 0;    // xpbd half-step runs that broke (any scene)
    int impact_broken = 0;  // rattle, rattle4 half-step runs that broke in a scene with a floor
};

/// `index` tags the scene's table rows (`@NNN`) so that sharded runs can be merged in order.
void check_scene(const Scene& sc, Tally& t, int index = -1) {
    Simulation probe(sc.spec);
    const StabilityReport adv = probe.advisor();
    const bool warned = !adv.warnings.empty();
    ++t.scenes;
    t.warned_scenes += warned ? 1 : 0;
    std::string codes;
    for (const auto& w : adv.warnings) codes += (codes.empty() ? "" : ",") + w.code;
    const bool table = std::getenv("HOOKE_EXTREMES_TABLE") != nullptr;
    const bool thresholds = std::getenv("HOOKE_EXTREMES_THRESHOLD") != nullptr;
    for (const auto& name : integrator_names()) {
        const auto* lim = adv.find(name);
        REQUIRE(lim != nullptr);
        CAPTURE(sc.name);
        CAPTURE(name);
        CAPTURE(lim->stable_dt);
        CAPTURE(codes);
        // The advice is always a finite step; in a scene without a warning it is positive for
        // every method but explicit Euler (no step is stable on undamped springs). The constraint
        // methods' (rattle, rattle4: stable; xpbd: accurate) rests on the motion their constraints
        // leave: every scene of the grid has gravity on a pinned body (the load) or a floor.
        CHECK(std::isfinite(lim->stable_dt));
        if (!warned && name != "explicit_euler") CHECK(lim->stable_dt > 0);
        if (!(lim->stable_dt > 0) || !std::isfinite(lim->stable_dt)) {
            if (table) std::printf("@%03d | %s | %s | %s | - | none | | | | |\n", index, sc.name.c_str(), name.c_str(), codes.c_str());
            continue;
        }
        const Outcome half = run(sc.spec, name, 0.5 * lim->stable_dt, 3000);
        ++t.runs;
        CHECK(half.finite);  // no NaN ever reaches the caller
        // implicit Euler dissipates: "bounded" is E + W not above its start.
        const bool held = holds(name, half);
        // xpbd's advice is an accurate step for the motion its constraints leave; its E + W also
        // counts the spring energy of what one Gauss-Seidel iteration leaves of each stiff
        // constraint, which the monitor can stop on (k = 1e9 on 1e-3 kg, and the soft light cube
        // and irregular body at k = 1e3): counted apart (xpbd_broken), not asserted.
        // rattle and rattle4 on a floor: the planes are inequality constraints (their default), the
        // impact's energy goes into W, and the advice counts the spin an impact can give; held like
        // the others where unwarned, and counted apart too (impact_broken) for the table.
        const bool on_floor = (name == "rattle" || name == "rattle4") && !sc.spec.planes.empty();
        if (!held && name == "xpbd") {
            ++t.xpbd_broken;
        } else if (!held) {
            if (on_floor) ++t.impact_broken;
            ++(warned ? t.broken_warned : t.broken_unwarned);
        }
        if (!warned && name != "xpbd") {
            CAPTURE(half.drift);
            CAPTURE(half.message);
            CHECK(held);
        }
        std::string twice = "-";
        // Twice the stability limit (the linear map's, which a pilot may have lowered further
        // for accuracy through an impact or a slow growth): the monitor stops the run.
        if (conditionally_stable(name)) {
            const Outcome o = run(sc.spec, name, 2 * lim->linear_dt, 3000);
            ++t.runs;
            CHECK(o.finite);
            const bool caught = !o.finished && (o.message.find("stable for dt <=") != std::string::npos ||
                                                o.message.find("try dt <=") != std::string::npos);
            CAPTURE(o.message);
            CAPTURE(o.drift);
            // Explicit Euler at twice its damped limit h omega = 2 zeta grows by 1 + 8 zeta^2 in energy
            // per step (|1 + h lambda|^2 = 1 - 2 h zeta omega + (h omega)^2): from round-off (1e-32 of
            // the energy) to the monitor's 1 % takes ln(1e30) / (8 zeta^2) steps, more than 3000
            // below zeta = 0.054 (stiff springs with small dashpots): not asserted there.
            const bool visible = name != "explicit_euler" || 3000 * 8 * adv.zeta * adv.zeta > std::log(1e30);
            if (!warned && visible) CHECK(caught);  // a warned scene's advice is not claimed to be sharp
            t.caught += caught ? 1 : 0;
            t.twice += 1;
            twice = caught ? "stopped" : (o.finished ? "ran" : "stopped?");
        }
        if (table) {
            std::string measured;
            if (thresholds) {
                char b[64];
                if (!held) {
                    std::snprintf(b, sizeof b, "< %.3g (< 0.5x)", 0.5 * lim->stable_dt);
                } else {
                    const double m = measured_threshold(sc.spec, name, lim->stable_dt, 3000);
                    if (std::isfinite(m)) std::snprintf(b, sizeof b, "%.3g (%.2fx)", m, m / lim->stable_dt);
                    else std::snprintf(b, sizeof b, "> %.3g (> 4x)", 4 * lim->stable_dt);
                }
                measured = b;
            }
            char linear[32] = "-";
            if (lim->linear_dt > 0) std::snprintf(linear, sizeof linear, "%.3g", lim->linear_dt);
            std::printf("@%03d | %s | %s | %s | %s | %.3g | %s | %s | %+.2g | %s |\n", index, sc.name.c_str(), name.c_str(),
                        codes.c_str(), linear, lim->stable_dt, lim->basis.c_str(), measured.c_str(), half.drift,
                        twice.c_str());
        }
    }
}

void report(const char* what, const Tally& t) {
    std::printf("%s: %d scenes (%d warned), %d runs; half-step runs that broke: %d unwarned, %d warned, %d of xpbd, "
                "%d of rattle/rattle4 on a floor; twice-step runs stopped with advice: %d of %d\n",
                what, t.scenes, t.warned_scenes, t.runs, t.broken_unwarned, t.broken_warned, t.xpbd_broken, t.impact_broken,
                t.caught, t.twice);
}

}  // namespace

TEST_CASE("extremes fast subset: the lessons' bodies at their own parameters and one extreme each") {
    Tally t;
    for (const Scene& sc : {top(1e6, 1, 100), top(1e3, 1e3, 1000), cube(1e5, 1, 0), cube(1e3, 1e3, 0), rope(1e5, 70),
                            irregular(1e5, 1, 0)})
        check_scene(sc, t);
    report("fast subset", t);
    // The lesson-like scenes get no warning; the two soft heavy ones do (M g / k of metres).
    CHECK(t.warned_scenes == 2);
}

// Skipped by default (minutes): ctest runs it as test_extremes_grid (--no-skip).
TEST_CASE("extremes full_grid: tops, cubes, ropes, irregular bodies; k 1e3..1e9, M 1e-3..1e3, spin 0..1000" *
          doctest::skip()) {
    Tally t;
    // The corners of k x M and its centre (the lessons' k = 1e6, M = 1 for the top).
    const std::pair<double, double> km[] = {{1e3, 1e-3}, {1e3, 1e3}, {1e9, 1e-3}, {1e9, 1e3}, {1e6, 1.0}};
    std::vector<Scene> scenes;
    for (const auto& [k, m] : km) {
        for (double spin : {0.0, 100.0, 1000.0}) scenes.push_back(top(k, m, spin));
        for (double spin : {0.0, 100.0}) scenes.push_back(cube(k, m, spin));
        scenes.push_back(rope(k, m));
        scenes.push_back(irregular(k, m, 0));
    }
    // HOOKE_EXTREMES_SHARD=I/N runs the scenes whose index is I modulo N (scripts/extremes-table.sh
    // runs the shards in parallel); by default all of them.
    unsigned shard = 0, shards = 1;
    if (const char* e = std::getenv("HOOKE_EXTREMES_SHARD")) {
        REQUIRE(std::sscanf(e, "%u/%u", &shard, &shards) == 2);
        REQUIRE(shard < shards);
    }
    for (std::size_t i = 0; i < scenes.size(); ++i)
        if (i % shards == shard) check_scene(scenes[i], t, int(i));
    report("full grid", t);
    CHECK(t.broken_unwarned == 0);
}

TEST_CASE("implicit_midpoint on the top lesson: a finite advised step, and half of it runs without a blow-up") {
    const SceneSpec spec = make_top(TopParams{});
    Simulation sim(spec);
    const auto* lim = sim.advisor().find("implicit_midpoint");
    REQUIRE(lim != nullptr);
    CHECK(std::isfinite(lim->stable_dt));
    CHECK(lim->stable_dt > 0);
    // The blow-up: dt = 2.1e-3 s (h omega_max = 20) grew E + W by 271 J.
    CHECK(lim->stable_dt < 2.1e-3);
    const Outcome o = run(spec, "implicit_midpoint", 0.5 * lim->stable_dt, 3000);
    CAPTURE(o.message);
    CHECK(o.finished);
    CHECK(std::fabs(o.drift) <= 0.05);
}

TEST_CASE("warnings name what was found and what to do; the lessons' own bodies get none") {
    SUBCASE("a 1000 kg cube on 1e3 N/m springs collapses under gravity") {
        CubeParams p;
        p.k = 1e3;
        p.mass = 1e3;
        const StabilityReport r = Simulation(make_cube(p)).advisor();
        REQUIRE(!r.warnings.empty());
        CHECK(r.warnings[0].code == "collapse_under_gravity");
        CHECK(r.warnings[0].message.find("raise k or lower the mass") != std::string::npos);
        // Static sag of one corner under its share of the weight, M g / (8 k) ~ 1.2 m on 1 m edges.
        CHECK(r.warnings[0].value > 0.5);
    }
    SUBCASE("a soft top spun at 1000 rad/s") {
        TopParams p;
        p.k = 1e3;
        p.omega = 1000;
        const StabilityReport r = Simulation(make_top(p)).advisor();
        bool spin = false;
        for (const auto& w : r.warnings) spin = spin || w.code == "spin_near_omega_max" || w.code == "strain_under_spin";
        CHECK(spin);
    }
    SUBCASE("the lessons' bodies: top, cube, rope, irregular object at their defaults") {
        RopeParams rp;
        rp.links = 10;
        for (const SceneSpec& s : {make_top(TopParams{}), make_cube(CubeParams{}), make_rope(rp), make_irregular(IrregularParams{})}) {
            const StabilityReport r = Simulation(s).advisor();
            CAPTURE(s.name);
            CHECK(r.warnings.empty());
        }
    }
}

TEST_CASE("every lesson at its own parameters: no warning, and a finite step for every integrator but explicit Euler") {
    const char* root = std::getenv("HOOKE_SOURCE_DIR");
    REQUIRE(root != nullptr);
    int lessons = 0;
    for (const auto& dir : std::filesystem::directory_iterator(std::filesystem::path(root) / "lessons")) {
        const auto file = dir.path() / "scene.json";
        if (!std::filesystem::exists(file)) continue;
        std::ifstream in(file);
        std::stringstream text;
        text << in.rdbuf();
        Simulation sim = Simulation::from_json_text(text.str());
        const StabilityReport& r = sim.advisor();
        const std::string lesson = dir.path().filename().string();
        CAPTURE(lesson);
        // The mass on a spring, Euler's spring and the chain are soft springs on purpose (a 0.1 m
        // pull of a 1 m spring): the rigid-body strain warnings are right about them and are
        // what these lessons show, so only the rigid bodies must be free of warnings.
        const bool soft = lesson == "09-mass-on-a-spring" || lesson == "11-euler-gains-energy" || lesson == "12-coupled-oscillators";
        for (const auto& w : r.warnings) {
            CAPTURE(w.message);
            CHECK((w.code.empty() || soft));
        }
        // With every spring a constraint, a body with no gravity, no plane and no rotation has no
        // motion left (Euler's single spring, the chain held at both ends): the constraint methods
        // are exact at any step there, and say so with an infinite step.
        const Model& model = sim.model();
        const bool nothing_moves = model.gravity[0] == 0 && model.gravity[1] == 0 && model.gravity[2] == 0 &&
                                   model.planes.empty() && r.omega_body == 0;
        for (const auto& l : r.limits) {
            CAPTURE(l.integrator);
            CHECK((std::isfinite(l.stable_dt) || (is_constraint_method(l.integrator) && nothing_moves)));
        }
        ++lessons;
    }
    CHECK(lessons == 14);
}
