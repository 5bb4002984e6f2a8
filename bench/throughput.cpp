// Throughput benchmark: steps per second of every lesson with every integrator, ns per
// spring evaluation, and a scaling run on generated lattices (1e2 .. 1e6 springs). Prints tables;
// timings never decide a test. Usage: bench_throughput [--quick] [--lessons DIR]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <stdexcept>
#include <vector>

#include "forces/forces.hpp"
#include "hooke/generators.hpp"
#include "hooke/simulation.hpp"

using namespace hooke;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Steps per second of the bare integrator loop (advance(): step + barrier), median of 5 runs of
/// at least `min_time` seconds each.
double steps_per_second(const SceneSpec& spec, const std::string& integrator, double min_time) {
    const Model model = compile(spec);
    std::vector<double> rates;
    for (int rep = 0; rep < 5; ++rep) {
        State s = initial_state(spec, model);
        Workspace ws;
        auto integ = make_integrator(integrator, spec.integrator);
        const double h = spec.integrator.dt;
        std::uint64_t n = 0;
        const auto t0 = Clock::now();
        double el = 0;
        try {
            do {
                for (int i = 0; i < 256; ++i) advance(model, s, ws, *integ, h);
                n += 256;
                el = seconds_since(t0);
            } while (el < min_time);
        } catch (const std::runtime_error&) {  // e.g. Newton without convergence: report as unstable
            return std::nan("");
        }
        if (!std::isfinite(s.x[0])) return std::nan("");
        rates.push_back(double(n) / el);
    }
    std::sort(rates.begin(), rates.end());
    return rates[2];
}

/// Same through Simulation::step (with the blow-up monitor), for the monitor's overhead.
double monitored_steps_per_second(const SceneSpec& spec, double min_time) {
    std::vector<double> rates;
    for (int rep = 0; rep < 5; ++rep) {
        Simulation sim(spec);
        std::uint64_t n = 0;
        const auto t0 = Clock::now();
        double el = 0;
        do {
            sim.step(256);
            n += 256;
            el = seconds_since(t0);
        } while (el < min_time && !sim.blowup());
        rates.push_back(double(n) / el);
    }
    std::sort(rates.begin(), rates.end());
    return rates[2];
}

/// ns per spring per force evaluation (eval_accel on the scene's initial state).
double ns_per_spring(const SceneSpec& spec, double min_time) {
    const Model model = compile(spec);
    State s = initial_state(spec, model);
    std::vector<double> a(3 * model.n);
    std::vector<double> best;
    for (int rep = 0; rep < 5; ++rep) {
        std::uint64_t n = 0;
        double sink = 0;
        const auto t0 = Clock::now();
        double el = 0;
        do {
            for (int i = 0; i < 16; ++i) sink += eval_accel(model, s.x.data(), s.v.data(), 1e-4, a.data());
            n += 16;
            el = seconds_since(t0);
        } while (el < min_time);
        if (sink == 12345.678) std::printf(" ");  // keep the loop
        best.push_back(el / double(n) / double(model.n_springs()) * 1e9);
    }
    std::sort(best.begin(), best.end());
    return best[2];
}

std::string read_file(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    std::filesystem::path lessons = std::filesystem::path(HOOKE_SOURCE_DIR) / "lessons";
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick")) quick = true;
        else if (!std::strcmp(argv[i], "--lessons") && i + 1 < argc) lessons = argv[++i];
    }
    const double t_min = quick ? 0.05 : 0.3;

    std::printf("## Steps per second, one core (median of 5; advance() = integrator step + barrier)\n\n");
    std::vector<std::filesystem::path> dirs;
    for (const auto& e : std::filesystem::directory_iterator(lessons))
        if (std::filesystem::exists(e.path() / "scene.json")) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    const std::vector<std::string> names = integrator_names();
    std::printf("| lesson | springs |");
    for (const auto& n : names) std::printf(" %s |", n.c_str());
    std::printf(" rk4 + monitor |\n|---|---|");
    for (std::size_t i = 0; i <= names.size(); ++i) std::printf("---|");
    std::printf("\n");
    for (const auto& d : dirs) {
        const SceneSpec spec = parse_scene(read_file(d / "scene.json"));
        std::printf("| %s | %zu |", d.filename().c_str(), spec.springs.size());
        for (const auto& n : names) {
            SceneSpec s = spec;
            s.integrator.name = n;
            const double r = steps_per_second(s, n, t_min / 3);
            if (std::isnan(r)) std::printf(" unstable |");
            else std::printf(" %.3g |", r);
            std::fflush(stdout);
        }
        SceneSpec s = spec;
        s.integrator.name = "rk4";
        std::printf(" %.3g |\n", monitored_steps_per_second(s, t_min / 3));
    }

    std::printf("\n## Cost per spring evaluation vs model size (RK4 force function, lattice cubes)\n\n");
    std::printf("| cells/edge | particles | springs | ns per spring eval | ratio to smallest |\n|---|---|---|---|---|\n");
    const std::vector<int> lattices = quick ? std::vector<int>{2, 5, 11} : std::vector<int>{2, 5, 11, 24, 42};
    double base = 0;
    for (int L : lattices) {
        CubeParams cp;
        cp.lattice = L;
        const SceneSpec spec = make_cube(cp);
        const double ns = ns_per_spring(spec, t_min);
        if (base == 0) base = ns;
        std::printf("| %d | %zu | %zu | %.3f | %.2f |\n", L, spec.particles.size(), spec.springs.size(), ns, ns / base);
        std::fflush(stdout);
    }

    std::printf("\n## Model only what the scene requires: cost of each force term when present\n\n");
    std::printf("compile() keeps only the terms a scene has; an absent term runs no code at all.\n\n");
    TopParams tp;
    const SceneSpec plain = make_top(tp);
    SceneSpec damped = plain;
    for (auto& sp : damped.springs) sp.c = 1e-9;  // dashpots present (negligible force, full arithmetic)
    SceneSpec with_floor = plain;
    PlaneSpec far;
    far.point = {0, 0, -100};  // a floor that is never reached: only its distance test runs
    with_floor.planes.push_back(far);
    const double r0 = steps_per_second(plain, "rk4", t_min), r1 = steps_per_second(damped, "rk4", t_min),
                 r2 = steps_per_second(with_floor, "rk4", t_min);
    std::printf("| top, RK4 | steps/s | time ratio |\n|---|---|---|\n");
    std::printf("| springs + gravity (the lesson) | %.4g | 1.00 |\n", r0);
    std::printf("| + dashpots on every spring | %.4g | %.2f |\n", r1, r0 / r1);
    std::printf("| + a floor plane never reached | %.4g | %.2f |\n", r2, r0 / r2);
    return 0;
}
