// What the live readouts (hooke/readouts.hpp: period, nutation period, precession rate) cost per
// step: every lesson's scene stepped with them off and on (Simulation::enable_readouts), the two
// runs interleaved, best of 5 rounds each. The Controller turns them on only where a lesson or a
// client needs them (docs/protocol.md "readouts"). Prints a table; timings never decide a test.
// Usage: bench_readouts [LESSONS_DIR] [STEPS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "hooke/simulation.hpp"

using namespace hooke;
using Clock = std::chrono::steady_clock;

namespace {

std::string read_text(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Seconds per step of `steps` steps of a fresh run of `scene` with the readouts `on`.
double seconds_per_step(const std::string& scene, bool on, std::uint64_t steps) {
    Simulation sim = Simulation::from_json_text(scene);
    sim.enable_readouts(on);
    const auto t0 = Clock::now();
    sim.step(steps);
    return std::chrono::duration<double>(Clock::now() - t0).count() / static_cast<double>(steps);
}

}  // namespace

int main(int argc, char** argv) {
    const std::filesystem::path dir = argc > 1 ? argv[1] : std::filesystem::path(HOOKE_SOURCE_DIR) / "lessons";
    const std::uint64_t steps = argc > 2 ? std::stoull(argv[2]) : 2000;
    std::vector<std::filesystem::path> lessons;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (std::filesystem::exists(e.path() / "scene.json")) lessons.push_back(e.path());
    std::sort(lessons.begin(), lessons.end());
    std::printf("| lesson | particles | off [us/step] | on [us/step] | on / off |\n|---|---:|---:|---:|---:|\n");
    for (const auto& d : lessons) {
        const std::string scene = read_text(d / "scene.json");
        const std::size_t n = Simulation::from_json_text(scene).model().n;
        double off = 1e300, on = 1e300;
        for (int round = 0; round < 5; ++round) {
            off = std::min(off, seconds_per_step(scene, false, steps));
            on = std::min(on, seconds_per_step(scene, true, steps));
        }
        std::printf("| %s | %zu | %.3f | %.3f | %.3f |\n", d.filename().c_str(), n, 1e6 * off, 1e6 * on, on / off);
    }
    return 0;
}
