// The largest lattice xpbd keeps in real time natively (60 frames per wall second, one step of
// dt = 1/60 s per frame, `substeps` substeps of one iteration each), beside RK4 at dt = 5e-4 s
// (2,000 steps per wall second), and each one's position error against the DOP853 reference of
// the same spring model. A table, never pass/fail. Both run on one thread, timed by that thread's
// CPU time (CLOCK_THREAD_CPUTIME_ID): on a shared machine the wall clock counts other processes'
// time too; on an idle core the two agree.
//   build/bench_xpbd_lattice [SUBSTEPS] [HORIZON_S]     (defaults 8 and 0.25)
// The lattice is bench/wasm_bench.cjs's: (n+1)^3 particles of 0.1 kg, spacing 0.1 m, 13
// neighbours (edges, face and body diagonals), k = 1e4, c = 0.1, top face pinned, gravity.
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "hooke/auto_select.hpp"
#include "lattice.hpp"
#include "hooke/compute.hpp"
#include "hooke/integrator.hpp"
#include "hooke/model.hpp"

using namespace hooke;

namespace {
using bench::hanging_lattice;

double cpu_now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// Steps per CPU second of this thread: the fastest of a few batches of about 0.2 s.
double steps_per_second(const SceneSpec& spec, const IntegratorSpec& is) {
    const Model m = compile(spec);
    State s = initial_state(spec, m);
    auto integ = make_integrator(is.name, is);
    Workspace ws;
    advance(m, s, ws, *integ, is.dt);
    double best = 0;
    for (int r = 0; r < 3; ++r) {
        int steps = 0;
        const double t0 = cpu_now();
        double el = 0;
        while (el < 0.2) {
            advance(m, s, ws, *integ, is.dt);
            ++steps;
            el = cpu_now() - t0;
        }
        best = std::max(best, steps / el);
    }
    return best;
}
}  // namespace

int main(int argc, char** argv) {
    set_threads(1);
    const int substeps = argc > 1 ? std::atoi(argv[1]) : 8;
    const double horizon = argc > 2 ? std::atof(argv[2]) : 0.25;
    IntegratorSpec xp;
    xp.name = "xpbd";
    xp.dt = 1.0 / 60;
    xp.options = {{"substeps", double(substeps)}};
    IntegratorSpec rk;
    rk.name = "rk4";
    rk.dt = 5e-4;
    std::printf("## Largest lattice in real time, native, one thread (steps per CPU second): xpbd (dt = 1/60 s, %d substeps) and RK4 (dt = 5e-4 s)\n\n", substeps);
    std::printf("| method | n | particles | springs | steps/s | real-time factor |\n|---|---|---|---|---|---|\n");
    int best_x = 0, best_r = 0;
    for (const auto& [is, need] : {std::pair{xp, 60.0}, std::pair{rk, 2000.0}}) {
        int& best = is.name == "xpbd" ? best_x : best_r;
        for (int n = 4; n <= 44; n += (n < 16 ? 2 : 4)) {
            const SceneSpec spec = hanging_lattice(n);
            const double sps = steps_per_second(spec, is);
            std::printf("| %s | %d | %zu | %zu | %.1f | %.2f |\n", is.name.c_str(), n, spec.particles.size(),
                        spec.springs.size(), sps, sps / need);
            std::fflush(stdout);
            if (sps < need) break;
            best = n;
        }
    }
    std::printf("\n## Error against the DOP853 reference (rtol = atol = 1e-12) over %.3g s, largest real-time lattices\n\n", horizon);
    std::printf("| method | n | springs | max particle error [m] | work per simulated s |\n|---|---|---|---|---|\n");
    AutoOptions o;
    o.horizon = horizon;
    o.samples = 5;
    o.target = 1;
    for (int n : {best_r, best_x}) {
        if (n == 0) continue;
        const SceneSpec spec = hanging_lattice(n);
        AutoReference ref(spec, o);
        for (const IntegratorSpec& is : {xp, rk}) {
            IntegratorSpec run = is;
            // xpbd's frames of 1/60 s do not divide the horizon: the study's runner shortens the
            // last step before each sample, which is fine for a fixed-step error measurement.
            const AutoPilot p = ref.measure(run);
            std::printf("| %s | %d | %zu | %.3g | %.3g |\n", is.name.c_str(), n, spec.springs.size(), p.error, p.work_per_second);
            std::fflush(stdout);
        }
    }
    return 0;
}
