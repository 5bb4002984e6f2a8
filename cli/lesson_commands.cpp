// hooke lessons | expected: run every lesson headless, print observables against theory, and check
// or regenerate the golden expected.json (regenerated only by `hooke expected DIR --write`).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "hooke/observables.hpp"
#include "hooke/simulation.hpp"

namespace hooke::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// ./lessons, else the install prefix's share/hooke/lessons (a package puts hooke in /usr/bin),
/// else the source tree this binary was built from.
fs::path default_lessons_dir() {
    if (fs::exists("lessons")) return "lessons";
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = (exe.parent_path().parent_path() / "share" / "hooke" / "lessons").lexically_normal();
        if (fs::is_directory(installed, ec)) return installed;
    }
    return fs::path(HOOKE_SOURCE_DIR) / "lessons";
}

std::vector<fs::path> lesson_dirs(const fs::path& root) {
    std::vector<fs::path> out;
    if (!fs::is_directory(root)) throw std::runtime_error("no lessons folder at " + root.string());
    for (const auto& e : fs::directory_iterator(root))
        if (e.is_directory() && fs::exists(e.path() / "scene.json")) out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

json read_json(const fs::path& p) {
    try {
        return json::parse(read_file(p.string()));
    } catch (const json::parse_error& e) {
        throw std::runtime_error(p.string() + ": not valid JSON: " + e.what());
    }
}

/// Golden values for one lesson: observables of its analysis and the state hash after hash_steps.
json compute_expected(const fs::path& dir, const json& old) {
    const SceneSpec spec = parse_scene(read_file((dir / "scene.json").string()));
    const json& an = old.at("analysis");
    const std::string kind = an.at("kind").get<std::string>();
    const double duration = an.at("duration").get<double>();
    const long long hash_steps = old.at("hash_steps").get<long long>();
    const LessonReport rep = analyze_lesson(spec, kind, duration);
    Simulation sim(spec);
    sim.step(std::size_t(hash_steps));
    json out = old;
    out["lesson"] = dir.filename().string();
    out["status"] = rep.status;
    out["steps"] = rep.steps;
    out["hash"] = hash_hex(sim.hash());
    json obs = json::object();
    for (const auto& o : rep.observables) {
        json e = {{"label", o.label}, {"unit", o.unit}, {"value", std::isfinite(o.value) ? json(o.value) : json(nullptr)}};
        if (std::isfinite(o.theory)) e["theory"] = o.theory;
        obs[o.key] = e;
    }
    out["observables"] = obs;
    return out;
}

/// Differences between golden and fresh values: exact hash, observables to 1e-9 relative.
std::vector<std::string> compare(const json& golden, const json& fresh) {
    std::vector<std::string> diffs;
    if (golden.value("hash", "") != fresh.value("hash", ""))
        diffs.push_back("hash " + golden.value("hash", std::string("(none)")) + " != " + fresh.value("hash", ""));
    if (golden.value("status", "") != fresh.value("status", ""))
        diffs.push_back("status " + golden.value("status", std::string()) + " != " + fresh.value("status", std::string()));
    const json& go = golden.contains("observables") ? golden["observables"] : json::object();
    for (auto it = fresh["observables"].begin(); it != fresh["observables"].end(); ++it) {
        if (!go.contains(it.key())) {
            diffs.push_back(it.key() + " missing from expected.json");
            continue;
        }
        const json& a = go[it.key()]["value"];
        const json& b = (*it)["value"];
        if (a.is_null() != b.is_null() || (!a.is_null() && std::fabs(a.get<double>() - b.get<double>()) >
                                                              1e-9 * std::max(1e-300, std::fabs(b.get<double>())))) {
            diffs.push_back(it.key() + " " + a.dump() + " != " + b.dump());
        }
    }
    return diffs;
}

}  // namespace

int cmd_lessons(int argc, char** argv) {
    Args args(argc, argv, 2, {"dir", "only"});
    const fs::path root = args.value("dir") ? fs::path(*args.value("dir")) : default_lessons_dir();
    const auto only = args.value("only");
    int mismatches = 0;
    std::printf("%-22s %-44s %14s %14s %10s  %s\n", "lesson", "observable", "measured", "theory", "error", "unit");
    for (const auto& dir : lesson_dirs(root)) {
        const std::string id = dir.filename().string();
        if (only && *only != id) continue;
        const json golden = read_json(dir / "expected.json");
        const json fresh = compute_expected(dir, golden);
        for (auto it = fresh["observables"].begin(); it != fresh["observables"].end(); ++it) {
            const json& o = *it;
            const double v = o["value"].is_null() ? NAN : o["value"].get<double>();
            char th[32] = "-", err[32] = "-";
            if (o.contains("theory")) {
                const double t = o["theory"].get<double>();
                std::snprintf(th, sizeof th, "%.7g", t);
                std::snprintf(err, sizeof err, "%.2e", t == 0 ? std::fabs(v) : std::fabs(v - t) / std::fabs(t));
            }
            std::printf("%-22s %-44s %14.7g %14s %10s  %s\n", id.c_str(), o["label"].get<std::string>().c_str(), v, th, err,
                        o["unit"].get<std::string>().c_str());
        }
        const auto diffs = compare(golden, fresh);
        if (fresh["status"] != "ok") std::printf("%-22s status: %s\n", id.c_str(), fresh["status"].get<std::string>().c_str());
        for (const auto& d : diffs) std::printf("%-22s GOLDEN MISMATCH: %s\n", id.c_str(), d.c_str());
        mismatches += int(diffs.size());
    }
    return mismatches == 0 ? kExitOk : kExitFail;
}

int cmd_expected(int argc, char** argv) {
    Args args(argc, argv, 2, {}, {"write"});
    if (args.positional().empty()) throw UsageError("missing LESSON_DIR");
    int bad = 0;
    for (const auto& d : args.positional()) {
        const fs::path dir(d);
        const json golden = read_json(dir / "expected.json");
        const json fresh = compute_expected(dir, golden);
        if (args.flag("write")) {
            std::ofstream out(dir / "expected.json");
            out << fresh.dump(2) << "\n";
            if (!out) throw std::runtime_error("cannot write " + (dir / "expected.json").string());
            std::printf("%s: wrote expected.json (hash %s)\n", d.c_str(), fresh["hash"].get<std::string>().c_str());
            continue;
        }
        const auto diffs = compare(golden, fresh);
        for (const auto& x : diffs) std::printf("%s: %s\n", d.c_str(), x.c_str());
        if (diffs.empty()) std::printf("%s: matches expected.json\n", d.c_str());
        bad += diffs.empty() ? 0 : 1;
    }
    return bad == 0 ? kExitOk : kExitFail;
}

}  // namespace hooke::cli
