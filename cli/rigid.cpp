// `hooke run SCENE --rigid`: the rigid-body reference in the same CSV as a flexible run.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "accuracy_commands.hpp"
#include "args.hpp"
#include "commands.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/rigid.hpp"
#include "hooke/run_csv.hpp"

namespace hooke::cli {

int cmd_run_or_rigid(int argc, char** argv) {
    bool rigid = false;
    for (int i = 2; i < argc; ++i) rigid = rigid || !std::strcmp(argv[i], "--rigid");
    if (!rigid) return cmd_run(argc, argv);
    Args args(argc, argv, 2, {"duration", "every", "csv"}, {"rigid"}, {"track"});
    const std::string path = args.positional(0, "SCENE");
    const SceneSpec spec = parse_scene(read_file(path));
    const Model model = compile(spec);
    const State s0 = initial_state(spec, model);
    const double duration = args.number("duration").value_or(1.0);
    const double every = args.number("every").value_or(0.01);
    std::vector<long> tracked;
    const auto track = args.values("track");
    for (const auto& id : track) {
        const long i = model.index_of(id);
        if (i < 0) throw UsageError("--track: no particle with id '" + id + "'");
        tracked.push_back(i);
    }
    RigidBody body(model, s0);
    std::string csv = run_csv_header(track) + "\n";
    // Rows at t0 + k every (exact: the rigid solver lands on each time) and at the duration.
    const long rows = long(std::floor(duration / every + 1e-9));
    for (long k = 0; k <= rows + 1; ++k) {
        const double t = std::min(s0.t + double(k) * every, duration);
        if (k > 0 && t <= body.time()) break;
        body.advance_to(t);
        State s = body.predicted_state();
        s.dissipated = 0;
        append_run_csv_row(csv, compute_diagnostics(model, s), s, tracked);
        if (t >= duration) break;
    }
    if (auto file = args.value("csv")) {
        std::ofstream out(*file, std::ios::binary);
        if (!out) throw std::runtime_error("cannot write " + *file);
        out << csv;
        if (!out) throw std::runtime_error("cannot write " + *file);
    } else {
        std::fwrite(csv.data(), 1, csv.size(), stdout);
    }
    return kExitOk;
}

}  // namespace hooke::cli
