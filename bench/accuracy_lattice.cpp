// Implicit Euler on lattice cubes from 1e2 to ~1e6 springs (a table, never pass/fail): time per
// step, conjugate-gradient iterations per step (the solver switches from sparse LDLT to Jacobi-CG
// above 1000 unknowns), and for comparison RK4's time per step.
//   build/bench_accuracy_lattice [MAX_LATTICE]     (default 44: about 1e6 springs)
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "hooke/generators.hpp"
#include "hooke/integrator.hpp"
#include "hooke/model.hpp"

using namespace hooke;

namespace {
double time_steps(const Model& m, State s, const char* name, double dt, int steps, double* iters) {
    auto integ = make_integrator(name);
    Workspace ws;
    std::uint64_t it = 0;
    advance(m, s, ws, *integ, dt);  // warm-up: sizes the buffers and the pattern
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < steps; ++i) it += std::uint64_t(advance(m, s, ws, *integ, dt).solver_iterations);
    if (iters) *iters = double(it) / steps;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps;
}
}  // namespace

int main(int argc, char** argv) {
    const int max_lattice = argc > 1 ? std::atoi(argv[1]) : 44;
    std::printf("%8s %10s %10s %8s %16s %14s %16s %18s\n", "lattice", "particles", "springs", "solver",
                "implicit s/step", "CG iters/step", "RK4 s/step", "implicit ns/spring");
    for (int l : {1, 2, 4, 8, 16, 22, 32, 44}) {
        if (l > max_lattice) break;
        CubeParams p;
        p.lattice = l;
        const SceneSpec spec = make_cube(p);
        const Model m = compile(spec);
        const State s = initial_state(spec, m);
        const int steps = m.n_springs() > 200000 ? 2 : (m.n_springs() > 20000 ? 5 : 50);
        const double dt = 5e-4;
        double iters = 0;
        const double ti = time_steps(m, s, "implicit_euler", dt, steps, &iters);
        const double tr = time_steps(m, s, "rk4", 1e-5, steps, nullptr);
        std::printf("%8d %10zu %10zu %8s %16.3e %14.1f %16.3e %18.1f\n", l, m.n, m.n_springs(),
                    3 * m.n_free <= 1000 ? "LDLT" : "CG", ti, iters, tr, ti / double(m.n_springs()) * 1e9);
        std::fflush(stdout);
    }
    return 0;
}
