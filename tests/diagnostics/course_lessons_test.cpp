// The course lessons' closed forms (core/diagnostics/theory.cpp) against independent values, and
// their analyses (core/diagnostics/observables.cpp) on the generator presets against the closed
// forms, including the cases the lessons' own scenes do not run (sticking on the incline, other
// damping ratios, the chain's highest mode).
#include <numbers>
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "hooke/generators.hpp"
#include "hooke/observables.hpp"
#include "hooke/theory.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

double value(const LessonReport& r, const char* key) {
    const Observable* o = r.find(key);
    REQUIRE_MESSAGE(o, "no observable " << key);
    return o->value;
}
double rel_error(const LessonReport& r, const char* key) {
    const Observable* o = r.find(key);
    REQUIRE_MESSAGE(o, "no observable " << key);
    REQUIRE(std::isfinite(o->theory));
    return o->error();
}
}  // namespace

TEST_CASE("closed forms: damped oscillator") {
    // Undamped: the period is 2 pi / omega0; damping lengthens it by 1 / sqrt(1 - zeta^2).
    CHECK(theory::damped_period(10, 0) == doctest::Approx(2 * std::numbers::pi / 10).epsilon(1e-15));
    CHECK(theory::damped_period(10, 0.6) == doctest::Approx(2 * std::numbers::pi / 8).epsilon(1e-14));
    // The release from rest: x(0) = 1 and, by a centred difference, x'(0) = 0 for every regime.
    for (double zeta : {0.0, 0.3, 1.0, 2.0}) {
        CAPTURE(zeta);
        CHECK(theory::damped_release(10, zeta, 0) == doctest::Approx(1).epsilon(1e-15));
        const double h = 1e-6;
        CHECK(std::fabs(theory::damped_release(10, zeta, h) - theory::damped_release(10, zeta, -h)) / (2 * h) < 1e-6);
        // and m x'' + c x' + k x = 0 (m = 1, k = 100) by second differences
        const double t = 0.137, e = 1e-4;
        const double x0 = theory::damped_release(10, zeta, t), xp = theory::damped_release(10, zeta, t + e),
                     xm = theory::damped_release(10, zeta, t - e);
        const double acc = (xp - 2 * x0 + xm) / (e * e), vel = (xp - xm) / (2 * e);
        CHECK(std::fabs(acc + 2 * zeta * 10 * vel + 100 * x0) < 1e-4);
    }
    // Critical: the continuous limit of the two neighbouring regimes.
    CHECK(theory::damped_release(10, 1 + 1e-7, 0.3) == doctest::Approx(theory::damped_release(10, 1, 0.3)).epsilon(1e-6));
    CHECK(theory::damped_release(10, 1 - 1e-7, 0.3) == doctest::Approx(theory::damped_release(10, 1, 0.3)).epsilon(1e-6));
    // Settling to 1 %: (1 + w t) exp(-w t) = 0.01 at w t = 6.6383520679...
    const double ts = theory::damped_settle_time(10, 1, 0.01);
    CHECK((1 + 10 * ts) * std::exp(-10 * ts) == doctest::Approx(0.01).epsilon(1e-12));
    CHECK(10 * ts == doctest::Approx(6.638352067993813).epsilon(1e-9));
    // More damping than critical returns more slowly.
    CHECK(theory::damped_settle_time(10, 2, 0.01) > ts);
    CHECK_THROWS_AS(theory::damped_settle_time(10, 0.5, 0.01), std::invalid_argument);
}

TEST_CASE("closed forms: pendulum, Euler, chain, free body, incline") {
    // K(1/2) = 1.854074677301372 (Abramowitz and Stegun, table 17.1): the 90 degree pendulum.
    CHECK(theory::simple_pendulum_period(1, 9.81, std::numbers::pi / 2) == doctest::Approx(4 * std::sqrt(1 / 9.81) * 1.854074677301372).epsilon(1e-14));
    // Small amplitude: T = 2 pi sqrt(L/g) (1 + theta0^2 / 16 + ...).
    const double th = 0.01;
    CHECK(theory::simple_pendulum_period(2, 9.81, th) ==
          doctest::Approx(2 * std::numbers::pi * std::sqrt(2 / 9.81) * (1 + th * th / 16 + 11 * std::pow(th, 4) / 3072)).epsilon(1e-13));
    CHECK(theory::explicit_euler_growth(1e-3, 10) == doctest::Approx(1e-4).epsilon(1e-12));
    CHECK(theory::verlet_max_deviation(1e-3, 10) == doctest::Approx(2.5e-5).epsilon(1e-12));
    CHECK(theory::symplectic_euler_max_deviation(1e-3, 10) == doctest::Approx(0.005 / 0.995).epsilon(1e-12));
    // One mass between two springs: sqrt(2 k / m); N masses: the highest mode stays below 2 sqrt(k/m).
    CHECK(theory::chain_mode_frequency(10, 0.1, 1, 1) == doctest::Approx(std::sqrt(2 * 10 / 0.1)).epsilon(1e-14));
    CHECK(theory::chain_mode_frequency(10, 0.1, 24, 24) < 2 * std::sqrt(10 / 0.1));
    // Moments 1, 2, 3: lambda = omega / sqrt 3; wobbles omega sqrt(2/6) and omega sqrt(2/2).
    CHECK(theory::spin_perturbation_rate(1, 2, 3, 6, 2) == doctest::Approx(6 / std::sqrt(3.0)).epsilon(1e-14));
    CHECK(theory::spin_perturbation_rate(1, 2, 3, 6, 1) == doctest::Approx(6 / std::sqrt(3.0)).epsilon(1e-14));
    CHECK(theory::spin_perturbation_rate(1, 2, 3, 6, 3) == doctest::Approx(6.0).epsilon(1e-14));
    CHECK_THROWS_AS(theory::spin_perturbation_rate(2, 1, 3, 6, 2), std::invalid_argument);
    // At tan(theta) = mu the slope force and the largest friction balance.
    CHECK(std::fabs(theory::incline_acceleration(9.81, std::atan(0.4), 0.4)) < 1e-15);
}

// ---- the analyses on the presets: measured from a run, against the closed forms ----

TEST_CASE("mass on a spring: period, damped period, decay rate and settling against theory") {
    // Exactly linear 1-D motion along each spring; RK4 at h omega0 = 0.02: the integration error
    // is ~(h omega0)^4 / 120 ~ 1e-9 of the period; peaks are refined by a parabola through three
    // samples, settling times are interpolated linearly between samples (~1e-6 relative).
    SpringParams p;
    p.k = 400;
    p.zeta = 0.3;
    p.dt = 1e-3;
    const LessonReport r = analyze_lesson(make_spring(p), "spring", 4);
    CHECK(r.status == "ok");
    CHECK(rel_error(r, "period_m0") < 1e-7);
    CHECK(rel_error(r, "damped_period_m1") < 1e-6);
    CHECK(rel_error(r, "decay_rate_m1") < 1e-5);
    CHECK(value(r, "decay_rate_m1") == doctest::Approx(0.3 * 20).epsilon(1e-5));  // zeta omega0
    CHECK(rel_error(r, "settle_m2") < 1e-5);
    CHECK(rel_error(r, "settle_m3") < 1e-5);
    CHECK(value(r, "overshoot_m2") < 1e-9);  // critical and overdamped never cross equilibrium
    CHECK(value(r, "overshoot_m3") < 1e-9);
    CHECK(value(r, "energy_drift") < 1e-7 * 4 * 0.5 * p.k * p.stretch * p.stretch);  // of the oscillators' energy
}

TEST_CASE("pendulums: period vs amplitude against the elliptic integral; the rod's stretch is the deviation") {
    // The rod (k) stretches by at most m g (3 - 2 cos theta0) / k at the bottom, shifting the period
    // by about that / (2 L): 1e-5 for k = 1e6. Softer rods deviate in proportion.
    PendulumParams p;
    const LessonReport stiff = analyze_lesson(make_pendulum(p), "pendulums", 6);
    p.k = 1e5;
    p.dt = 5e-4;
    const LessonReport soft = analyze_lesson(make_pendulum(p), "pendulums", 6);
    for (const char* key : {"period_10", "period_30", "period_55", "period_90"}) {
        CAPTURE(key);
        CHECK(rel_error(stiff, key) < 3e-5);
        CHECK(rel_error(soft, key) > 5 * rel_error(stiff, key));
        CHECK(rel_error(soft, key) < 3e-4);
    }
    // Large swings are slower: 90 degrees takes 18 % longer than the small-angle period.
    CHECK(value(stiff, "period_90") / value(stiff, "small_angle_period") == doctest::Approx(1.18034).epsilon(1e-4));
}

TEST_CASE("one spring: explicit Euler's energy factor 1 + (h omega)^2, symplectic Euler's and Verlet's bounds") {
    OscillatorParams p;
    p.dt = 2e-4;  // h omega = 2e-3
    const LessonReport r = analyze_lesson(make_oscillator(p), "euler_energy", 1);
    CHECK(r.status == "unstable");  // the monitor stops explicit Euler once E + W has grown by 1 %
    CHECK(rel_error(r, "growth_per_step") < 1e-8);  // exact up to round-off
    CHECK(value(r, "growth_per_step") == doctest::Approx(4e-6).epsilon(1e-8));
    // The bounds are reached where the orbit crosses x = +-omega^-1 v (symplectic Euler) and x = 0
    // (Verlet), within a step: relative error ~ (h omega)^2.
    CHECK(rel_error(r, "max_deviation_symplectic_euler") < 1e-5);
    CHECK(rel_error(r, "max_deviation_verlet") < 1e-4);
}

TEST_CASE("chain: the normal-mode frequencies of a run, and a pulse slower than a sqrt(k/m) by dispersion") {
    ChainParams p;
    p.n = 20;
    p.centre = 3;
    p.width = 2;
    p.pulse = 0.02;
    const LessonReport r = analyze_lesson(make_chain(p), "chain", 25);
    CHECK(r.status == "ok");
    for (const char* key : {"omega_1", "omega_2", "omega_3"}) {
        CAPTURE(key);
        CHECK(rel_error(r, key) < 1e-8);  // linear motion: the modal coordinates are pure sines
    }
    CHECK(value(r, "omega_1") == doctest::Approx(2 * std::sqrt(10 / 0.1) * std::sin(std::numbers::pi / 42)).epsilon(1e-8));
    // Pulse: the long-wave speed is an upper bound; the narrower the pulse the slower its peak.
    ChainParams wide = p;
    wide.n = 40;
    wide.centre = 8;
    wide.width = 5;
    const LessonReport rw = analyze_lesson(make_chain(wide), "chain", 3);
    const double c = 0.1 * std::sqrt(10 / 0.1);
    CHECK(value(r, "pulse_speed") < c);
    CHECK(value(rw, "pulse_speed") < c);
    CHECK(rel_error(rw, "pulse_speed") < rel_error(r, "pulse_speed"));
    CHECK(rel_error(rw, "pulse_speed") < 0.02);
    CHECK(rel_error(r, "pulse_speed") < 0.06);
}

TEST_CASE("tennis racket: the middle axis flips with growth rate lambda; the other two wobble at theory's frequencies") {
    // Growth fitted while the angle is small (< 0.05 rad: nonlinear terms ~ 2.5e-3); the wobbles
    // have amplitude 0.02 of the spin, so their frequency differs from the linear one by ~ 0.02^2.
    RacketParams p;
    const LessonReport r = analyze_lesson(make_racket(p), "racket", 8);
    CHECK(r.status == "ok");
    CHECK(rel_error(r, "growth_rate") < 2e-3);
    CHECK(rel_error(r, "wobble_1") < 2e-3);
    CHECK(rel_error(r, "wobble_3") < 2e-3);
    CHECK(value(r, "flips") >= 1);
    CHECK(value(r, "max_angle_2") > 80);
    CHECK(value(r, "max_angle_1") < 10);
    CHECK(value(r, "max_angle_3") < 10);
    // A larger perturbation flips sooner: it starts closer to the flip, growing at the same rate.
    p.perturbation = 1e-3;
    const LessonReport big = analyze_lesson(make_racket(p), "racket", 8);
    CHECK(value(big, "first_flip") < value(r, "first_flip"));
    CHECK(value(r, "first_flip") - value(big, "first_flip") == doctest::Approx(std::log(10.0) / r.find("growth_rate")->theory).epsilon(0.05));
}

TEST_CASE("incline: slides with g (sin theta - mu cos theta) above tan theta = mu; below it creeps at the friction cap's speed") {
    // Sliding: the penalty floor's normal force equals M g cos(theta) once the contact has settled
    // (fit over the second half of the run), so friction is exactly mu M g cos(theta).
    InclineParams p;
    const LessonReport slide = analyze_lesson(make_incline(p), "incline", 1.5);
    CHECK(rel_error(slide, "acceleration") < 1e-3);
    // Sticking (mu = 0.8 > tan 30 deg): no acceleration; the cap m |v_t| / (2h) of the four
    // contact corners (half the mass) balances gravity at v = 4 h g sin(theta).
    p.friction = 0.8;
    const LessonReport stick = analyze_lesson(make_incline(p), "incline", 1.5);
    CHECK(std::fabs(value(stick, "acceleration")) < 1e-3);
    CHECK(rel_error(stick, "creep_speed") < 1e-2);
    CHECK(value(stick, "creep_speed") == doctest::Approx(4 * 2e-4 * 9.81 * 0.5).epsilon(1e-2));
    // The creep is a model artifact: it halves with the step.
    p.dt = 1e-4;
    const LessonReport finer = analyze_lesson(make_incline(p), "incline", 1.5);
    CHECK(value(finer, "creep_speed") / value(stick, "creep_speed") == doctest::Approx(0.5).epsilon(2e-2));
}

TEST_CASE("the course presets through `generate`: parameters by name, bad values named in the error") {
    const SceneSpec s = generate("chain", {{"n", "5"}, {"k", "20"}});
    CHECK(s.particles.size() == 7);
    CHECK(s.springs.size() == 6);
    CHECK(s.springs[0].k == 20);
    CHECK(generate("racket", {}).particles.size() == 24);
    CHECK(generate("pendulum", {{"length", "2"}}).springs[3].rest == 2.0);
    auto message = [](const std::string& kind, std::vector<std::pair<std::string, std::string>> args) {
        try {
            generate(kind, args);
        } catch (const std::invalid_argument& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    CHECK(message("spring", {{"zeta", "1.5"}}).find("--zeta") != std::string::npos);
    CHECK(message("racket", {{"b", "2"}}).find("--a > --b > --c") != std::string::npos);
    CHECK(message("incline", {{"angle", "95"}}).find("--angle") != std::string::npos);
    CHECK(message("chain", {{"pulse", "0.2"}, {"width", "1"}}).find("--pulse") != std::string::npos);
    CHECK(message("chain", {{"n", "1"}}).find("--n") != std::string::npos);
    CHECK(message("oscillator", {{"k", "-1"}}).find("--k must be > 0") != std::string::npos);
    CHECK(message("pendulum", {{"amplitude", "3"}}).find("unknown parameter --amplitude") != std::string::npos);
    // Analyses refuse scenes they cannot measure, naming what is missing.
    CHECK_THROWS_WITH_AS(analyze_lesson(make_cube(CubeParams{}), "racket", 0.1), doctest::Contains("s1_0"), std::invalid_argument);
    CHECK_THROWS_WITH_AS(analyze_lesson(make_cube(CubeParams{}), "chain", 0.1), doctest::Contains("pinned walls"), std::invalid_argument);
    CHECK_THROWS_AS(analyze_lesson(make_cube(CubeParams{}), "incline", 0.1), std::invalid_argument);
}

TEST_CASE("lessons 09-14: every observable of lesson.json is within its tolerance of theory in expected.json") {
    // expected.json holds the values of a fresh run (test_golden checks them against one).
    namespace fs = std::filesystem;
    int checked = 0;
    for (const char* id : {"09-mass-on-a-spring", "10-pendulum", "11-euler-gains-energy", "12-coupled-oscillators",
                           "13-tennis-racket", "14-block-on-incline"}) {
        CAPTURE(id);
        const fs::path dir = fs::path(test::source_dir()) / "lessons" / id;
        const auto lesson = nlohmann::json::parse(test::read_text((dir / "lesson.json").string()));
        const auto golden = nlohmann::json::parse(test::read_text((dir / "expected.json").string()));
        CHECK(lesson.at("id") == id);
        CHECK(lesson.at("analysis") == golden.at("analysis"));
        for (const auto& o : lesson.at("observables")) {
            const std::string name = o.at("name").get<std::string>();
            CAPTURE(name);
            REQUIRE(golden.at("observables").contains(name));
            if (!o.contains("tolerance")) continue;
            const auto& g = golden.at("observables").at(name);
            const double v = g.at("value").get<double>(), t = g.at("theory").get<double>();
            CHECK(std::fabs(v - t) / std::fabs(t) < o.at("tolerance").get<double>());
            ++checked;
        }
    }
    CHECK(checked == 21);
}
