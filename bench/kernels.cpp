// Force-kernel benchmark: ns per spring evaluation by kernel path (scalar, SSE2, AVX2 / wasm
// SIMD128) and thread count, and steps/s of the top and the cube with RK4 and Verlet against the
// plain C++ peer (bench/peers/plain_top.cpp). Every variant is measured in the same run, the
// variants interleaved round after round, and the best round kept (the machine may be shared).
// Prints markdown tables; timings never decide a test.
//   bench_kernels [--quick] [--max-springs N] [--rounds R] [--steps-only] [--loop top|cube STEPS [INTEGRATOR]]
// --loop takes that many steps of the top or the cube (RK4 unless named) and prints only the time
// (a target for perf record or valgrind).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "forces/forces.hpp"
#include "hooke/compute.hpp"
#include "hooke/generators.hpp"
#include "hooke/simulation.hpp"
#include "peers/plain_top.hpp"
#include "timing.hpp"

using namespace hooke;

namespace {

using bench::now_s;

/// Seconds per call of fn: the fastest batch of calls (each batch about 50 us) seen during `slice`
/// seconds, and at least 40 calls' time (bench/timing.hpp).
double time_per_call(const std::function<void()>& fn, double slice) { return bench::time_per_call(fn, slice, 50e-6, 40); }

struct Variant {
    std::string name;
    std::string path;
    unsigned threads;
};

SceneSpec lattice_of(int L) {
    CubeParams cp;
    cp.lattice = L;
    return make_cube(cp);
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false, steps_only = false;  // --steps-only: the steps/s table alone
    std::size_t loop_steps = 0;
    std::string loop_model, loop_integrator = "rk4";
    std::size_t max_springs = 1100000;
    int rounds = 7;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick")) quick = true;
        else if (!std::strcmp(argv[i], "--max-springs") && i + 1 < argc) max_springs = std::stoul(argv[++i]);
        else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc) rounds = std::stoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--steps-only")) steps_only = true;
        else if (!std::strcmp(argv[i], "--loop") && i + 2 < argc) {
            loop_model = argv[++i];
            loop_steps = std::stoul(argv[++i]);
            if (i + 1 < argc && argv[i + 1][0] != '-') loop_integrator = argv[++i];
        }
    }
    if (quick) rounds = 3;
    const double slice = quick ? 0.02 : 0.06;
    const std::string saved_path = force_path();

    if (loop_steps > 0) {
        const SceneSpec spec = loop_model == "cube" ? make_cube(CubeParams{}) : make_top(TopParams{});
        const Model model = compile(spec);
        State s = initial_state(spec, model);
        Workspace ws;
        auto integ = make_integrator(loop_integrator, spec.integrator);
        const double t0 = now_s();
        for (std::size_t i = 0; i < loop_steps; ++i) advance(model, s, ws, *integ, spec.integrator.dt);
        const double t = now_s() - t0;
        std::printf("%zu %s steps of the %s in %.4g s: %.4g steps/s (fused updates %s, path %s)\n", loop_steps,
                    loop_integrator.c_str(), loop_model.c_str(), t, double(loop_steps) / t, fused_updates() ? "on" : "off",
                    force_path().c_str());
        return 0;
    }

    std::vector<Variant> variants;
    for (const auto& p : force_paths()) variants.push_back({p, p, 1});
    if (threads_available()) variants.push_back({best_force_path() + ", 2 threads", best_force_path(), 2});

    if (!steps_only) {
        std::printf("## ns per spring evaluation (eval_accel on a damped lattice cube; best of %d interleaved rounds)\n\n",
                    rounds);
        std::printf("| cells/edge | springs |");
        for (const auto& v : variants) std::printf(" %s |", v.name.c_str());
        std::printf(" scalar / %s |", best_force_path().c_str());
        if (threads_available()) std::printf(" 1 / 2 threads |");
        std::printf("\n|---|---|");
        for (std::size_t i = 0; i < variants.size() + 1 + (threads_available() ? 1 : 0); ++i) std::printf("---|");
        std::printf("\n");
        for (int L : {2, 4, 9, 19, 42}) {
            const SceneSpec spec = lattice_of(L);
            if (spec.springs.size() > max_springs) break;
            const Model m = compile(spec);
            State s = initial_state(spec, m);
            for (std::size_t i = 0; i < 3 * m.n_free; ++i) s.v[i] = 1e-3 * std::sin(double(i));
            std::vector<double> a(3 * m.n);
            std::vector<double> best(variants.size(), 1e30);
            for (int r = 0; r < rounds; ++r)
                for (std::size_t k = 0; k < variants.size(); ++k) {
                    set_force_path(variants[k].path);
                    set_threads(variants[k].threads);
                    set_parallel_threshold(variants[k].threads > 1 ? 0 : std::size_t(-1));
                    const double t = time_per_call([&] { eval_accel(m, s.x.data(), s.v.data(), 1e-4, a.data()); }, slice);
                    best[k] = std::min(best[k], t / double(m.n_springs()) * 1e9);
                }
            std::printf("| %d | %zu |", L, m.n_springs());
            for (double b : best) std::printf(" %.3f |", b);
            std::size_t ib = 0;
            for (std::size_t k = 0; k < variants.size(); ++k)
                if (variants[k].threads == 1 && variants[k].path == best_force_path()) ib = k;
            std::printf(" %.2fx |", best[0] / best[ib]);
            if (threads_available()) std::printf(" %.2fx |", best[ib] / best.back());
            std::printf("\n");
            std::fflush(stdout);
        }
        set_threads(0);
        set_parallel_threshold(20000);
        set_force_path(saved_path);
    }

    std::printf("\n## Steps per second, one core: hooke (scalar reference and %s) vs the plain C++ peer\n\n",
                best_force_path().c_str());
    std::printf("The peer (bench/peers/plain_top.cpp) is the same top written as a student would: AoS particles,\n"
                "one function per step, `-O2`. Same scene, same dt, same steps; best of %d interleaved rounds.\n\n",
                rounds);
    std::printf("\"unfused\" is the reference sequence of separate force, acceleration and stage-update passes\n"
                "(set_fused_updates(false)), the same bits as the fused default, measured in the same rounds.\n\n");
    std::printf("| model | springs | integrator | peer | hooke scalar | hooke %s unfused | hooke %s | unfused / peer | "
                "%s / peer | fused / unfused speed |\n|---|---|---|---|---|---|---|---|---|---|\n",
                best_force_path().c_str(), best_force_path().c_str(), best_force_path().c_str());
    TopParams tp;
    const SceneSpec top = make_top(tp);
    CubeParams cp;
    const SceneSpec cube = make_cube(cp);
    struct Case {
        const char* name;
        const SceneSpec* spec;
        const char* integrator;
        bool peer;
    };
    for (const Case c : {Case{"top", &top, "rk4", true}, Case{"top", &top, "verlet", true}, Case{"cube", &cube, "rk4", true},
                         Case{"cube", &cube, "verlet", true}}) {
        SceneSpec spec = *c.spec;
        spec.integrator.name = c.integrator;
        const Model model = compile(spec);
        const double h = spec.integrator.dt;
        constexpr int kSteps = 200;
        double b_peer = 1e30, b_scalar = 1e30, b_best = 1e30, b_unfused = 1e30;
        peer::PlainModel pm = peer::from_scene(spec);
        const bool rk4 = std::string(c.integrator) == "rk4";
        for (int r = 0; r < rounds; ++r) {
            b_peer = std::min(b_peer, time_per_call([&] {
                                 for (int i = 0; i < kSteps; ++i) rk4 ? peer::step_rk4(pm, h) : peer::step_verlet(pm, h);
                             }, slice));
            for (int which = 0; which < 3; ++which) {  // scalar, best path fused, best path unfused
                set_force_path(which == 0 ? "scalar" : best_force_path());
                set_fused_updates(which != 2);
                State s = initial_state(spec, model);
                Workspace ws;
                auto integ = make_integrator(c.integrator, spec.integrator);
                const double t = time_per_call([&] {
                    for (int i = 0; i < kSteps; ++i) advance(model, s, ws, *integ, h);
                }, slice);
                double& best = which == 0 ? b_scalar : which == 1 ? b_best : b_unfused;
                best = std::min(best, t);
            }
            set_fused_updates(true);
        }
        std::printf("| %s | %zu | %s | %.4g | %.4g | %.4g | %.4g | %.2fx | %.2fx | %.2fx |\n", c.name, model.n_springs(),
                    c.integrator, kSteps / b_peer, kSteps / b_scalar, kSteps / b_unfused, kSteps / b_best,
                    b_peer / b_unfused, b_peer / b_best, b_unfused / b_best);
        std::fflush(stdout);
    }
    set_force_path(saved_path);

    if (steps_only) return 0;

    // Real-time capacity: the largest lattice whose steps keep up with the wall clock at
    // dt = 5e-4 s (2,000 steps/s), the same block as bench/wasm_bench.cjs (spacing 0.1 m, 0.1 kg
    // per particle, k = 1e4 N/m, c = 0.1 kg/s, top face not pinned: the cube's corner is).
    std::printf("\n## Largest lattice in real time at dt = 5e-4 s (2,000 steps/s), native\n\n");
    std::printf("| kernel | threads | integrator | cells/edge | springs | steps/s |\n|---|---|---|---|---|---|\n");
    struct Config {
        std::string path;
        unsigned threads;
    };
    std::vector<Config> configs{{"scalar", 1}, {best_force_path(), 1}};
    if (threads_available()) configs.push_back({best_force_path(), 2});
    for (const char* integrator : {"rk4", "verlet"}) {
        for (const Config& cfg : configs) {
            set_force_path(cfg.path);
            set_threads(cfg.threads);
            set_parallel_threshold(cfg.threads > 1 ? 20000 : std::size_t(-1));  // the default rule
            int best_L = 0;
            std::size_t best_springs = 0;
            double best_rate = 0;
            for (int L = 4; L <= (quick ? 16 : 40); L += (L < 16 ? 2 : 4)) {
                CubeParams lp;
                lp.lattice = L;
                lp.size = 0.1 * L;
                lp.mass = 0.1 * std::pow(L + 1, 3);
                lp.k = 1e4;
                lp.c = 0.1;
                lp.dt = 5e-4;
                SceneSpec spec = make_cube(lp);
                spec.integrator.name = integrator;
                const Model model = compile(spec);
                State st = initial_state(spec, model);
                Workspace ws;
                auto integ = make_integrator(integrator, spec.integrator);
                double t = 1e30;
                for (int r = 0; r < 3; ++r)
                    t = std::min(t, time_per_call([&] { advance(model, st, ws, *integ, 5e-4); }, slice));
                if (1.0 / t < 2000) break;
                best_L = L;
                best_springs = model.n_springs();
                best_rate = 1.0 / t;
            }
            std::printf("| %s | %u | %s | %d | %zu | %.0f |\n", cfg.path.c_str(), cfg.threads, integrator, best_L, best_springs,
                        best_rate);
            std::fflush(stdout);
        }
    }
    set_threads(0);
    set_parallel_threshold(20000);
    set_force_path(saved_path);
    return 0;
}
