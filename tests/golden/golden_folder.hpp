#pragma once
// A golden folder (scene.json and its expected.json), run as the golden files were made.
#include <doctest/doctest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "hooke/observables.hpp"
#include "support/scenes.hpp"

namespace hooke::test {

struct GoldenFolderRun {
    nlohmann::json golden;  ///< expected.json
    LessonReport report;    ///< expected.json's analysis of scene.json, run here
};

/// Step `dir`'s scene.json expected.json's hash_steps and CHECK the state hash, run its analysis
/// and CHECK the status; the caller compares the observables.
inline GoldenFolderRun run_golden_folder(const std::filesystem::path& dir) {
    GoldenFolderRun out;
    out.golden = nlohmann::json::parse(read_text((dir / "expected.json").string()));
    const SceneSpec spec = parse_scene(read_text((dir / "scene.json").string()));
    Simulation sim(spec);
    sim.step(out.golden.at("hash_steps").get<std::size_t>());
    CHECK(hash_hex(sim.hash()) == out.golden.at("hash").get<std::string>());
    const auto& an = out.golden.at("analysis");
    out.report = analyze_lesson(spec, an.at("kind").get<std::string>(), an.at("duration").get<double>());
    CHECK(out.report.status == out.golden.at("status").get<std::string>());
    return out;
}

}  // namespace hooke::test
