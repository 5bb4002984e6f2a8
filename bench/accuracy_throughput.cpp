// Throughput of the issue-3 integrators on every lesson (a table, never pass/fail):
// steps per second, force evaluations per step, rejected steps, solver iterations per step.
//   build/bench_accuracy_throughput [LESSONS_DIR] [SECONDS_PER_CELL]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hooke/integrator.hpp"
#include "hooke/model.hpp"
#include "hooke/scene.hpp"

using namespace hooke;

int main(int argc, char** argv) {
    const std::filesystem::path dir = argc > 1 ? argv[1] : std::filesystem::path(HOOKE_SOURCE_DIR) / "lessons";
    const double budget = argc > 2 ? std::atof(argv[2]) : 0.3;
    std::printf("%-22s %-18s %12s %10s %10s %10s\n", "lesson", "integrator", "steps/s", "evals/step", "rejects", "iters/step");
    std::vector<std::filesystem::path> lessons;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (std::filesystem::exists(e.path() / "scene.json")) lessons.push_back(e.path());
    std::sort(lessons.begin(), lessons.end());
    for (const auto& lesson : lessons) {
        std::ifstream in(lesson / "scene.json");
        std::stringstream ss;
        ss << in.rdbuf();
        const SceneSpec spec = parse_scene(ss.str());
        const Model model = compile(spec);
        for (const char* name : {"rk4", "rk45", "dop853", "implicit_euler", "implicit_midpoint"}) {
            IntegratorSpec is;
            if (std::string(name) == "rk45") is.options = {{"rtol", 1e-6}, {"atol", 1e-6}};
            auto integ = make_integrator(name, is);
            Workspace ws;
            State s = initial_state(spec, model);
            std::uint64_t steps = 0, evals = 0, rejected = 0, iters = 0;
            const auto t0 = std::chrono::steady_clock::now();
            double elapsed = 0;
            try {
                while (elapsed < budget) {
                    for (int i = 0; i < 64; ++i) {
                        const StepStats st = advance(model, s, ws, *integ, spec.integrator.dt);
                        ++steps;
                        evals += std::uint64_t(st.force_evals);
                        rejected += std::uint64_t(st.rejected);
                        iters += std::uint64_t(st.solver_iterations);
                    }
                    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                }
            } catch (const std::exception& e) {
                std::printf("%-22s %-18s stopped: %s\n", lesson.filename().c_str(), name, e.what());
                continue;
            }
            std::printf("%-22s %-18s %12.0f %10.2f %10llu %10.2f\n", lesson.filename().c_str(), name,
                        double(steps) / elapsed, double(evals) / double(steps), (unsigned long long)rejected,
                        double(iters) / double(steps));
        }
    }
    return 0;
}
