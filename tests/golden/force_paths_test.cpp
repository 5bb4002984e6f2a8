// Every force path (scalar reference, SSE2, AVX2 where the CPU has it, wasm SIMD128 in the wasm
// build) and every thread count gives the same bits: each lesson's golden state hash, and forces
// equal bit for bit on scenes whose spring counts leave SIMD tails.
#include <doctest/doctest.h>

#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "forces/forces.hpp"
#include "hooke/compute.hpp"
#include "golden_lessons.hpp"
#include "support/scenes.hpp"

using namespace hooke;
namespace fs = std::filesystem;

namespace {

using test::ComputeGuard;
using test::run_hash;

bool cpu_avx2() {
#if defined(__x86_64__)
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
#else
    return false;
#endif
}

}  // namespace

TEST_CASE("the force paths this build offers: scalar first, SSE2 on x86-64, AVX2 exactly when the CPU has it") {
    ComputeGuard guard;
    const auto paths = force_paths();
    REQUIRE(!paths.empty());
    CHECK(paths.front() == "scalar");
    const auto has = [&](const char* p) { return std::find(paths.begin(), paths.end(), p) != paths.end(); };
#if defined(__x86_64__)
    CHECK(has("sse2"));
    CHECK(has("avx2") == cpu_avx2());
    CHECK(best_force_path() == (cpu_avx2() ? "avx2" : "sse2"));
#endif
#if defined(__wasm_simd128__)
    CHECK(has("simd128"));
#endif
    CHECK(set_force_path("scalar"));
    CHECK(force_path() == "scalar");
    CHECK_FALSE(set_force_path("avx512"));  // unknown: rejected, the setting stays
    CHECK(force_path() == "scalar");
    if (!has("avx2")) {
        CHECK_FALSE(set_force_path("avx2"));
        CHECK(force_path() == "scalar");
    }
    CHECK(set_force_path("auto"));
    CHECK(force_path() == best_force_path());
}

TEST_CASE("forces and dashpot power are bit-identical on every path, for every SIMD tail length") {
    ComputeGuard guard;
    // An irregular body (damped springs, random-looking geometry) given a velocity field, cut to
    // 1 .. 9 springs and in full, so every remainder modulo 2 and 4 is exercised.
    const SceneSpec full = make_irregular(IrregularParams{});
    for (std::size_t keep : {1, 2, 3, 4, 5, 6, 7, 9, 0}) {
        SceneSpec spec = full;
        if (keep) spec.springs.resize(std::min(keep, spec.springs.size()));
        const Model m = compile(spec);
        State s = initial_state(spec, m);
        for (std::size_t i = 0; i < 3 * m.n_free; ++i) s.v[i] = std::sin(1.7 * double(i) + 0.3);
        std::vector<double> ref(3 * m.n), out(3 * m.n);
        REQUIRE(set_force_path("scalar"));
        const double p_ref = eval_accel(m, s.x.data(), s.v.data(), 1e-4, ref.data());
        CHECK(p_ref > 0);  // the dashpots dissipate with this velocity field
        for (const auto& path : force_paths()) {
            CAPTURE(path);
            CAPTURE(m.n_springs());
            REQUIRE(set_force_path(path));
            for (unsigned threads : {1u, 2u, 3u}) {
                set_threads(threads);
                set_parallel_threshold(threads == 1 ? 1000000000 : 0);
                const double p = eval_accel(m, s.x.data(), s.v.data(), 1e-4, out.data());
                CHECK(std::memcmp(&p, &p_ref, sizeof p) == 0);
                CHECK(std::memcmp(out.data(), ref.data(), out.size() * sizeof(double)) == 0);
            }
        }
    }
}

TEST_CASE("every lesson gives its golden state hash on every force path") {
    ComputeGuard guard;
    set_threads(1);
    for (const auto& path : force_paths()) {
        REQUIRE(set_force_path(path));
        for (const auto& l : test::golden_lessons()) {
            CAPTURE(path);
            CAPTURE(l.id);
            CHECK(run_hash(l.spec, l.steps) == l.hash);
        }
    }
}

TEST_CASE("every lesson gives the single-threaded state hash when its forces are split over 2 or 3 threads") {
    ComputeGuard guard;
    // Single-threaded runs match the goldens (above); threaded ones must match those bit for bit.
    // 100 steps (the stability lesson blows up and is rewound within them); every thread
    // dispatch of these tiny models costs a wake-up, so only two combinations are run here.
    set_threads(1);
    std::vector<std::string> ref;
    for (const auto& l : test::golden_lessons()) ref.push_back(run_hash(l.spec, 100));
    set_parallel_threshold(0);  // thread even the small lessons
    for (const auto& combo : {std::pair<std::string, unsigned>{"scalar", 2u}, {best_force_path(), 3u}}) {
        // Named variables rather than a structured binding: CAPTURE's lambda captures them, which
        // clang 14 rejects for structured bindings.
        const std::string& path = combo.first;
        const unsigned threads = combo.second;
        REQUIRE(set_force_path(path));
        {
            set_threads(threads);
            const auto all = test::golden_lessons();
            for (std::size_t i = 0; i < all.size(); ++i) {
                CAPTURE(path);
                CAPTURE(threads);
                CAPTURE(all[i].id);
                CHECK(run_hash(all[i].spec, 100) == ref[i]);
            }
        }
    }
}

TEST_CASE("a lattice above the thread threshold: the state hash does not depend on the path or thread count") {
    ComputeGuard guard;
    CubeParams cp;
    cp.lattice = 12;  // 2,197 particles, 25,428 springs (above the default threshold), damped
    cp.k = 100;  // stable at this dt (h omega_max well inside RK4 and Verlet limits)
    cp.c = 0.01;
    cp.dt = 1e-4;
    for (const char* integrator : {"rk4", "verlet"}) {
        SceneSpec spec = make_cube(cp);
        spec.integrator.name = integrator;
        const Model m = compile(spec);
        REQUIRE(m.n_springs() >= parallel_threshold());
        REQUIRE(set_force_path("scalar"));
        set_threads(1);
        CHECK(threads_for(m) == 1);
        const std::string ref = run_hash(spec, 30);
        for (const auto& path : force_paths()) {
            REQUIRE(set_force_path(path));
            for (unsigned threads : {1u, 2u, 4u}) {
                set_threads(threads);
                CHECK(threads_for(m) == (threads_available() ? threads : 1u));
                CAPTURE(integrator);
                CAPTURE(path);
                CAPTURE(threads);
                CHECK(run_hash(spec, 30) == ref);
            }
        }
    }
}

TEST_CASE("above one power block: forces and dashpot power equal on every path and thread count, in any spring order") {
    ComputeGuard guard;
    // 38,066 damped springs (3 blocks of the power sum), once in the lattice's order and once
    // shuffled (every thread then computes springs of every block and many springs of two
    // threads' particles), given a velocity field.
    CubeParams cp;
    cp.lattice = 14;
    cp.c = 0.5;
    SceneSpec spec = make_cube(cp);
    for (const bool shuffled : {false, true}) {
        CAPTURE(shuffled);
        if (shuffled) {
            std::uint64_t r = 88172645463325252ull;  // xorshift: a fixed permutation
            for (std::size_t i = spec.springs.size() - 1; i > 0; --i) {
                r ^= r << 13, r ^= r >> 7, r ^= r << 17;
                std::swap(spec.springs[i], spec.springs[r % (i + 1)]);
            }
        }
        const Model m = compile(spec);
        REQUIRE(m.n_springs() > 2 * 16384);
        State s = initial_state(spec, m);
        for (std::size_t i = 0; i < 3 * m.n_free; ++i) s.v[i] = std::sin(1.3 * double(i) + 0.2);
        // The power as defined: (c rv) rv per spring, summed in spring order within blocks of
        // 16,384 springs from +0, then the block sums in order.
        double expected = 0, block = 0;
        for (std::size_t k = 0; k < m.n_springs(); ++k) {
            const std::size_t i = 3 * std::size_t(m.spring_a[k]), j = 3 * std::size_t(m.spring_b[k]);
            const double ux = s.x[j] - s.x[i], uy = s.x[j + 1] - s.x[i + 1], uz = s.x[j + 2] - s.x[i + 2];
            const double inv = 1.0 / std::sqrt(ux * ux + uy * uy + uz * uz);
            const double rv =
                ((s.v[j] - s.v[i]) * ux + (s.v[j + 1] - s.v[i + 1]) * uy + (s.v[j + 2] - s.v[i + 2]) * uz) * inv;
            block += (m.spring_c[k] * rv) * rv;
            if ((k + 1) % 16384 == 0) expected += block, block = 0;
        }
        expected += block;
        std::vector<double> ref(3 * m.n), out(3 * m.n);
        REQUIRE(set_force_path("scalar"));
        set_threads(1);
        set_parallel_threshold(1000000000);
        const double p_ref = eval_accel(m, s.x.data(), s.v.data(), 1e-4, ref.data());
        CHECK(std::memcmp(&p_ref, &expected, sizeof p_ref) == 0);
        for (const auto& path : force_paths()) {
            REQUIRE(set_force_path(path));
            for (unsigned threads : {1u, 2u, 3u, 4u}) {
                CAPTURE(path);
                CAPTURE(threads);
                set_threads(threads);
                set_parallel_threshold(threads == 1 ? 1000000000 : 0);
                std::fill(out.begin(), out.end(), std::nan(""));
                const double p = eval_accel(m, s.x.data(), s.v.data(), 1e-4, out.data());
                CHECK(std::memcmp(&p, &p_ref, sizeof p) == 0);
                CHECK(std::memcmp(out.data(), ref.data(), out.size() * sizeof(double)) == 0);
                // twice: the rows left by one evaluation do not leak into the next
                const double p2 = eval_accel(m, s.x.data(), s.v.data(), 1e-4, out.data());
                CHECK(std::memcmp(&p2, &p_ref, sizeof p2) == 0);
                CHECK(std::memcmp(out.data(), ref.data(), out.size() * sizeof(double)) == 0);
            }
        }
    }
}
