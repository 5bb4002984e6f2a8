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
#include "hooke/lesson.hpp"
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

json read_json(const fs::path& p) {
    try {
        return json::parse(read_file(p.string()));
    } catch (const json::parse_error& e) {
        throw std::runtime_error(p.string() + ": not valid JSON: " + e.what());
    }
}

/// Golden values for one lesson: observables of the analysis its lesson.json names and the state
/// hash after its hash_steps.
json compute_expected(const fs::path& dir, const LessonMeta& meta) {
    const SceneSpec spec = parse_scene(read_file((dir / "scene.json").string()));
    const LessonReport rep = analyze_lesson(spec, meta.analysis_kind, meta.analysis_duration);
    Simulation sim(spec);
    sim.step(std::size_t(meta.hash_steps));
    json out = json::object();
    out["analysis"] = meta.raw.at("analysis");  // as lesson.json writes it
    out["hash_steps"] = meta.hash_steps;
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


/// A number as teacher.md states it: 7 significant digits (trailing zeros kept) where there is a
/// theory value to compare with, else 3.
std::string stated(double v, bool precise) {
    if (!std::isfinite(v)) return "-";
    char b[40];
    std::snprintf(b, sizeof b, precise ? "%#.7g" : "%.3g", v);
    return b;
}

/// The markdown table of a lesson's observables (theory and measured, from expected.json), as
/// teacher.md carries it between the markers below.
std::string teacher_table(const LessonMeta& meta, const json& fresh) {
    std::string t = "| quantity | theory | measured | unit |\n|---|---|---|---|\n";
    for (const LessonObservable& o : meta.observables) {
        if (!fresh["observables"].contains(o.name)) continue;
        const json& e = fresh["observables"][o.name];
        const double v = e["value"].is_null() ? NAN : e["value"].get<double>();
        const double th = e.contains("theory") ? e["theory"].get<double>() : NAN;
        const bool precise = std::isfinite(th) && th != 0;
        std::string label;
        for (char ch : o.label) label += ch == '|' ? std::string("\\|") : std::string(1, ch);  // "max |E|" in a table
        t += "| " + label + " (`" + o.name + "`) | " + (std::isfinite(th) ? stated(th, precise) : "-") + " | " +
             stated(v, precise) + " | " + o.unit + " |\n";
    }
    return t;
}

constexpr const char* kTableBegin = "<!-- observables: written by `hooke expected DIR --write` from expected.json -->";
constexpr const char* kTableEnd = "<!-- /observables -->";

/// Rewrites the table between the markers of DIR/teacher.md; false when there is no such block.
bool write_teacher_table(const fs::path& dir, const LessonMeta& meta, const json& fresh) {
    const fs::path p = dir / "teacher.md";
    if (!fs::exists(p)) return false;
    std::string md = read_file(p.string());
    const auto a = md.find(kTableBegin);
    const auto b = md.find(kTableEnd);
    if (a == std::string::npos || b == std::string::npos || b < a) return false;
    const auto from = a + std::string(kTableBegin).size();
    md = md.substr(0, from) + "\n" + teacher_table(meta, fresh) + md.substr(b);
    std::ofstream out(p);
    out << md;
    if (!out) throw std::runtime_error("cannot write " + p.string());
    return true;
}

}  // namespace

int cmd_lessons(int argc, char** argv) {
    Args args(argc, argv, 2, {"dir", "only"});
    const fs::path root = args.value("dir") ? fs::path(*args.value("dir")) : default_lessons_dir();
    const auto only = args.value("only");
    int mismatches = 0, outside = 0, shown = 0;
    std::printf("%-22s %-44s %14s %14s %10s %-9s %s\n", "lesson", "observable", "measured", "theory", "error", "tolerance", "unit");
    for (const LessonMeta& meta : load_lessons(root.string())) {
        const std::string& id = meta.id;
        if (only && *only != id) continue;
        ++shown;
        const fs::path dir = root / id;
        const json golden = fs::exists(dir / "expected.json") ? read_json(dir / "expected.json") : json::object();
        const json fresh = compute_expected(dir, meta);
        for (auto it = fresh["observables"].begin(); it != fresh["observables"].end(); ++it) {
            const json& o = *it;
            const double v = o["value"].is_null() ? NAN : o["value"].get<double>();
            char th[32] = "-", err[32] = "-";
            const double t = o.contains("theory") ? o["theory"].get<double>() : NAN;
            if (std::isfinite(t)) {
                std::snprintf(th, sizeof th, "%.7g", t);
                std::snprintf(err, sizeof err, "%.2e", t == 0 ? std::fabs(v) : std::fabs(v - t) / std::fabs(t));
            }
            const auto m = std::find_if(meta.observables.begin(), meta.observables.end(),
                                        [&](const LessonObservable& x) { return x.name == it.key(); });
            const char* verdict = "-";
            if (m != meta.observables.end() && std::isfinite(t) &&
                (m->tolerance >= 0 || m->tolerance_abs >= 0 || !m->compare.empty())) {
                const bool ok = within_tolerance(*m, v, t);
                verdict = ok ? "ok" : "OUTSIDE";
                outside += ok ? 0 : 1;
            }
            std::printf("%-22s %-44s %14.7g %14s %10s %-9s %s\n", id.c_str(), o["label"].get<std::string>().c_str(), v, th,
                        err, verdict, o["unit"].get<std::string>().c_str());
        }
        const auto diffs = compare(golden, fresh);
        if (fresh["status"] != "ok") std::printf("%-22s status: %s\n", id.c_str(), fresh["status"].get<std::string>().c_str());
        for (const auto& d : diffs) std::printf("%-22s GOLDEN MISMATCH: %s\n", id.c_str(), d.c_str());
        mismatches += int(diffs.size());
    }
    if (only && shown == 0) throw UsageError("--only: no lesson \"" + *only + "\" in " + root.string());
    if (outside) std::printf("%d observable(s) outside the tolerance of their lesson.json\n", outside);
    return mismatches == 0 && outside == 0 ? kExitOk : kExitFail;
}

int cmd_expected(int argc, char** argv) {
    Args args(argc, argv, 2, {}, {"write"});
    if (args.positional().empty()) throw UsageError("missing LESSON_DIR");
    int bad = 0;
    for (const auto& d : args.positional()) {
        const fs::path folder = fs::weakly_canonical(fs::path(d));  // "." and "dir/" name the folder too
        const LessonMeta meta = load_lesson(folder.string());
        const json fresh = compute_expected(folder, meta);
        if (args.flag("write")) {
            std::ofstream out(folder / "expected.json");
            out << fresh.dump(2) << "\n";
            if (!out) throw std::runtime_error("cannot write " + (folder / "expected.json").string());
            std::printf("%s: wrote expected.json (hash %s)\n", d.c_str(), fresh["hash"].get<std::string>().c_str());
            if (write_teacher_table(folder, meta, fresh)) std::printf("%s: updated the observables table of teacher.md\n", d.c_str());
            continue;
        }
        const json golden = read_json(folder / "expected.json");
        const auto diffs = compare(golden, fresh);
        for (const auto& x : diffs) std::printf("%s: %s\n", d.c_str(), x.c_str());
        if (diffs.empty()) std::printf("%s: matches expected.json\n", d.c_str());
        bad += diffs.empty() ? 0 : 1;
    }
    return bad == 0 ? kExitOk : kExitFail;
}

}  // namespace hooke::cli
