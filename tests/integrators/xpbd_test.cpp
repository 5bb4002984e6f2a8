// xpbd (core/integrators/xpbd.cpp): what the scheme is (a substep with one iteration is implicit
// Euler on a linear spring, derived in the cases below), its convergence to the DOP853 reference of
// the same spring model, its energy behaviour, plane contacts with Coulomb friction, and its
// rejected options.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "hooke/generators.hpp"
#include "hooke/integrator.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

IntegratorSpec xpbd_spec(double dt, int substeps, int iterations = 1) {
    IntegratorSpec is;
    is.name = "xpbd";
    is.dt = dt;
    is.options = {{"substeps", double(substeps)}, {"iterations", double(iterations)}};
    return is;
}

/// Runs `integrator` from the scene's start to t_end in steps of h (the last one shortened).
State run_to(const Model& m, State s, const std::string& name, const IntegratorSpec& is, double h, double t_end) {
    auto integ = make_integrator(name, is);
    Workspace ws;
    while (s.t < t_end - 1e-12) advance(m, s, ws, *integ, std::min(h, t_end - s.t));
    return s;
}

double max_error(const State& a, const State& b) {
    double worst = 0;
    for (std::size_t i = 0; i < a.x.size(); i += 3) {
        const double dx = a.x[i] - b.x[i], dy = a.x[i + 1] - b.x[i + 1], dz = a.x[i + 2] - b.x[i + 2];
        worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
    return worst;
}

}  // namespace

TEST_CASE("xpbd on a linear spring is implicit Euler: damped recurrence to round-off") {
    // One free particle on a pinned anchor, along the spring: C = e (the stretch), w = 1/m,
    // a~ = 1/(k h^2), gamma = c/(k h). Multiplying the XPBD update by m k h gives
    // e' = (m (e + h v)/h + c e) / (m/h + h k + c), the implicit Euler solution of
    // m e'' = -k e - c e' (v' = (e' - e)/h). The reference below solves that 2x2 system directly.
    const double k = 400, m = 0.5, c = 3, h = 1e-3, e0 = 0.05;
    SceneSpec spec = test::spring_mass(k, m, e0, h, "xpbd", c);
    Simulation sim(spec);
    double e = e0, v = 0;
    for (int n = 0; n < 2000; ++n) {
        // implicit Euler: (m + h c + h^2 k) v' = m v - h k e
        const double v_next = (m * v - h * k * e) / (m + h * c + h * h * k);
        e += h * v_next;
        v = v_next;
        sim.step(1);
    }
    CHECK(test::x_of(sim, "mass") - 1 == doctest::Approx(e).epsilon(1e-10));
    CHECK(sim.state().v[0] == doctest::Approx(v).epsilon(1e-9));
    // and the motion decays (it would oscillate forever without the dashpot)
    CHECK(std::fabs(e) < e0);
}

TEST_CASE("xpbd energy: undamped spring loses exactly the factor 1 / (1 + h^2 omega^2) per substep") {
    // Implicit Euler on x'' = -omega^2 x maps (omega x, v) by (I - hJ)^-1 with J skew, so the
    // energy omega^2 x^2 + v^2 is divided by exactly 1 + h^2 omega^2 each substep: it never grows.
    const double k = 1e4, m = 1, e0 = 0.01, dt = 4e-3;
    const int substeps = 8;
    SceneSpec spec = test::spring_mass(k, m, e0, dt, "xpbd");
    spec.integrator.options = {{"substeps", double(substeps)}};
    Simulation sim(spec);
    const double e_start = sim.diagnostics().kinetic + sim.diagnostics().spring;
    const double hs = dt / substeps, w2 = k / m;
    double predicted = e_start;
    double previous = e_start;
    bool monotone = true;
    for (int n = 0; n < 100; ++n) {
        sim.step(1);
        for (int s = 0; s < substeps; ++s) predicted /= 1 + hs * hs * w2;
        const double now = sim.diagnostics().kinetic + sim.diagnostics().spring;
        monotone = monotone && now <= previous * (1 + 1e-12);
        previous = now;
    }
    CHECK(monotone);
    CHECK(previous == doctest::Approx(predicted).epsilon(1e-9));
    CHECK(sim.diagnostics().dissipated == 0);  // numerical damping is not physical work
}

TEST_CASE("xpbd converges at first order to the DOP853 reference of the cube pendulum") {
    // The scheme is implicit Euler per substep (above), so its global error is O(h_s): halving h_s
    // halves the error. Horizon 0.25 s of the lesson cube (k = 1e5, c = 10), released from rest.
    CubeParams p;
    SceneSpec spec = make_cube(p);
    const Model m = compile(spec);
    const State s0 = initial_state(spec, m);
    const double t_end = 0.25;
    IntegratorSpec ref;
    ref.name = "dop853";
    ref.options = {{"rtol", 1e-12}, {"atol", 1e-12}};
    const State reference = run_to(m, s0, "dop853", ref, 1e-3, t_end);
    std::vector<double> errors;
    const double frame = 2e-3;
    for (int substeps : {8, 16, 32, 64}) {
        const State s = run_to(m, s0, "xpbd", xpbd_spec(frame, substeps), frame, t_end);
        errors.push_back(max_error(s, reference));
    }
    MESSAGE("xpbd cube errors at 8, 16, 32, 64 substeps of 2 ms: " << errors[0] << " " << errors[1] << " " << errors[2] << " "
                                                               << errors[3] << " m");
    for (std::size_t i = 1; i < errors.size(); ++i) {
        const double order = std::log2(errors[i - 1] / errors[i]);
        CAPTURE(i);
        CAPTURE(errors[i - 1]);
        CAPTURE(errors[i]);
        CHECK(order > 0.9);
        CHECK(order < 1.1);
    }
    // error over the horizon: small next to the cube's size and shrinking to the reference
    CHECK(errors.back() < 1e-2);
}

TEST_CASE("xpbd: a block resting on the floor stays") {
    // A free cube whose bottom face rests at the contact height d = Delta. It may only settle by
    // the springs' static compression under its own weight, of order M g / k; nothing moves sideways.
    CubeParams p;
    p.pinned = false;
    SceneSpec spec = make_cube(p);
    PlaneSpec floor;
    floor.friction = 0.5;
    double zmin = 1e9;
    for (const auto& q : spec.particles) zmin = std::min(zmin, q.x[2]);
    floor.point = {0, 0, zmin - floor.reach};
    spec.planes = {floor};
    spec.integrator = xpbd_spec(1.0 / 60, 20, 2);
    Simulation sim(spec);
    const Vec3 com0 = sim.diagnostics().com;
    sim.run_until(2.0);
    const Vec3 com = sim.diagnostics().com;
    const double sag_bound = 10 * p.mass * 9.81 / p.k;
    MESSAGE("resting block: com moved " << com[0] - com0[0] << ", " << com[1] - com0[1] << ", " << com[2] - com0[2] << " m");
    CHECK(std::fabs(com[0] - com0[0]) < sag_bound);
    CHECK(std::fabs(com[1] - com0[1]) < sag_bound);
    CHECK(com0[2] - com[2] >= 0);
    CHECK(com0[2] - com[2] < sag_bound);
    CHECK(sim.diagnostics().kinetic < 1e-9);
}

TEST_CASE("xpbd friction cone: a particle on an incline sticks for tan(theta) <= mu, else slides at g (sin - mu cos)") {
    // The incline is the floor z = 0 with gravity tilted by theta. Per substep, from rest on the
    // contact height, the prediction sinks by g cos(theta) h^2 (the normal push) and moves g sin(theta)
    // h^2 along the slope: static friction keeps it exactly when tan(theta) <= mu. Sliding, the
    // velocity gains (g sin - mu g cos) h per substep exactly; the position takes the predicted
    // velocity (before friction), x_n = a h^2 n (n - 1)/2 + g sin(theta) h^2 n.
    const double mu = 0.5, g = 9.81;
    for (double tan_theta : {0.3, 0.49, 0.51, 0.8}) {
        CAPTURE(tan_theta);
        const double cos_t = 1 / std::sqrt(1 + tan_theta * tan_theta), sin_t = tan_theta * cos_t;
        SceneSpec spec;
        spec.gravity = {g * sin_t, 0, -g * cos_t};
        PlaneSpec floor;
        floor.friction = mu;
        spec.planes = {floor};
        spec.particles = {ParticleSpec{"p", {0, 0, floor.reach}, {0, 0, 0}, 0.2, false}};
        const double dt = 1e-2;
        const int substeps = 10, frames = 100;
        spec.integrator = xpbd_spec(dt, substeps);
        Simulation sim(spec);
        sim.step(frames);
        const double x = sim.state().x[0], vx = sim.state().v[0];
        if (tan_theta <= mu) {
            CHECK(x == 0);
            CHECK(vx == 0);
        } else {
            const double hs = dt / substeps, n = double(substeps * frames);
            const double a = g * (sin_t - mu * cos_t);
            CHECK(vx == doctest::Approx(a * hs * n).epsilon(1e-9));
            CHECK(x == doctest::Approx(a * hs * hs * n * (n - 1) / 2 + g * sin_t * hs * hs * n).epsilon(1e-9));
        }
        CHECK(sim.state().x[2] == doctest::Approx(floor.reach).epsilon(1e-12));
    }
}

TEST_CASE("xpbd: a block sliding on a flat floor stops after v0^2 / (2 mu g)") {
    // PHYSICS.md 6 floor check; the scheme's velocity falls by mu g h per substep exactly, the
    // position lags by one substep's travel, so the distance is within v0 h of the formula.
    const double mu = 0.4, g = 9.81, v0 = 2;
    SceneSpec spec;
    spec.gravity = {0, 0, -g};
    PlaneSpec floor;
    floor.friction = mu;
    spec.planes = {floor};
    spec.particles = {ParticleSpec{"p", {0, 0, floor.reach}, {v0, 0, 0}, 1.0, false}};
    const double dt = 1e-3;
    spec.integrator = xpbd_spec(dt, 4);
    Simulation sim(spec);
    sim.run_until(1.0);
    CHECK(sim.state().v[0] == 0);
    CHECK(std::fabs(sim.state().x[0] - v0 * v0 / (2 * mu * g)) < v0 * dt);
    // the kinetic energy friction took is in W
    CHECK(sim.diagnostics().dissipated == doctest::Approx(0.5 * v0 * v0).epsilon(1e-6));
}

TEST_CASE("xpbd rejects bad options and impossible constraints with a pointer") {
    SceneSpec spec = test::spring_mass(100, 1, 0.1, 1e-3, "xpbd");
    auto rejected = [&](const SceneSpec& s, const std::string& pointer, const std::string& words) {
        try {
            Simulation sim(s);
            FAIL("accepted");
        } catch (const SceneError& e) {
            REQUIRE(!e.issues().empty());
            CHECK(e.issues()[0].pointer == pointer);
            CHECK(e.issues()[0].message.find(words) != std::string::npos);
        }
    };
    SceneSpec zero = spec;
    zero.integrator.options = {{"substeps", 0}};
    rejected(zero, "/integrator/options", "'substeps' must be a whole number >= 1, got 0");
    SceneSpec half = spec;
    half.integrator.options = {{"iterations", 1.5}};
    rejected(half, "/integrator/options", "'iterations' must be a whole number >= 1, got 1.5");
    SceneSpec tol = spec;
    tol.integrator.options = {{"tolerance", -1e-9}};
    rejected(tol, "/integrator/options", "'tolerance' must be >= 0");
    SceneSpec unknown = spec;
    unknown.integrator.options = {{"rtol", 1e-6}};
    rejected(unknown, "/integrator/options", "unknown option 'rtol' (known: substeps, iterations, tolerance)");
    SceneSpec pinned = spec;
    pinned.particles.push_back({"anchor2", {0, 1, 0}, {0, 0, 0}, 1.0, true});
    pinned.springs.push_back({0, 2, 100, 0, std::nullopt});
    rejected(pinned, "/springs/1", "joins two pinned particles");
    // the same scene runs with an integrator that treats springs as forces
    pinned.integrator.name = "rk4";
    CHECK_NOTHROW(Simulation{pinned});
}

TEST_CASE("xpbd with a tolerance stops iterating once the corrections are below it") {
    CubeParams p;
    SceneSpec spec = make_cube(p);
    spec.integrator = xpbd_spec(1e-3, 1, 50);
    spec.integrator.options["tolerance"] = 1e-12;
    Simulation loose(spec);
    loose.step(10);
    spec.integrator.options["tolerance"] = 0;
    Simulation fixed(spec);
    fixed.step(10);
    CHECK(fixed.solver_iterations() == 10 * 50);
    CHECK(loose.solver_iterations() < fixed.solver_iterations());
    CHECK(max_error(loose.state(), fixed.state()) < 1e-9);
}
