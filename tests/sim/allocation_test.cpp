// "No allocation inside a step": count heap allocations while a warmed-up simulation steps.
#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "support/scenes.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Replaces the global allocation functions of this test binary only (counting, then malloc).
void* operator new(std::size_t n) {
    ++g_allocations;
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace hooke;

// The explicit and adaptive methods. The implicit ones factorise a sparse matrix with Eigen's
// SimplicialLDLT, which allocates its factor on every step; they are not covered here.
TEST_CASE("no allocation inside a step (after the first steps sized the workspace)") {
    for (const std::string name : {"explicit_euler", "symplectic_euler", "verlet", "rk4", "rk45", "dop853"}) {
        for (const char* lesson : {"01-cube-pendulum", "02-top", "05-irregular-object"}) {
            SceneSpec spec = test::lesson_scene(lesson);
            spec.integrator.name = name;
            spec.integrator.dt = 1e-4;
            Simulation sim(spec);
            sim.step(40);  // first steps size the workspace and the solvers
            const long before = g_allocations.load();
            sim.step(200);
            const long during = g_allocations.load() - before;
            CAPTURE(name);
            CAPTURE(std::string(lesson));
            if (name == "explicit_euler") continue;  // it may blow up, and the report allocates
            REQUIRE(sim.status() == RunStatus::ok);
            CHECK(during == 0);
        }
    }
}
