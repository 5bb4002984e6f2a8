// Fused updates (forces/accel.hpp: the integrators' stage updates done in the pass that forms the
// accelerations, the evaluation's dispatch decided once per step, the scatter written as runs) give
// the bits of the reference sequence of separate passes: on every lesson with its own
// integrator, RK4 and Verlet, on every force path; and eval_accel's free entries and power.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "forces/accel.hpp"
#include "forces/forces.hpp"
#include "hooke/compute.hpp"
#include "golden_lessons.hpp"
#include "support/scenes.hpp"

using namespace hooke;
namespace fs = std::filesystem;

namespace {

using test::ComputeGuard;
using test::run_hash;

bool same_bits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

}  // namespace

TEST_CASE("every lesson: fused updates give the reference's state hash with its own integrator, RK4 and Verlet, "
          "on every force path") {
    ComputeGuard guard;
    set_threads(1);
    for (const auto& l : test::golden_lessons()) {
        for (const char* integrator : {"", "rk4", "verlet"}) {
            SceneSpec spec = l.spec;
            if (*integrator) spec.integrator.name = integrator;
            // The lesson's own integrator for its golden step count (so both equal the golden
            // hash); RK4 and Verlet (on a dt tuned for another method) for 300 steps.
            const std::size_t steps = *integrator ? 300 : l.steps;
            for (const auto& path : force_paths()) {
                CAPTURE(l.id);
                CAPTURE(integrator);
                CAPTURE(path);
                REQUIRE(set_force_path(path));
                set_fused_updates(false);
                const std::string ref = run_hash(spec, steps);
                set_fused_updates(true);
                CHECK(run_hash(spec, steps) == ref);
                if (!*integrator) CHECK(ref == l.hash);
            }
        }
    }
}

TEST_CASE("eval_accel with fused updates: the free entries and the power of the reference, on every path") {
    ComputeGuard guard;
    set_threads(1);
    set_parallel_threshold(1000000000);
    // The top (a pinned vertex that 12 springs end at), an irregular damped body cut to
    // 1 .. 9 springs and in full (every SIMD tail), and a pendulum cube (pinned corner).
    std::vector<SceneSpec> scenes{make_top(TopParams{})};
    const SceneSpec irregular = make_irregular(IrregularParams{});
    for (std::size_t keep : {1, 2, 3, 4, 5, 6, 7, 9, 0}) {
        SceneSpec spec = irregular;
        if (keep) spec.springs.resize(std::min(keep, spec.springs.size()));
        scenes.push_back(spec);
    }
    scenes.push_back(parse_scene(test::read_text(test::source_dir() + "/lessons/01-cube-pendulum/scene.json")));
    for (const SceneSpec& spec : scenes) {
        const Model m = compile(spec);
        State s = initial_state(spec, m);
        for (std::size_t i = 0; i < 3 * m.n_free; ++i) s.v[i] = std::sin(1.7 * double(i) + 0.3);
        const std::size_t e = 3 * m.n_free;
        std::vector<double> ref(3 * m.n), out(3 * m.n), f(3 * m.n);
        for (const auto& path : force_paths()) {
            CAPTURE(spec.name);
            CAPTURE(m.n_springs());
            CAPTURE(path);
            REQUIRE(set_force_path(path));
            set_fused_updates(false);
            const double p_ref = eval_accel(m, s.x.data(), s.v.data(), 1e-4, ref.data());
            set_fused_updates(true);
            const double p = eval_accel(m, s.x.data(), s.v.data(), 1e-4, out.data());
            CHECK(std::memcmp(&p, &p_ref, sizeof p) == 0);
            CHECK(same_bits(out.data(), ref.data(), e));
            // The two parts by hand: the forces' free entries are eval_force's, and the pass
            // hands every free entry over exactly once, in order.
            const detail::ForcePlan plan = detail::force_plan(m);
            CHECK((plan.rows != nullptr) == (path == "avx2"));  // AVX2: kernel and scatter in one loop, as rows
            CHECK((plan.kernel == nullptr) == (path == "scalar"));
            const double pf = detail::accel_forces(plan, s.x.data(), s.v.data(), 1e-4, out.data());
            CHECK(std::memcmp(&pf, &p_ref, sizeof pf) == 0);
            Model no_gravity = m;  // eval_force adds m g; accel_forces leaves gravity to the pass
            no_gravity.terms.gravity = false;
            eval_force(no_gravity, s.x.data(), s.v.data(), 1e-4, f.data());
            CHECK(same_bits(out.data(), f.data(), e));
            std::size_t next = 0;
            bool in_order = true;
            detail::accel_pass(m, out.data(), [&](std::size_t i, double ai) {
                in_order = in_order && i == next++;
                out[i] = ai;
            });
            CHECK(in_order);
            CHECK(next == e);
            CHECK(same_bits(out.data(), ref.data(), e));
        }
    }
}
