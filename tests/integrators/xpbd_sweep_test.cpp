// XPBD's constraint sweep and damping work on every force path (integrators/xpbd_sweep.cpp): the
// lane paths give the scalar reference's bits, on hand-made groups with skipped springs and on
// whole runs (every lesson run with xpbd, and a damped lattice with a tolerance).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "../golden/golden_lessons.hpp"
#include "hooke/compute.hpp"
#include "hooke/generators.hpp"
#include "integrators/xpbd_sweep.hpp"

using namespace hooke;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// A group of `ns` springs over 2 ns particles (spring q joins particles 2q and 2q + 1, so no two
/// share a particle), with the cases the sweep skips or treats apart: both ends pinned (q % 7 == 3),
/// coincident ends (q % 5 == 2), undamped (gamma = 0, q % 3 == 1), one end pinned (q % 4 == 0).
struct Group {
    std::vector<std::uint32_t> a, b;
    std::vector<double> wa, wb, rest, alpha, gamma, denom, lambda, x, xp;
    explicit Group(std::size_t ns) {
        for (std::size_t q = 0; q < ns; ++q) {
            a.push_back(std::uint32_t(2 * q));
            b.push_back(std::uint32_t(2 * q + 1));
            const double s = double(q);
            wa.push_back(q % 7 == 3 || q % 4 == 0 ? 0.0 : 1.0 / (0.1 + 0.01 * s));
            wb.push_back(q % 7 == 3 ? 0.0 : 1.0 / (0.2 + 0.03 * s));
            rest.push_back(0.1 + 0.001 * s);
            alpha.push_back(1e-3 * (1 + std::sin(s)));
            gamma.push_back(q % 3 == 1 ? 0.0 : 1e-4 * (2 + std::cos(s)));
            denom.push_back((1 + gamma.back()) * (wa.back() + wb.back()) + alpha.back());
            lambda.push_back(q % 2 ? 1e-5 * s : -0.0);
            const double pa[3] = {std::sin(3 * s), std::cos(2 * s), 0.5 * s};
            const double d[3] = {0.1 * std::cos(s), 0.1 * std::sin(5 * s), 0.02 + 0.01 * std::sin(s)};
            for (int k = 0; k < 3; ++k) x.push_back(pa[k]);
            for (int k = 0; k < 3; ++k) x.push_back(q % 5 == 2 ? pa[k] : pa[k] + d[k]);
        }
        xp = x;
        for (std::size_t i = 0; i < xp.size(); ++i) xp[i] -= 1e-3 * std::sin(7.0 * double(i));
    }
    detail::XpbdSprings springs() {
        return {a.data(), b.data(), wa.data(), wb.data(), rest.data(), alpha.data(), gamma.data(), denom.data(),
                lambda.data()};
    }
};

}  // namespace

TEST_CASE("xpbd's sweep and damping work give the scalar reference's bits on every path, for every tail length") {
    test::ComputeGuard guard;
    for (std::size_t ns = 1; ns <= 23; ++ns) {
        Group ref(ns);
        REQUIRE(set_force_path("scalar"));
        const double worst_ref = detail::xpbd_sweep_scalar(ref.springs(), 0, ns, ref.x.data(), ref.xp.data(), 0.0);
        // The sweep moved something and skipped what it must: a pinned pair keeps its positions.
        CHECK(worst_ref > 0);
        std::vector<double> c(ns);
        for (std::size_t q = 0; q < ns; ++q) c[q] = q % 3 == 1 ? 0.0 : 0.05 + 0.01 * double(q);
        const double h = 1e-3;
        const double work_ref = detail::xpbd_damping_work_for_path()(ref.a.data(), ref.b.data(), c.data(), ns,
                                                                     ref.x.data(), ref.xp.data(), h, 0.25);
        CHECK(work_ref > 0.25);
        for (const auto& path : force_paths()) {
            CAPTURE(ns);
            CAPTURE(path);
            REQUIRE(set_force_path(path));
            Group g(ns);
            const double worst = detail::xpbd_sweep_for_path()(g.springs(), 0, ns, g.x.data(), g.xp.data(), 0.0);
            CHECK(std::memcmp(&worst, &worst_ref, sizeof worst) == 0);
            CHECK(same_bits(g.x, ref.x));
            CHECK(same_bits(g.lambda, ref.lambda));
            const double work = detail::xpbd_damping_work_for_path()(g.a.data(), g.b.data(), c.data(), ns, g.x.data(),
                                                                     g.xp.data(), h, 0.25);
            CHECK(std::memcmp(&work, &work_ref, sizeof work) == 0);
        }
    }
}

TEST_CASE("every lesson run with xpbd, and a damped lattice, give the same state hash on every path") {
    test::ComputeGuard guard;
    set_threads(1);
    std::vector<std::pair<std::string, SceneSpec>> scenes;
    for (auto& l : test::golden_lessons()) {
        SceneSpec s = l.spec;
        s.integrator = IntegratorSpec{};
        s.integrator.name = "xpbd";
        s.integrator.dt = 2e-3;
        s.integrator.options["substeps"] = 4;
        scenes.emplace_back(l.id, s);
    }
    CubeParams cp;
    cp.lattice = 5;  // 216 particles, 1,940 springs, damped, hanging from its pivot
    cp.c = 0.1;
    SceneSpec lattice = make_cube(cp);
    lattice.integrator = IntegratorSpec{};
    lattice.integrator.name = "xpbd";
    lattice.integrator.dt = 1.0 / 60;
    lattice.integrator.options["substeps"] = 8;
    lattice.integrator.options["iterations"] = 4;
    lattice.integrator.options["tolerance"] = 1e-9;  // the sweep's worst correction ends the iterations
    scenes.emplace_back("lattice 5", lattice);
    for (const auto& scene : scenes) {
        const std::string& id = scene.first;  // named: CAPTURE's lambda captures it
        const auto& spec = scene.second;
        REQUIRE(set_force_path("scalar"));
        const std::string ref = test::run_hash(spec, 200);
        for (const auto& path : force_paths()) {
            REQUIRE(set_force_path(path));
            CAPTURE(id);
            CAPTURE(path);
            CHECK(test::run_hash(spec, 200) == ref);
        }
    }
}
