// The constraint methods' step advice (core/diagnostics/constraint_advice.cpp) against closed
// forms: the load the constraints carry is a stiffness on the motions they allow, whose frequency
// is the small-oscillation frequency of the rigid or jointed body (compound pendulum, double
// pendulum), and the advice follows from it (Verlet's h omega < 2; xpbd's 1 % loss per period).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <doctest/doctest.h>

#include <Eigen/Dense>

#include "diagnostics/constraint_advice.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/model.hpp"
#include "hooke/simulation.hpp"

using namespace hooke;

namespace {

constexpr double kG = 9.81;

/// The 8-corner cube of make_cube() turned about its pinned corner p0 so that its body diagonal
/// p0 -> p6 points straight down: the hanging equilibrium, at rest.
SceneSpec hanging_cube() {
    SceneSpec s = make_cube(CubeParams{});
    // Rotation taking u = (1, 1, -1) / sqrt 3 to (0, 0, -1): about the axis u x (-z), Rodrigues.
    const double u[3] = {1 / std::sqrt(3.0), 1 / std::sqrt(3.0), -1 / std::sqrt(3.0)};
    const double t[3] = {0, 0, -1};
    double k[3] = {u[1] * t[2] - u[2] * t[1], u[2] * t[0] - u[0] * t[2], u[0] * t[1] - u[1] * t[0]};
    const double sin_a = std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
    const double cos_a = u[0] * t[0] + u[1] * t[1] + u[2] * t[2];
    for (double& e : k) e /= sin_a;
    for (auto& p : s.particles) {
        const double* x = p.x.data();
        const double kx = k[0] * x[0] + k[1] * x[1] + k[2] * x[2];
        const double c[3] = {k[1] * x[2] - k[2] * x[1], k[2] * x[0] - k[0] * x[2], k[0] * x[1] - k[1] * x[0]};
        Vec3 y;
        for (int q = 0; q < 3; ++q) y[q] = x[q] * cos_a + c[q] * sin_a + k[q] * kx * (1 - cos_a);
        p.x = y;
    }
    for (auto& sp : s.springs) sp.rest.reset();  // rest lengths from the turned positions (unchanged)
    return s;
}

/// Two equal masses m on two rigid links of length L hanging straight down from a pin.
SceneSpec double_pendulum(double L, double m) {
    SceneSpec s;
    s.name = "double pendulum";
    s.particles.push_back({"pin", {0, 0, 0}, {0, 0, 0}, 1.0, true});
    s.particles.push_back({"m1", {0, 0, -L}, {0, 0, 0}, m, false});
    s.particles.push_back({"m2", {0, 0, -2 * L}, {0, 0, 0}, m, false});
    s.springs.push_back({0, 1, 1e6, 0, std::nullopt, "s0", -1});
    s.springs.push_back({1, 2, 1e6, 0, std::nullopt, "s1", -1});
    return s;
}

}  // namespace

TEST_CASE("constraint advice: a hanging rigid cube's load frequency is its compound pendulum's") {
    const SceneSpec spec = hanging_cube();
    const Model model = compile(spec);
    const State s0 = initial_state(spec, model);
    // Theory (rigid body): omega^2 = M g d / I about a horizontal axis through the pivot, M and d
    // (the centre of mass below the pivot) of the free corners, I = sum m (x^2 + y^2 ... ) about
    // that axis; the cube's inertia about the pivot is the same about every horizontal axis.
    double mass = 0, zc = 0, inertia_x = 0, inertia_y = 0;
    for (const auto& p : spec.particles) {
        if (p.pinned) continue;
        mass += p.m;
        zc += p.m * p.x[2];
        inertia_x += p.m * (p.x[1] * p.x[1] + p.x[2] * p.x[2]);
        inertia_y += p.m * (p.x[0] * p.x[0] + p.x[2] * p.x[2]);
    }
    const double d = -zc / mass;
    // The 8 corners' centre is sqrt(3) / 2 below the pivot; without p0 (at the pivot) 8/7 of that.
    CHECK(d == doctest::Approx(std::sqrt(3.0) / 2 * 8.0 / 7.0).epsilon(1e-12));
    CHECK(inertia_x == doctest::Approx(inertia_y).epsilon(1e-12));
    const double omega = std::sqrt(mass * kG * d / inertia_x);
    // The fall bound on the turn rate (constraint_advice.cpp): omega_fall^2 = g min(1/d, 1/(2 r_g)),
    // r_g^2 the smallest principal moment about the free corners' centre over their mass.
    Eigen::Matrix3d ic = Eigen::Matrix3d::Zero();
    for (const auto& p : spec.particles) {
        if (p.pinned) continue;
        const Eigen::Vector3d r(p.x[0], p.x[1], p.x[2] + d);
        ic += p.m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
    const double r_g = std::sqrt(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ic).eigenvalues()(0) / mass);
    const double omega_fall = std::sqrt(kG * std::min(1 / d, 1 / (2 * r_g)));
    const detail::ConstraintMotion c = detail::constraint_motion(model, s0, "rattle");
    CHECK(c.constraints == 28);
    CHECK(c.load_projected);
    CHECK(c.omega_soft == 0);
    CHECK(c.omega_body == doctest::Approx(0).scale(1));
    CHECK(c.omega_load == doctest::Approx(omega).epsilon(1e-8));

    // The advice: rattle is velocity Verlet on that motion (h omega < 2), rattle4 its triple jump,
    // xpbd 1 % of the energy per period.
    const StabilityReport r = Simulation(spec).advisor();
    const auto* l = r.find("rattle");
    const auto* l4 = r.find("rattle4");
    const auto* lx = r.find("xpbd");
    REQUIRE(l);
    REQUIRE(l4);
    REQUIRE(lx);
    // Released from rest it can turn at up to 2 omega_fall (hypot with the rotation, 0 here), at
    // most 0.8 rad per substep.
    const double w0 = std::cbrt(2.0) / (2 - std::cbrt(2.0));
    CHECK(l->stable_dt == doctest::Approx(std::min(2 / omega, 0.8 / (2 * omega_fall))).epsilon(1e-6));
    // The triple jump's limit: the first z = h omega where the product of the three Verlet maps
    // of the oscillator (steps w1 z, w0 z, w1 z; each [[1 - y^2/2, y], [-y (1 - y^2/4), 1 - y^2/2]])
    // has |trace| > 2, scanned here in steps of 1e-4.
    const double w1 = 1 / (2 - std::cbrt(2.0));
    auto trace = [&](double z) {
        auto map = [](double y, double m[4]) {
            m[0] = 1 - y * y / 2, m[1] = y, m[2] = -y * (1 - y * y / 4), m[3] = 1 - y * y / 2;
        };
        double a[4], b[4], c[4], ab[4];
        map(w1 * z, a), map(-w0 * z, b), map(w1 * z, c);
        ab[0] = b[0] * a[0] + b[1] * a[2], ab[1] = b[0] * a[1] + b[1] * a[3];
        ab[2] = b[2] * a[0] + b[3] * a[2], ab[3] = b[2] * a[1] + b[3] * a[3];
        return (c[0] * ab[0] + c[1] * ab[2]) + (c[2] * ab[1] + c[3] * ab[3]);
    };
    double z4 = 0;
    while (std::fabs(trace(z4 + 1e-4)) <= 2) z4 += 1e-4;
    CHECK(l4->stable_dt == doctest::Approx(std::min(z4 / omega, 0.8 / (w0 * 2 * omega_fall))).epsilon(2e-4));
    CHECK(lx->stable_dt == doctest::Approx(0.01 / (2 * std::numbers::pi * omega)).epsilon(1e-6));
    CHECK(l->note.find("here SHAKE's turn per substep") != std::string::npos);  // 0.8 / (2 omega_fall) < 2 / omega
    CHECK(l->note.find("load on the constraints 2.607 rad/s") != std::string::npos);
    CHECK(lx->note.find("accurate step") != std::string::npos);
    // A run of rattle at half the advice for 3000 steps keeps E + W (symplectic: bounded).
    SceneSpec tilted = spec;
    for (auto& p : tilted.particles)
        if (!p.pinned) p.v[0] += 0.3 * p.x[2];  // a push: a swing of about 0.1 rad about y
    Simulation sim(tilted);
    sim.set_integrator("rattle");
    sim.set_dt(0.5 * l->stable_dt);
    const double e0 = sim.diagnostics().total, k0 = sim.diagnostics().kinetic;
    CHECK(sim.step(3000) == RunStatus::ok);
    // Verlet at h omega = 1 shows the swing's energy off by about (h omega)^2 / 4 of it, bounded.
    CHECK(std::fabs(sim.diagnostics().total - e0) < 0.5 * k0);
}

TEST_CASE("constraint advice: a rigid double pendulum's fastest mode, sqrt((2 + sqrt 2) g / L)") {
    // Equal masses and links: omega^2 = (2 -+ sqrt 2) g / L (the classic small-oscillation modes),
    // each in both vertical planes.
    for (double L : {0.1, 1.0}) {
        CAPTURE(L);
        const SceneSpec spec = double_pendulum(L, 0.5);
        const Model model = compile(spec);
        const State s0 = initial_state(spec, model);
        const detail::ConstraintMotion c = detail::constraint_motion(model, s0, "rattle");
        CHECK(c.constraints == 2);
        CHECK(c.load_projected);
        CHECK(c.omega_load == doctest::Approx(std::sqrt((2 + std::sqrt(2.0)) * kG / L)).epsilon(1e-8));
        const StabilityReport advice = Simulation(spec).advisor();  // a copy: the Simulation is a temporary
        const auto* l = advice.find("rattle");
        REQUIRE(l);
        // The advice: Verlet's 2 / omega_load, or the turn bound 0.8 / (2 omega_fall) with
        // omega_fall^2 = g / d (the masses' centre 1.5 L below the pin; collinear: no r_g bound).
        CHECK(l->stable_dt == doctest::Approx(std::min(2 / c.omega_load, 0.8 / (2 * std::sqrt(kG / (1.5 * L))))).epsilon(1e-9));
        // Released from a small swing, rattle at 0.9 of Verlet's limit on that mode runs; at 1.1
        // of it the linear map grows (h omega = 2).
        SceneSpec swing = spec;
        swing.particles[1].v = {0.01, 0, 0};
        swing.particles[2].v = {0.01 * (1 - std::sqrt(2.0)), 0, 0};  // the fast mode's shape (1, 1 - sqrt 2)
        for (double f : {0.9, 1.1}) {
            Simulation sim(swing);
            sim.set_integrator("rattle");
            sim.set_dt(f * 2 / c.omega_load);
            sim.step(2000);
            const double x2 = std::fabs(sim.state().x[3 * std::size_t(model.index_of("m2"))]);
            CAPTURE(f);
            CAPTURE(x2);
            if (f < 1) CHECK(x2 < 0.05 * L);
            else CHECK((sim.status() == RunStatus::unstable || x2 > 0.05 * L));
        }
    }
}

TEST_CASE("constraint advice: soft springs left as force elements and a free fall") {
    SUBCASE("a free body falling without a floor: nothing is left to limit the step") {
        CubeParams p;
        p.pinned = false;
        const SceneSpec spec = make_cube(p);
        const Model model = compile(spec);
        const State s0 = initial_state(spec, model);
        const detail::ConstraintMotion c = detail::constraint_motion(model, s0, "rattle");
        // Uniform gravity accelerates every particle alike: the constraints carry nothing.
        CHECK(c.omega_load == doctest::Approx(0).scale(1e-6));
    }
    SUBCASE("k_min keeps the soft springs: their frequency is omega_soft, the rigid ones' load beside it") {
        SceneSpec spec = double_pendulum(1.0, 0.5);
        spec.springs[1].k = 100;  // the lower link stays a spring: k (1/m1 + 1/m2) = 400 at most, 200 with m1 held
        spec.integrator.constraints.mode = ConstraintSelection::Mode::k_min;
        spec.integrator.constraints.k_min = 1e3;
        const Model model = compile(spec);
        const State s0 = initial_state(spec, model);
        const detail::ConstraintMotion c = detail::constraint_motion(model, s0, "rattle");
        CHECK(c.constraints == 1);
        CHECK(c.omega_soft > std::sqrt(100 / 0.5));  // m1 moves too: above sqrt(k/m2)
        CHECK(c.omega_soft < std::sqrt(100 / 0.5 + 100 / 0.5) * (1 + 1e-9));
        const StabilityReport advice = Simulation(spec).advisor();  // a copy: the Simulation is a temporary
        const auto* l = advice.find("rattle");
        REQUIRE(l);
        CHECK(l->note.find("here the soft springs") != std::string::npos);
    }
}
