#pragma once
// Every lesson's scene with its golden state hash (lessons/*/expected.json), for the tests that run
// each lesson on another code path and ask for the same bits.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hooke/compute.hpp"
#include "hooke/scene.hpp"
#include "hooke/simulation.hpp"
#include "support/scenes.hpp"

namespace hooke::test {

struct GoldenLesson {
    std::string id;
    SceneSpec spec;
    std::size_t steps;  ///< steps after which `hash` is taken (expected.json's hash_steps)
    std::string hash;   ///< the golden state hash, hex
};

/// The lessons in id order.
inline std::vector<GoldenLesson> golden_lessons() {
    namespace fs = std::filesystem;
    std::vector<GoldenLesson> out;
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(fs::path(source_dir()) / "lessons"))
        if (fs::exists(e.path() / "scene.json")) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    for (const auto& d : dirs) {
        const auto golden = nlohmann::json::parse(read_text((d / "expected.json").string()));
        out.push_back({d.filename().string(), parse_scene(read_text((d / "scene.json").string())),
                       golden.at("hash_steps").get<std::size_t>(), golden.at("hash").get<std::string>()});
    }
    return out;
}

/// Restores the process-wide compute settings (force path, threads, threshold, fused updates) at
/// the end of a test that changes them.
struct ComputeGuard {
    std::string path = force_path();
    unsigned threads = threads_setting();
    std::size_t threshold = parallel_threshold();
    bool fused = fused_updates();
    ~ComputeGuard() {
        set_force_path(path);
        set_threads(threads);
        set_parallel_threshold(threshold);
        set_fused_updates(fused);
    }
};

/// The state hash (hex) of `spec` after `steps` steps.
inline std::string run_hash(const SceneSpec& spec, std::size_t steps) {
    Simulation sim(spec);
    sim.step(steps);
    return hash_hex(sim.hash());
}

}  // namespace hooke::test
