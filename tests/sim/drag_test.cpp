// The user's drag spring (Simulation::grab, drag_to, release): its force against the closed form
// of a critically damped oscillator, its energy bookkeeping (E + W - reference stays the
// integration's drift while the user does work), the body flying on after release, and its
// validation (pinned particles, too stiff a k for dt, bad targets).
#include <doctest/doctest.h>

#include <cmath>

#include "forces/forces.hpp"
#include "forces/jacobian.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;
using hooke::test::spring_mass;
using hooke::test::x_of;

namespace {
/// One free particle of mass m at the origin, nothing else (no springs, no gravity).
SceneSpec lone_particle(double m, double dt, const std::string& integrator = "rk4") {
    SceneSpec s;
    s.name = "lone";
    s.gravity = {0, 0, 0};
    s.particles.push_back({"p", {0, 0, 0}, {0, 0, 0}, m, false});
    s.integrator = {integrator, dt, {}, {}, {}};
    return s;
}
double drift(const Simulation& sim) { return sim.diagnostics().total - sim.energy_reference(); }
}  // namespace

TEST_CASE("drag: a lone particle follows the critically damped closed form x(t) = X (1 - (1 + w t) e^(-w t))") {
    // k and c as grab chooses them: k = m w^2, w = min(25, 0.1/dt) rad/s, c = 2 sqrt(k m) (critical)
    const double m = 0.5, dt = 1e-3;
    Simulation sim(lone_particle(m, dt));
    const double X = 0.3;
    sim.grab("p", {X, 0, 0});
    REQUIRE(sim.drag());
    const double w = 25.0;
    CHECK(sim.drag()->k == doctest::Approx(m * w * w).epsilon(1e-15));
    CHECK(sim.drag()->c == doctest::Approx(2 * std::sqrt(sim.drag()->k * m)).epsilon(1e-15));
    sim.run_until(0.2);
    const double t = sim.state().t;
    const double theory = X * (1 - (1 + w * t) * std::exp(-w * t));
    CHECK(std::fabs(x_of(sim, "p") - theory) < 1e-7);  // RK4 at h w = 0.025: 200 steps x (h w)^5 / 120 X = 5e-9 m
    CHECK(x_of(sim, "p", 1) == 0.0);
}

TEST_CASE("drag: the implicit integrators see the drag spring in their Jacobian") {
    const double m = 0.5, dt = 1e-3;
    Simulation sim(lone_particle(m, dt, "implicit_midpoint"));
    sim.grab("p", {0.3, 0, 0});
    sim.run_until(0.2);
    const double w = 25.0, t = sim.state().t;
    const double theory = 0.3 * (1 - (1 + w * t) * std::exp(-w * t));
    CHECK(std::fabs(x_of(sim, "p") - theory) < 1e-3 * 0.3);  // second order: (h w)^2 = 6e-4 of X at most
    // The Jacobian's diagonal block of the dragged particle is -k I (K) and -c I (C): no springs here.
    ForceJacobian jac(sim.model());
    jac.assemble(sim.model(), sim.state().x.data(), sim.state().v.data(), dt);
    std::vector<double> K, C;
    jac.dense(K, C);
    for (int r = 0; r < 3; ++r) {
        CHECK(K[3 * r + r] == -sim.drag()->k);
        CHECK(C[3 * r + r] == -sim.drag()->c);
    }
}

TEST_CASE("drag: the user's work moves the energy reference; E + W - reference stays the drift; released, the body flies on") {
    // mass on a spring (k = 100 N/m, m = 1 kg), at rest at its rest length
    Simulation sim(spring_mass(100, 1, 0, 1e-3));
    const double e0 = sim.energy_reference();
    sim.grab("mass", {1.0, 0.4, 0});  // starts stretched by 0.4 m: the user's work is k_d 0.4^2 / 2
    const double kd = sim.drag()->k;
    CHECK(sim.user_work() == doctest::Approx(0.5 * kd * 0.16).epsilon(1e-12));
    CHECK(sim.diagnostics().drag == doctest::Approx(0.5 * kd * 0.16).epsilon(1e-12));
    CHECK(std::fabs(drift(sim)) < 1e-12);
    double worst = 0;
    for (int i = 1; i <= 20; ++i) {  // the pointer moves 20 times, 0.05 s apart
        sim.run_until(0.05 * i);
        const double before = sim.diagnostics().drag;
        const double work_before = sim.user_work();
        sim.drag_to({1.0 + 0.01 * i, 0.4, 0.02 * i});
        // each move's work is the drag energy's jump at fixed positions
        CHECK(sim.user_work() - work_before == doctest::Approx(sim.diagnostics().drag - before).epsilon(1e-9));
        worst = std::max(worst, std::fabs(drift(sim)));
    }
    CHECK(sim.energy_reference() == doctest::Approx(e0 + sim.user_work()).epsilon(1e-12));
    // RK4 at h w = 0.027 (drag 25 rad/s with the spring's 10): its own energy error, about
    // the same scene through the wasm Controller drifts 1.2e-6 J over 0.5 s; a lost work would be J
    CHECK(worst < 1e-5);
    CHECK(x_of(sim, "mass", 1) > 0.2);  // the drag pulled it sideways
    // the body keeps moving after release, and E + W is conserved again
    sim.release();
    CHECK(!sim.drag());
    CHECK(!sim.model().terms.drag);
    CHECK(sim.diagnostics().drag == 0.0);
    const double ref = sim.energy_reference();
    CHECK(std::fabs(drift(sim)) < 1e-5);
    const double y0 = x_of(sim, "mass", 1);
    sim.run_until(sim.state().t + 2.0);
    CHECK(sim.energy_reference() == ref);
    CHECK(std::fabs(drift(sim)) < 1e-5);
    CHECK(std::fabs(x_of(sim, "mass", 1) - y0) > 1e-3);  // it flew on
}

TEST_CASE("drag: validation names the field; a rejected grab changes nothing") {
    Simulation sim(spring_mass(100, 1, 0, 1e-3));
    const auto h = sim.hash();
    auto pointer_of = [&](auto&& f) {
        try {
            f();
        } catch (const SceneError& e) {
            return e.issues().front().pointer;
        }
        return std::string("(no error)");
    };
    CHECK(pointer_of([&] { sim.grab("anchor", {0, 0, 0}); }) == "/particle");  // pinned
    CHECK(pointer_of([&] { sim.grab("nope", {0, 0, 0}); }) == "/particle");
    CHECK(pointer_of([&] { sim.grab("mass", {0, NAN, 0}); }) == "/target/1");
    // too stiff for dt: dt sqrt(k/m) > 1
    CHECK(pointer_of([&] { sim.grab("mass", {1, 0, 0}, 4e6); }) == "/k");
    CHECK(pointer_of([&] { sim.grab("mass", {1, 0, 0}, -1.0); }) == "/k");
    CHECK(pointer_of([&] { sim.drag_to({1, 1, 1}); }) == "/type");  // nothing grabbed
    CHECK(!sim.drag());
    CHECK(sim.hash() == h);
    CHECK(sim.user_work() == 0);
    // an explicit k within the bound is taken as given
    sim.grab("mass", {1, 0, 0}, 1e5);
    CHECK(sim.drag()->k == 1e5);
}

TEST_CASE("drag: the spring survives edits, and goes with its particle") {
    Simulation sim(spring_mass(100, 1, 0, 1e-3));
    sim.grab("mass", {1.2, 0, 0});
    sim.set_spring(0, 200.0, std::nullopt, std::nullopt);
    REQUIRE(sim.drag());
    CHECK(sim.model().terms.drag);
    CHECK(std::fabs(drift(sim)) < 1e-12);
    sim.set_particle_pinned("mass", true);  // pinned: cannot be dragged any more
    CHECK(!sim.drag());
    CHECK(!sim.model().terms.drag);
}
