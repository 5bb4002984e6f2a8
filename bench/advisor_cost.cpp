// What the stability advisor costs on `hooke generate cube --lattice N` (the load-time advice
// with pilots, as `hooke info` and the page's load run it): seconds, the work it counts (spring
// evaluations, core/diagnostics/advisor.cpp), the budget, and which methods' pilots the budget
// cut short; then the calibration of the work unit: the measured cost of one sparse LDLT solve of
// an implicit pilot step next to one spring evaluation, against the advisor's estimate of it.
// Then the re-linearisations during play: 10,000 Verlet steps of a hanging lattice with the
// advice followed and without. A table, never pass/fail. Timed by this thread's CPU time (the machine is shared).
//   build/bench_advisor_cost [N ...]     (default 2 4 6 8 12)
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "forces/forces.hpp"
#include "diagnostics/advisor_work.hpp"
#include "forces/jacobian.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/model.hpp"
#include "hooke/scene.hpp"
#include "hooke/simulation.hpp"
#include "lattice.hpp"

using namespace hooke;

namespace {
double cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

SceneSpec cube(int n) { return generate("cube", {{"lattice", std::to_string(n)}}); }

/// The hanging lattice (bench/lattice.hpp) under Verlet at dt = 5e-4 s: it sags and rings, so the
/// advice is re-linearised during play.
SceneSpec hanging(int n) {
    SceneSpec s = bench::hanging_lattice(n);
    s.integrator.name = "verlet";
    s.integrator.dt = 5e-4;
    return s;
}
}  // namespace

int main(int argc, char** argv) {
    std::vector<int> sizes;
    for (int i = 1; i < argc; ++i) sizes.push_back(std::atoi(argv[i]));
    if (sizes.empty()) sizes = {2, 4, 6, 8, 12};

    std::printf("advise with pilots on hooke generate cube --lattice N (CPU time of this thread)\n");
    std::printf("%4s %8s %8s %10s %12s %12s %10s  %s\n", "N", "free", "springs", "advise [s]", "work", "budget",
                "ns/unit", "work-limited methods");
    for (int n : sizes) {
        const SceneSpec spec = cube(n);
        const Model m = compile(spec, Limits{});
        const State s = initial_state(spec, m);
        AdviseOptions o;
        o.pilot = true;
        const double t0 = cpu_s();
        const StabilityReport r = advise(m, s, o);
        const double t = cpu_s() - t0;
        std::string limited;
        for (const auto& l : r.limits)
            if (l.work_limited) limited += (limited.empty() ? "" : ",") + l.integrator;
        std::printf("%4d %8zu %8zu %10.3f %12.4g %12.4g %10.3g  %s\n", n, m.n_free, m.n_springs(), t, r.work,
                    r.work_budget, 1e9 * t / std::max(r.work, 1.0), limited.empty() ? "-" : limited.c_str());
    }

    // Calibration: one force evaluation (n_springs + n units) and one direct solve (assembly,
    // factorisation, solves) of the implicit Euler matrix, on each size small enough for pilots.
    std::printf("\nwork unit: one spring evaluation; one implicit pilot solve measured vs the advisor's estimate\n");
    std::printf("%4s %8s %14s %14s %14s %12s\n", "N", "dofs", "eval [us/unit]", "solve [units]", "estimate", "est/meas");
    for (int n : sizes) {
        const SceneSpec spec = cube(n);
        const Model m = compile(spec, Limits{});
        if (3 * m.n_free > 600) continue;
        State s = initial_state(spec, m);
        std::vector<double> f(3 * m.n), b(3 * m.n_free, 1.0), z(3 * m.n_free);
        const int evals = 2000;
        double t0 = cpu_s();
        for (int i = 0; i < evals; ++i) eval_force(m, s.x.data(), s.v.data(), 1e-4, f.data());
        const double t_unit = (cpu_s() - t0) / evals / double(m.n_springs() + m.n);
        ForceJacobian jac(m);
        JacobianSolver solver;
        const int solves = 40;
        t0 = cpu_s();
        for (int i = 0; i < solves; ++i) {
            jac.assemble(m, s.x.data(), s.v.data(), 1e-4);
            solver.solve(jac, 1, -1e-4, -1e-8, b.data(), z.data());
        }
        const double t_solve = (cpu_s() - t0) / solves;
        const double estimate = detail::advisor_solve_work(m);
        std::printf("%4d %8zu %14.3g %14.4g %14.4g %12.3g\n", n, 3 * m.n_free, 1e6 * t_unit, t_solve / t_unit, estimate,
                    estimate / (t_solve / t_unit));
    }

    // Play: 10,000 Verlet steps (5 s at dt = 5e-4) of the hanging lattice with the advice asked
    // for at load (re-linearised as the state moves) and without (never re-linearised).
    std::printf("\nplay: 10,000 Verlet steps of bench/wasm_bench.cjs's lattice, with the advice followed and without\n");
    std::printf("%4s %8s %12s %12s %10s %12s\n", "N", "springs", "with [s]", "without [s]", "share", "refreshes");
    for (int n : {4, 8}) {
        const SceneSpec spec = hanging(n);
        Simulation with(spec), without(spec);
        (void)with.advisor();
        const std::uint64_t rev0 = with.advice_revision();
        double t0 = cpu_s();
        for (int i = 0; i < 100; ++i) with.step(100);
        const double t_with = cpu_s() - t0;
        t0 = cpu_s();
        for (int i = 0; i < 100; ++i) without.step(100);
        const double t_without = cpu_s() - t0;
        std::printf("%4d %8zu %12.3f %12.3f %9.1f%% %12llu\n", n, spec.springs.size(), t_with, t_without,
                    100 * (t_with - t_without) / t_with, (unsigned long long)(with.advice_revision() - rev0));
    }
    return 0;
}
