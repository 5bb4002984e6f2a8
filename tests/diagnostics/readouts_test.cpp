// Live readouts (hooke/readouts.hpp): the period of a mass on a spring against 2 pi sqrt(m/k), a
// pendulum-like coordinate chosen by particle and axis, and the top's nutation period and mean
// precession against lesson 02's theory (its tolerances, lessons/02-top/lesson.json).
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "hooke/readouts.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;

TEST_CASE("CrossingMeter: a sampled cosine's period, with and without the rate") {
    const double T = 0.7, w = 2 * std::numbers::pi / T, h = 0.01;
    CrossingMeter with, without;
    for (int i = 0; i <= 1000; ++i) {
        const double t = i * h;
        with.sample(t, 3 + 2 * std::cos(w * t), -2 * w * std::sin(w * t));
        without.sample(t, 3 + 2 * std::cos(w * t));
    }
    CHECK(with.cycles() >= 12);
    CHECK(std::fabs(with.period() - T) < 1e-7 * T);     // Hermite: (w h)^4 ~ 1e-4 per crossing, averaged
    CHECK(std::fabs(without.period() - T) < 1e-3 * T);  // linear: the chord's error, averaged
    CrossingMeter none;
    none.sample(0, 1);
    none.sample(1, 1);
    CHECK(std::isnan(none.period()));
}

TEST_CASE("readouts: a mass on a spring reads 2 pi sqrt(m/k) to 1e-4, horizontal and hanging under gravity") {
    const double k = 40, m = 0.25;
    const double T = 2 * std::numbers::pi * std::sqrt(m / k);
    {
        Simulation sim(test::spring_mass(k, m, 0.05, 1e-3));
        sim.enable_readouts(true);
        sim.run_until(10 * T);
        const ReadoutValues r = sim.readouts().values();
        CHECK(r.period_axis == 0);
        CHECK(r.period_cycles >= 8);
        CHECK(std::fabs(r.period - T) / T < 1e-4);
        CHECK(std::fabs(r.period - T) / T < 1e-6);  // RK4 at h w = 0.013: its phase error (h w)^4 / 120 is 2e-10
    }
    {   // hanging: anchor above, gravity along -z; the mass oscillates about the sagged equilibrium
        SceneSpec s;
        s.name = "hanging";
        s.gravity = {0, 0, -9.81};
        s.particles.push_back({"anchor", {0, 0, 0}, {0, 0, 0}, 1.0, true});
        s.particles.push_back({"mass", {0, 0, -1.0}, {0, 0, 0}, m, false});
        s.springs.push_back({0, 1, k, 0, 1.0, {}});
        s.integrator = {"rk4", 1e-3, {}, {}, {}};
        Simulation sim(std::move(s));
        sim.enable_readouts(true);
        sim.readouts().choose("mass", 2);
        sim.readouts().restart(sim.model());
        sim.run_until(10 * T);
        const ReadoutValues r = sim.readouts().values();
        CHECK(r.period_source == "mass");
        CHECK(r.period_axis == 2);
        CHECK(std::fabs(r.period - T) / T < 1e-4);
    }
}

TEST_CASE("readouts: an edit restarts the measurement (the period changes with k)") {
    const double m = 0.25;
    Simulation sim(test::spring_mass(40, m, 0.05, 1e-3));
    sim.enable_readouts(true);
    sim.run_until(2);
    sim.set_spring(0, 160.0, std::nullopt, std::nullopt);
    CHECK(std::isnan(sim.readouts().values().period));
    sim.run_until(6);
    const double T = 2 * std::numbers::pi * std::sqrt(m / 160.0);
    CHECK(std::fabs(sim.readouts().values().period - T) / T < 1e-4);
}

TEST_CASE("readouts: the top's nutation period and mean precession match lesson 02's theory within its tolerances") {
    Simulation sim(test::lesson_scene("02-top"));
    sim.enable_readouts(true);
    sim.run_until(4.0);
    const ReadoutValues r = sim.readouts().values();
    const auto expected = nlohmann::json::parse(test::read_text(test::source_dir() + "/lessons/02-top/expected.json"));
    const double nut = expected["observables"]["nutation_period"]["theory"].get<double>();
    const double prec = expected["observables"]["mean_precession"]["theory"].get<double>();
    CHECK(r.nutation_cycles >= 7);
    CHECK(std::fabs(r.nutation_period - nut) / nut < 5e-4);  // lesson.json: tolerance 5e-4
    CHECK(std::fabs(r.precession_rate - prec) / prec < 1e-4);  // lesson.json: tolerance 1e-4
}
