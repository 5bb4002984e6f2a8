// The threaded force evaluation against one thread: ns per spring of the acceleration forces
// (detail::accel_forces, what RK4 and Verlet call) on damped lattice cubes of 3e3 to 1e6 springs,
// for one thread (the AVX2 rows kernel where the CPU has it), two threads on the rows kernel (the
// default) and two threads on the earlier split (SIMD kernel into per-spring arrays, then a gather
// through the incidence), interleaved round after round in one run, the fastest batch kept. Beside
// them: the pool's round trip (an empty job on 2 threads: wake-up and barrier) and the load average
// before and after. Markdown; timings never decide a test.
//   bench_threads [--quick] [--rounds R] [--max-springs N]
//   bench_threads --eval L THREADS rows|split SECONDS   (one variant in a loop: a target for perf)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "forces/accel.hpp"
#include "forces/forces.hpp"
#include "forces/parallel.hpp"
#include "hooke/compute.hpp"
#include "hooke/generators.hpp"
#include "hooke/simulation.hpp"
#include "timing.hpp"

using namespace hooke;

namespace {

using bench::now_s;

/// Seconds per call: the fastest batch (each about 200 us or one call) seen during `slice` seconds.
double time_per_call(const std::function<void()>& fn, double slice) { return bench::time_per_call(fn, slice, 200e-6, 30); }

struct Lattice {
    Model model;
    State state;
};

Lattice lattice(int L) {
    CubeParams cp;
    cp.lattice = L;
    const SceneSpec spec = make_cube(cp);
    Lattice out{compile(spec), {}};
    out.state = initial_state(spec, out.model);
    for (std::size_t i = 0; i < 3 * out.model.n_free; ++i) out.state.v[i] = 1e-3 * std::sin(double(i));
    return out;
}

/// The plan of a variant: threads, and the earlier split (no rows kernel) when `split`.
detail::ForcePlan plan_of(const Model& m, unsigned threads, bool split) {
    set_threads(threads);
    set_parallel_threshold(threads > 1 ? 0 : std::size_t(-1));
    detail::ForcePlan P = detail::force_plan(m);
    if (split) P.rows = nullptr;
    return P;
}

void empty_job(void*, unsigned, unsigned) {}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    int rounds = 5;
    std::size_t max_springs = 1100000;
    int eval_L = 0;
    unsigned eval_threads = 1;
    bool eval_split = false;
    double eval_seconds = 5;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick")) quick = true;
        else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--max-springs") && i + 1 < argc) max_springs = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--eval") && i + 4 < argc) {
            eval_L = std::stoi(argv[++i]);
            eval_threads = unsigned(std::stoul(argv[++i]));
            eval_split = !std::strcmp(argv[++i], "split");
            eval_seconds = std::stod(argv[++i]);
        }
    }
    if (quick) rounds = 3;
    const double slice = quick ? 0.05 : 0.15;

    if (eval_L > 0) {
        Lattice lat = lattice(eval_L);
        const Model& m = lat.model;
        std::vector<double> f(3 * m.n);
        const detail::ForcePlan P = plan_of(m, eval_threads, eval_split);
        std::size_t calls = 0;
        const double t0 = now_s();
        while (now_s() - t0 < eval_seconds) {
            detail::accel_forces(P, lat.state.x.data(), lat.state.v.data(), 1e-4, f.data());
            ++calls;
        }
        const double t = now_s() - t0;
        std::printf("%zu springs, %u threads (%s): %zu evaluations, %.3f ns per spring (mean)\n", m.n_springs(),
                    eval_threads, eval_split ? "split" : (P.rows ? "rows" : "no rows kernel"), calls,
                    t / double(calls) / double(m.n_springs()) * 1e9);
        return 0;
    }

    std::printf("## Threads: ns per spring of the acceleration forces, 1 and 2 threads (best of %d interleaved rounds)\n\n",
                rounds);
    std::printf("Load average before: %s (%u hardware threads).\n\n", bench::loadavg().c_str(),
                std::thread::hardware_concurrency());
    {
        detail::WorkerPool pool;
        double best = 1e30;
        for (int r = 0; r < rounds; ++r)
            best = std::min(best, time_per_call([&] { pool.run(2, &empty_job, nullptr); }, slice));
        std::printf("Pool round trip (an empty job on 2 threads: wake the worker, wait for it): %.2f us.\n\n", best * 1e6);
    }
    std::printf("| cells/edge | particles | springs | 1 thread | 2 threads, rows (default) | 2 threads, earlier split | "
                "1 / 2 threads (rows) | 1 / 2 threads (split) |\n|---|---|---|---|---|---|---|---|\n");
    for (int L : {6, 9, 12, 15, 19, 27, 42}) {
        Lattice lat = lattice(L);
        const Model& m = lat.model;
        if (m.n_springs() > max_springs) break;
        std::vector<double> f(3 * m.n);
        double best[3] = {1e30, 1e30, 1e30};
        for (int r = 0; r < rounds; ++r)
            for (int k = 0; k < 3; ++k) {
                const detail::ForcePlan P = plan_of(m, k == 0 ? 1 : 2, k == 2);
                const double t = time_per_call(
                    [&] { detail::accel_forces(P, lat.state.x.data(), lat.state.v.data(), 1e-4, f.data()); }, slice);
                best[k] = std::min(best[k], t / double(m.n_springs()) * 1e9);
            }
        std::printf("| %d | %zu | %zu | %.3f | %.3f | %.3f | %.2fx | %.2fx |\n", L, m.n, m.n_springs(), best[0], best[1],
                    best[2], best[0] / best[1], best[0] / best[2]);
        std::fflush(stdout);
    }
    set_threads(0);
    set_parallel_threshold(20000);
    std::printf("\nLoad average after: %s.\n", bench::loadavg().c_str());
    return 0;
}
