// rattle and rattle4 with planes as inequality constraints (option planes = "constraint", the
// default): the irregular body of lesson 05 dropped on the floor lands and comes to rest, a block
// slides to a stop at the Coulomb deceleration. Tolerances are the solver tolerance (tol = 1e-12
// relative, times the body's size for positions) or bounds derived below, never printed values.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hooke/diagnostics.hpp"
#include "hooke/scene.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

using namespace hooke;

namespace {

constexpr double kTol = 1e-12;  // the projections' default relative tolerance

SceneSpec drop(const std::string& method, double dt) {
    SceneSpec s = test::lesson_scene("05-irregular-object");
    s.integrator.name = method;
    s.integrator.dt = dt;
    return s;
}

/// The body's largest constraint length [m] (the contact tolerance is kTol times it).
double size_of(const Model& m, const State& s) {
    double l = 0;
    for (std::size_t k = 0; k < m.n_springs(); ++k) {
        const std::size_t a = 3 * std::size_t(m.spring_a[k]), b = 3 * std::size_t(m.spring_b[k]);
        l = std::max(l, std::hypot(s.x[b] - s.x[a], s.x[b + 1] - s.x[a + 1], s.x[b + 2] - s.x[a + 2]));
    }
    return l;
}

double kinetic(const Model& m, const State& s) {
    double t = 0;
    for (std::size_t i = 0; i < m.n_free; ++i)
        t += 0.5 * m.mass[i] * (s.v[3 * i] * s.v[3 * i] + s.v[3 * i + 1] * s.v[3 * i + 1] + s.v[3 * i + 2] * s.v[3 * i + 2]);
    return t;
}

/// T + V with gravity only (every spring is a constraint: its length does not change).
double energy(const Model& m, const State& s) {
    double e = kinetic(m, s);
    for (std::size_t i = 0; i < m.n_free; ++i)
        e -= m.mass[i] * (m.gravity[0] * s.x[3 * i] + m.gravity[1] * s.x[3 * i + 1] + m.gravity[2] * s.x[3 * i + 2]);
    return e;
}

double total_mass(const Model& m) {
    double M = 0;
    for (std::size_t i = 0; i < m.n_free; ++i) M += m.mass[i];
    return M;
}

double com_z(const Model& m, const State& s) {
    double z = 0;
    for (std::size_t i = 0; i < m.n_free; ++i) z += m.mass[i] * s.x[3 * i + 2];
    return z / total_mass(m);
}

/// 2D: is point q inside the convex hull of pts (gift wrapping, then half-planes)?
bool inside_hull(std::vector<std::array<double, 2>> pts, std::array<double, 2> q) {
    std::sort(pts.begin(), pts.end());
    auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b) {
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    };
    std::vector<std::array<double, 2>> h(2 * pts.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
        h[k++] = pts[i];
    }
    for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
        while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
        h[k++] = pts[i];
    }
    h.resize(k - 1);
    if (h.size() < 3) return false;
    for (std::size_t i = 0; i < h.size(); ++i)
        if (cross(h[i], h[(i + 1) % h.size()], q) < 0) return false;
    return true;
}

}  // namespace

TEST_CASE("rattle, rattle4, planes as constraints: the irregular body (lesson 05) at dt = 4e-3 lands and comes to rest") {
    // dt = 4e-3 s is 9.5x RK4's stable step on this lesson (4.2e-4 s, docs/accuracy.md).
    for (const std::string method : {"rattle", "rattle4"}) {
        CAPTURE(method);
        Simulation sim(drop(method, 4e-3));
        const Model& m = sim.model();
        const State start = sim.state();
        const Plane& floor = m.planes.at(0);
        const double M = total_mass(m), size = size_of(m, start), ctol = kTol * size;
        const double e0 = energy(m, start), h = sim.dt();
        double height0 = com_z(m, start);
        // The drop's potential energy above the body resting at its lowest possible centre of mass
        // (a bound: the centre of mass cannot go below the reach): the scale of the energy test.
        const double drop_pe = M * 9.81 * height0;
        bool contact = false;
        double e_prev = e0, worst_rise = 0, worst_depth = 0;
        std::vector<double> p0(3, 0.0);
        for (std::size_t i = 0; i < m.n_free; ++i)
            for (int q = 0; q < 3; ++q) p0[q] += m.mass[i] * start.v[3 * i + q];
        double worst_free_fall = 0;
        const int steps = int(std::lround(6.0 / h));  // the body is at rest well before 6 s
        for (int k = 0; k < steps; ++k) {
            REQUIRE(sim.step(1) == RunStatus::ok);
            const State& s = sim.state();
            bool touching = false;
            for (std::size_t i = 0; i < m.n_free; ++i) {
                const double gap = s.x[3 * i + 2] - floor.point[2] - floor.reach;
                worst_depth = std::max(worst_depth, -gap);
                if (gap <= ctol) touching = true;
            }
            double lowest = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < m.n_free; ++i) lowest = std::min(lowest, s.x[3 * i + 2] - floor.reach);
            // Free fall until within a step's travel of the floor (impact speed sqrt(2 g H) < 6 m/s,
            // times 3 h: rattle4's substeps reach 1.7 h): beyond, an impact may fall in the next step.
            if (!contact && lowest > 6 * 3 * h) {
                // Free fall: the momentum changes by M g t alone (round-off: a few ulps of M g t).
                double p[3] = {0, 0, 0};
                for (std::size_t i = 0; i < m.n_free; ++i)
                    for (int q = 0; q < 3; ++q) p[q] += m.mass[i] * s.v[3 * i + q];
                for (int q = 0; q < 3; ++q)
                    worst_free_fall = std::max(worst_free_fall, std::fabs(p[q] - (p0[q] + M * m.gravity[q] * s.t)));
            }
            contact = contact || touching;
            const double e = energy(m, s);
            if (contact) worst_rise = std::max(worst_rise, e - e_prev);
            e_prev = e;
        }
        REQUIRE(contact);
        CHECK(worst_free_fall <= 1e-12 * M * 9.81 * 1.0);
        // No particle below the contact surface by more than the contact tolerance.
        CHECK(worst_depth <= ctol);
        // Inelastic contacts only take energy away. rattle: a step's rise is bounded by what the
        // projections leave: positions within ctol move V by at most M g ctol, velocities within
        // tol of the largest speed v_max (at most the impact speed sqrt(2 g H)) move T by at most
        // 2 M v_max^2 tol.
        // rattle4 takes a step with a contact as one rattle step, but its triple jump between
        // contacts lands on the floor in a substep of a body rocking over an edge: there the
        // position projection's own error shows, bounded by the potential energy of one step's
        // fall under gravity, M g (g h^2) (the size of the push that holds a resting body).
        const double vmax = std::sqrt(2 * 9.81 * height0);
        const double rise_bound = method == "rattle4" ? M * 9.81 * 9.81 * h * h
                                                      : M * 9.81 * ctol + 2 * M * vmax * vmax * kTol;
        MESSAGE(method << ": largest energy rise in a step after the first contact " << worst_rise << " J (bound "
                       << rise_bound << " J), deepest " << worst_depth << " m");
        CHECK(worst_rise <= rise_bound);
        CHECK(energy(m, sim.state()) < e0 - 0.5 * drop_pe);  // most of the drop's energy is gone
        // At rest: the kinetic energy left is below the one step's gravity velocity, M (g h)^2 / 2,
        // as a fraction of the drop's potential energy (the contacts stop that every step).
        const State& end = sim.state();
        const double t_end = kinetic(m, end);
        CHECK(t_end <= 0.5 * M * (9.81 * h) * (9.81 * h));
        CHECK(t_end / drop_pe <= 0.5 * 9.81 * h * h / height0);
        // Resting on a face: at least three particles on the contact surface, the centre of mass
        // above their convex hull (static equilibrium), and its height that of the body resting on
        // that face: the reach plus the distance of the centre of mass from the face's plane,
        // computed from the body's shape at the start (the constraints keep it).
        std::vector<std::size_t> on;
        for (std::size_t i = 0; i < m.n_free; ++i)
            if (end.x[3 * i + 2] - floor.reach <= 1e-9 * size) on.push_back(i);
        REQUIRE(on.size() >= 3);
        double com[3] = {0, 0, 0}, com0[3] = {0, 0, 0};
        for (std::size_t i = 0; i < m.n_free; ++i)
            for (int q = 0; q < 3; ++q) {
                com[q] += m.mass[i] * end.x[3 * i + q] / M;
                com0[q] += m.mass[i] * start.x[3 * i + q] / M;
            }
        std::vector<std::array<double, 2>> foot;
        for (std::size_t i : on) foot.push_back({end.x[3 * i], end.x[3 * i + 1]});
        CHECK(inside_hull(foot, {com[0], com[1]}));
        const double* a = &start.x[3 * on[0]];
        const double* b = &start.x[3 * on[1]];
        const double* c = &start.x[3 * on[2]];
        const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        const double nrm[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        const double nl = std::hypot(nrm[0], nrm[1], nrm[2]);
        const double dist =
            std::fabs(nrm[0] * (com0[0] - a[0]) + nrm[1] * (com0[1] - a[1]) + nrm[2] * (com0[2] - a[2])) / nl;
        CHECK(com[2] == doctest::Approx(floor.reach + dist).epsilon(0).scale(0).epsilon(1e-9));
        // It came down: the centre of mass fell from its start to that height.
        CHECK(com[2] < height0);
    }
}

TEST_CASE("rattle, planes as constraints, no friction: the floor pushes only along its normal (horizontal momentum kept through the impacts)") {
    SceneSpec s = drop("rattle", 4e-3);
    s.planes.at(0).friction = 0;
    Simulation sim(s);
    const Model& m = sim.model();
    auto momentum = [&](int q) {
        double p = 0;
        for (std::size_t i = 0; i < m.n_free; ++i) p += m.mass[i] * sim.state().v[3 * i + q];
        return p;
    };
    const double px0 = momentum(0), py0 = momentum(1);
    double worst = 0, pz_min = 0;
    for (int k = 0; k < 1000; ++k) {  // 4 s: the fall (0.5 s) and the impacts
        REQUIRE(sim.step(1) == RunStatus::ok);
        worst = std::max({worst, std::fabs(momentum(0) - px0), std::fabs(momentum(1) - py0)});
        pz_min = std::min(pz_min, momentum(2));
    }
    // Round-off of the sums of the contact impulses (|p_z| up to M sqrt(2 g H) ~ 5.5 kg m/s).
    CHECK(worst <= 1e-12 * 5.5 * 100);
    CHECK(pz_min < -1);  // it did fall onto the floor
}

TEST_CASE("rattle, rattle4, planes as constraints: a block sliding on a floor with friction mu decelerates at mu g and stops") {
    // A rigid cube of 8 corners (0.2 m, 1 kg) on the floor at the contact surface, sliding at 1 m/s.
    for (const std::string method : {"rattle", "rattle4"}) {
        for (const double mu : {0.2, 0.5}) {
            CAPTURE(method);
            CAPTURE(mu);
            SceneSpec s;
            s.gravity = {0, 0, -9.81};
            const double reach = 0.05, v0 = 1.0, g = 9.81;
            for (int i = 0; i < 8; ++i) {
                ParticleSpec p;
                p.id = "p" + std::to_string(i);
                p.m = 0.125;
                p.x = {0.2 * (i & 1), 0.2 * ((i >> 1) & 1), reach + 0.2 * ((i >> 2) & 1)};
                p.v = {v0, 0, 0};
                s.particles.push_back(p);
            }
            for (int i = 0; i < 8; ++i)
                for (int j = i + 1; j < 8; ++j) {
                    SpringSpec sp;
                    sp.a = std::size_t(i);
                    sp.b = std::size_t(j);
                    sp.k = 1e6;
                    s.springs.push_back(sp);
                }
            PlaneSpec floor;
            floor.reach = reach;
            floor.friction = mu;
            s.planes.push_back(floor);
            s.integrator.name = method;
            s.integrator.dt = 4e-3;
            Simulation sim(s);
            const Model& m = sim.model();
            auto px = [&] {
                double p = 0;
                for (std::size_t i = 0; i < m.n_free; ++i) p += m.mass[i] * sim.state().v[3 * i];
                return p;
            };
            const double t_stop = v0 / (mu * g);
            // While it slides, the floor's normal impulse per step is M g h and friction takes mu
            // times it: v(t) = v0 - mu g t at every step (round-off: 1e-12 relative).
            double worst = 0;
            // (Up to two steps before the stop: in the last ones the contacts start to stick.)
            while (sim.state().t + sim.dt() < t_stop - 2 * sim.dt()) {
                REQUIRE(sim.step(1) == RunStatus::ok);
                worst = std::max(worst, std::fabs(px() - (v0 - mu * g * sim.state().t)));
            }
            CHECK(worst <= 1e-10);
            // Stopped within the step after t_stop, and it stays: v = 0 to round-off.
            REQUIRE(sim.step(std::size_t(std::lround(0.5 / sim.dt()))) == RunStatus::ok);
            CHECK(std::fabs(px()) <= 1e-12);
            double x = 0;
            for (std::size_t i = 0; i < m.n_free; ++i) x += m.mass[i] * sim.state().x[3 * i];
            // Distance v0^2 / (2 mu g) from the start (0.1 m centre), within one step's travel v0 h.
            CHECK(std::fabs(x - (0.1 + v0 * v0 / (2 * mu * g))) <= v0 * 4e-3);
        }
    }
}

TEST_CASE("rattle planes option: constraint (default) or penalty; anything else refused at /integrator/options/planes") {
    nlohmann::json doc = nlohmann::json::parse(test::lesson_file("05-irregular-object", "scene.json"));
    doc["integrator"] = {{"name", "rattle"}, {"dt", 1e-3}, {"options", {{"planes", "soft"}}}};
    try {
        parse_scene_json(doc);
        FAIL("accepted planes = soft");
    } catch (const SceneError& e) {
        CHECK(e.issues().front().pointer == "/integrator/options/planes");
        CHECK(std::string(e.what()).find("\"constraint\"") != std::string::npos);
    }
    doc["integrator"]["options"]["planes"] = 3;
    CHECK_THROWS_AS(parse_scene_json(doc), SceneError);
    // The word round-trips through the scene file.
    doc["integrator"]["options"]["planes"] = "penalty";
    const SceneSpec spec = parse_scene_json(doc);
    CHECK(spec.integrator.text_options.at("planes") == "penalty");
    // penalty: the particles meet the repulsion inside the reach (the contact layer), which the
    // constraint planes never enter: after the first impact some particle is below the reach.
    for (const std::string mode : {"penalty", "constraint"}) {
        SceneSpec s = drop("rattle", 2e-4);
        s.integrator.text_options["planes"] = mode;
        Simulation sim(s);
        const Model& m = sim.model();
        const double ctol = kTol * size_of(m, sim.state());
        double deepest = 0;
        for (int k = 0; k < 4000 && sim.blowup() == std::nullopt; ++k) {
            if (sim.step(1) != RunStatus::ok) break;
            for (std::size_t i = 0; i < m.n_free; ++i)
                deepest = std::max(deepest, m.planes[0].reach - sim.state().x[3 * i + 2]);
        }
        CAPTURE(mode);
        if (mode == "penalty") CHECK(deepest > 1e-3);
        else CHECK(deepest <= ctol);
    }
}
