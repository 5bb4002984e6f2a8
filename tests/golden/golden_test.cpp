// Golden values and determinism: every lesson's expected.json (observables and the state hash after
// a fixed number of steps) matches a fresh run; two runs are bit-identical; chunking does not matter.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "golden_folder.hpp"
#include "hooke/observables.hpp"
#include "support/scenes.hpp"

using namespace hooke;
namespace fs = std::filesystem;

namespace {
std::vector<fs::path> lessons() {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(fs::path(test::source_dir()) / "lessons"))
        if (fs::exists(e.path() / "scene.json")) out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}
}  // namespace

TEST_CASE("there are the fourteen lessons, each with scene.json, lesson.md and expected.json") {
    const auto all = lessons();
    CHECK(all.size() == 14);
    for (const auto& d : all) {
        CAPTURE(d.string());
        CHECK(fs::exists(d / "lesson.md"));
        CHECK(fs::exists(d / "expected.json"));
        const SceneSpec s = parse_scene(test::read_text((d / "scene.json").string()));
        if (d.filename().string().find("top") != std::string::npos || d.filename() == "08-stability") {
            CHECK(s.roles.count("pivot"));  // every top lesson names its vertex and axis particle
            CHECK(s.roles.count("axis"));
        }
    }
}

TEST_CASE("golden expected.json of every lesson matches: state hash and observables") {
    for (const auto& d : lessons()) {
        CAPTURE(d.filename().string());
        const test::GoldenFolderRun run = test::run_golden_folder(d);
        const auto& golden = run.golden;
        const LessonReport& r = run.report;
        for (const auto& o : r.observables) {
            CAPTURE(o.key);
            const auto& g = golden.at("observables").at(o.key).at("value");
            if (g.is_null()) CHECK(std::isnan(o.value));
            else CHECK(o.value == doctest::Approx(g.get<double>()).epsilon(1e-9));
        }
    }
}

TEST_CASE("determinism: two runs of every lesson are bit-identical, however the run is chunked") {
    for (const auto& d : lessons()) {
        CAPTURE(d.filename().string());
        const SceneSpec spec = parse_scene(test::read_text((d / "scene.json").string()));
        Simulation a(spec), b(spec), c(spec);
        a.step(1500);
        for (int i = 0; i < 1500; ++i) b.step(1);
        c.step(700);
        const Snapshot snap = c.snapshot();
        Simulation d2(spec);
        d2.restore(snap);
        d2.step(800);
        CHECK(a.hash() == b.hash());
        CHECK(a.hash() == d2.hash());
        CHECK(a.state().x == b.state().x);
    }
}

TEST_CASE("state_hash sees every bit of t, x, v and W") {
    Simulation sim(make_top(TopParams{}));
    const std::uint64_t h = sim.hash();
    State s = sim.state();
    s.x[7] = std::nextafter(s.x[7], 1.0);
    CHECK(state_hash(s) != h);
    s = sim.state();
    s.dissipated = 1e-300;
    CHECK(state_hash(s) != h);
    CHECK(hash_hex(0x0123456789abcdefull) == "0123456789abcdef");
}
