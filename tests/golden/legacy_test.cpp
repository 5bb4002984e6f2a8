// The top lessons' scene files as they were before they started in equilibrium (every spring at
// its rest length while spinning), kept in tests/golden/legacy/ with their golden expected.json:
// the engine must still run them bit-identically (same state hash, same observables). The other
// lessons' scene files did not change and are checked by golden_test.cpp.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "golden_folder.hpp"
#include "hooke/observables.hpp"
#include "support/scenes.hpp"

using namespace hooke;
namespace fs = std::filesystem;

TEST_CASE("legacy (unstretched) top scenes: state hash and observables unchanged") {
    std::vector<fs::path> dirs;
    for (const auto& e : fs::directory_iterator(fs::path(test::source_dir()) / "tests" / "golden" / "legacy"))
        if (fs::exists(e.path() / "scene.json")) dirs.push_back(e.path());
    std::sort(dirs.begin(), dirs.end());
    REQUIRE(dirs.size() == 4);  // 02-top, 03-elongated-top, 04-unbalanced-top, 06-free-top
    for (const auto& d : dirs) {
        CAPTURE(d.filename().string());
        const test::GoldenFolderRun run = test::run_golden_folder(d);
        const auto& golden = run.golden;
        const LessonReport& r = run.report;
        CHECK(r.steps == golden.at("steps").get<std::uint64_t>());
        const auto& old_obs = golden.at("observables");
        for (auto it = old_obs.begin(); it != old_obs.end(); ++it) CHECK(r.find(it.key()) != nullptr);
        for (const auto& o : r.observables) {
            CAPTURE(o.key);
            if (!old_obs.contains(o.key)) continue;  // an observable added since (max_vibration)
            const auto& g = old_obs.at(o.key).at("value");
            if (g.is_null()) CHECK(std::isnan(o.value));
            else CHECK(o.value == g.get<double>());  // bit-identical run, bit-identical analysis
        }
    }
}
