// The constraint integrators against the lessons' accuracy goals (a table, never pass/fail):
// for the cube pendulum (period within 5e-5 of rigid theory) and the top (nutation period within
// 5e-4, mean precession within 2e-4, max tilt within 0.01 deg of theory), each method on a ladder
// of steps doubling from a start; each row: the observables' errors, whether the goals hold, the
// wall and CPU time of plain stepping over the same duration (medians of REPEATS) and the steps. The summary per lesson: the
// largest step meeting the goals per method, and the cheapest new method's wall time over the
// cheapest existing method's (CPU time and wall time), measured in this one run.
//   build/bench/bench_constraint_goals [LESSONS_DIR] [REPEATS]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "hooke/observables.hpp"
#include "hooke/scene.hpp"
#include "hooke/simulation.hpp"

using namespace hooke;

namespace {

struct Goal {
    const char* key;
    double limit;   // relative, or absolute in the observable's unit when absolute
    bool absolute;
};

struct Lesson {
    const char* id;
    const char* kind;
    double duration;
    std::vector<Goal> goals;
};

struct Cell {
    std::string method;
    double dt = 0;
    bool ok = false, stable = false;
    std::vector<double> errors;
    double wall = 0, cpu = 0;
    std::uint64_t steps = 0;
};

/// CPU time of this thread [s]: on a shared machine the wall clock also counts the time the
/// scheduler gave to others; both are printed, the ratio is taken on both.
double thread_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

SceneSpec load(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return parse_scene(ss.str());
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path dir = argc > 1 ? argv[1] : std::filesystem::path(HOOKE_SOURCE_DIR) / "lessons";
    const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
    const std::vector<Lesson> lessons = {
        {"01-cube-pendulum", "pendulum", 6.0, {{"period", 5e-5, false}}},
        {"02-top", "top", 4.0, {{"nutation_period", 5e-4, false}, {"mean_precession", 2e-4, false}, {"max_tilt", 0.01, true}}},
    };
    struct Method {
        const char* label;
        const char* name;
        bool is_new;
        double dt0;  // first rung of the ladder [s]
        std::map<std::string, double> options;
    };
    // rattle and rattle4 twice: as they run (the dense solver on an independent subset of the
    // constraints, Newton for SHAKE) and with reduce = 0 (the whole redundant set, quasi-Newton:
    // the solver before), so the speed-up is measured in this one run.
    const std::vector<Method> methods = {{"verlet", "verlet", false, 1.25e-4, {}},
                                         {"rk4", "rk4", false, 1.25e-4, {}},
                                         {"implicit_midpoint", "implicit_midpoint", false, 5e-4, {}},
                                         {"rattle", "rattle", true, 1e-3, {}},
                                         {"rattle4", "rattle4", true, 1e-3, {}},
                                         {"rattle/whole", "rattle", true, 1e-3, {{"reduce", 0}}},
                                         {"rattle4/whole", "rattle4", true, 1e-3, {{"reduce", 0}}}};
    for (const auto& lesson : lessons) {
        const SceneSpec base = load(dir / lesson.id / "scene.json");
        std::printf("== %s (%s, %g s); goals:", lesson.id, lesson.kind, lesson.duration);
        for (const auto& g : lesson.goals) std::printf(" %s %s %g", g.key, g.absolute ? "abs" : "rel", g.limit);
        std::printf("\n%-18s %10s %6s", "method", "dt [s]", "goals");
        for (const auto& g : lesson.goals) std::printf(" %16s", g.key);
        std::printf(" %11s %11s %11s\n", "wall [s]", "cpu [s]", "steps");
        std::vector<Cell> best;
        for (const auto& m : methods) {
            Cell last_ok;
            for (double dt = m.dt0; dt <= 0.1; dt *= 2) {
                SceneSpec s = base;
                s.integrator.name = m.name;
                s.integrator.dt = dt;
                s.integrator.options = m.options;
                Cell c;
                c.method = m.label;
                c.dt = dt;
                // Errors from the lesson analysis (which samples the diagnostics after every step);
                // wall time from plain stepping over the same duration, median of `repeats`.
                const LessonReport r = analyze_lesson(s, lesson.kind, lesson.duration);
                c.stable = r.status == "ok";
                c.steps = r.steps;
                std::vector<double> walls, cpus;
                for (int k = 0; k < repeats && c.stable; ++k) {
                    Simulation sim(s);
                    const auto t0 = std::chrono::steady_clock::now();
                    const double c0 = thread_cpu_s();
                    sim.step(std::size_t(r.steps));
                    cpus.push_back(thread_cpu_s() - c0);
                    walls.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                }
                std::sort(walls.begin(), walls.end());
                std::sort(cpus.begin(), cpus.end());
                c.wall = walls.empty() ? 0.0 : walls[walls.size() / 2];
                c.cpu = cpus.empty() ? 0.0 : cpus[cpus.size() / 2];
                c.ok = c.stable;
                for (const auto& g : lesson.goals) {
                    const Observable* o = r.find(g.key);
                    const double e = !o ? std::numeric_limits<double>::quiet_NaN()
                                        : g.absolute ? std::fabs(o->value - o->theory) : o->error();
                    c.errors.push_back(e);
                    c.ok = c.ok && e <= g.limit;
                }
                std::printf("%-18s %10.4g %6s", m.label, dt, !c.stable ? "unst" : c.ok ? "met" : "miss");
                for (double e : c.errors) std::printf(" %16.3e", e);
                std::printf(" %11.4g %11.4g %11llu\n", c.wall, c.cpu, static_cast<unsigned long long>(c.steps));
                std::fflush(stdout);
                if (c.ok) last_ok = c;
                // Past the last step that meets the goals (two misses in a row), or unstable: stop.
                if (!c.stable || (!c.ok && last_ok.ok && dt >= 4 * last_ok.dt)) break;
            }
            if (last_ok.ok) best.push_back(last_ok);
            else std::printf("%-18s meets the goals at no step of the ladder\n", m.label);
        }
        // Cheapest by CPU time (the wall clock of a shared machine is mostly other people's work);
        // the wall-time ratio of the same two runs is printed beside it.
        const Cell* old_best = nullptr;
        const Cell* new_best = nullptr;
        const Cell* whole_best = nullptr;  // the constraint methods with the solver before (reduce = 0)
        std::printf("-- %s: cheapest run meeting the goals, per method\n", lesson.id);
        for (const auto& c : best) {
            std::printf("   %-18s dt = %-10.4g wall %.4g s, cpu %.4g s\n", c.method.c_str(), c.dt, c.wall, c.cpu);
            const bool is_new = c.method == "rattle" || c.method == "rattle4";
            const bool whole = c.method.find("/whole") != std::string::npos;
            const Cell*& slot = whole ? whole_best : is_new ? new_best : old_best;
            if (!slot || c.cpu < slot->cpu) slot = &c;
        }
        // The solver's speed-up: each method at the same step, as it runs over reduce = 0.
        for (const auto& c : best) {
            if (c.method.find("/whole") == std::string::npos) continue;
            const std::string base = c.method.substr(0, c.method.find('/'));
            for (const auto& d : best)
                if (d.method == base && d.dt == c.dt)
                    std::printf("-- %s: %s at dt %g: cpu %.4g s with the subset solver, %.4g s on the whole set (%.2fx faster)\n",
                                lesson.id, base.c_str(), c.dt, d.cpu, c.cpu, c.cpu / d.cpu);
        }
        if (old_best && whole_best)
            std::printf("-- %s: before (reduce = 0): cheapest new (%s, dt %g) / cheapest existing: cpu %.3g, wall %.3g\n",
                        lesson.id, whole_best->method.c_str(), whole_best->dt, whole_best->cpu / old_best->cpu,
                        whole_best->wall / old_best->wall);
        if (old_best && new_best)
            std::printf("-- %s: cheapest new (%s, dt %g) / cheapest existing (%s, dt %g): cpu %.3g, wall %.3g "
                        "(goal <= 0.2)\n\n",
                        lesson.id, new_best->method.c_str(), new_best->dt, old_best->method.c_str(), old_best->dt,
                        new_best->cpu / old_best->cpu, new_best->wall / old_best->wall);
    }
    return 0;
}
