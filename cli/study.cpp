// `hooke study SCENE`: the work-precision study, written as CSV files and matplotlib plots.
//   hooke study SCENE [--integrators LIST] [--dts LIST | --tols LIST] [--duration T] [--out DIR]
//                     [--samples N] [--repeats N] [--ks LIST] [--resolution top|cube] [--no-plots]
// LISTs are comma-separated. Files in DIR: study.csv, spin.csv (when the body spins), rigidity.csv
// (k sweep, when a rigid reference exists), resolution.csv (with --resolution), and the plots of
// tools/plot_study.py (PNG and SVG).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "accuracy_commands.hpp"
#include "args.hpp"
#include "commands.hpp"
#include "hooke/integrator.hpp"
#include "hooke/study.hpp"

namespace hooke::cli {

namespace {
std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

std::vector<double> numbers(const std::string& option, const std::string& s) {
    std::vector<double> out;
    for (const auto& item : split(s)) {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (end == item.c_str() || *end != '\0' || !(v > 0) || !std::isfinite(v))
            throw UsageError("--" + option + " expects comma-separated numbers > 0, got '" + item + "'");
        out.push_back(v);
    }
    if (out.empty()) throw UsageError("--" + option + " needs at least one number");
    return out;
}

// A progress bar on stderr: [#########...........]  45%  rk4 dt 0.0005
void progress_bar(const char* stage, double f, const std::string& what) {
    const int width = 30, filled = int(f * width + 0.5);
    std::string bar(std::size_t(filled), '#');
    bar.resize(std::size_t(width), '.');
    std::fprintf(stderr, "\r%-10s [%s] %3d%%  %-32.32s", stage, bar.c_str(), int(f * 100 + 0.5), what.c_str());
    if (f >= 1) std::fprintf(stderr, "\n");
    std::fflush(stderr);
}

void write(const std::filesystem::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    if (!(out << text)) throw std::runtime_error("cannot write " + p.string());
}
}  // namespace

int cmd_study(int argc, char** argv) {
    Args args(argc, argv, 2,
              {"integrators", "dts", "tols", "duration", "out", "samples", "repeats", "ks", "resolution"},
              {"no-plots"});
    const std::string path = args.positional(0, "SCENE");
    if (args.value("dts") && args.value("tols")) throw UsageError("give either --dts or --tols, not both");
    const SceneSpec spec = parse_scene(read_file(path));
    StudyOptions opt;
    if (auto v = args.value("integrators")) {
        opt.integrators = split(*v);
        for (const auto& n : opt.integrators)
            if (!is_integrator(n)) throw UsageError("--integrators: unknown integrator '" + n + "'");
    }
    if (auto v = args.value("dts")) opt.dts = numbers("dts", *v);
    if (auto v = args.value("tols")) opt.tols = numbers("tols", *v);
    opt.duration = args.number("duration").value_or(1.0);
    if (auto n = args.integer("samples", 1)) opt.samples = int(*n);
    if (auto n = args.integer("repeats", 1)) opt.repeats = int(*n);
    // --dts alone: only the fixed-step methods; --tols alone: only the adaptive ones.
    if (args.value("dts") || args.value("tols")) {
        std::vector<std::string> keep;
        const auto names = opt.integrators.empty() ? integrator_names() : opt.integrators;
        for (const auto& n : names) {
            if (n == "dop853" && opt.integrators.empty()) continue;
            if (make_integrator(n)->adaptive() == bool(args.value("tols"))) keep.push_back(n);
        }
        opt.integrators = keep;
    }
    const std::filesystem::path out = args.value("out").value_or("study-out");
    std::filesystem::create_directories(out);
    opt.progress = [](double f, const std::string& w) { progress_bar("study", f, w); };
    const StudyResult res = run_study(spec, opt);
    write(out / "study.csv", study_csv(res));
    const std::string spin = spin_csv(res);
    if (spin.find('\n') + 1 < spin.size()) write(out / "spin.csv", spin);
    if (res.rigid_note.empty()) {
        const std::vector<double> ks = args.value("ks") ? numbers("ks", *args.value("ks"))
                                                        : std::vector<double>{1e4, 3e4, 1e5, 3e5, 1e6, 3e6, 1e7};
        std::vector<std::string> fixed;
        for (const auto& n : opt.integrators.empty() ? integrator_names() : opt.integrators)
            if (!make_integrator(n)->adaptive() && n != "explicit_euler") fixed.push_back(n);
        const auto rows = rigidity_sweep(spec, ks, fixed, opt.duration,
                                         [](double f, const std::string& w) { progress_bar("rigidity", f, w); });
        progress_bar("rigidity", 1, "done");
        write(out / "rigidity.csv", rigidity_csv(rows));
    } else {
        std::fprintf(stderr, "no rigid reference: %s\n", res.rigid_note.c_str());
    }
    if (auto kind = args.value("resolution")) {
        const auto rows = resolution_sweep(*kind, opt.duration,
                                           [](double f, const std::string& w) { progress_bar("resolution", f, w); });
        progress_bar("resolution", 1, "done");
        write(out / "resolution.csv", resolution_csv(rows));
    }
    std::printf("%s: %zu runs (reference: %llu force evaluations) -> %s\n", res.scene.c_str(), res.rows.size(),
                static_cast<unsigned long long>(res.reference_evals), (out / "study.csv").string().c_str());
    if (!args.flag("no-plots")) {
        const std::string script = std::string(HOOKE_SOURCE_DIR) + "/tools/plot_study.py";
        if (std::filesystem::exists(script) && std::filesystem::exists("/usr/bin/python3")) {
            const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out.string() + "'";
            if (std::system(cmd.c_str()) != 0) {
                std::fprintf(stderr, "hooke study: plotting failed (%s)\n", cmd.c_str());
                return kExitFail;
            }
        } else {
            std::fprintf(stderr, "hooke study: %s or /usr/bin/python3 missing; CSV written, no plots\n", script.c_str());
        }
    }
    return kExitOk;
}

}  // namespace hooke::cli
