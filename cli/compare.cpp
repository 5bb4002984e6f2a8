// `hooke compare SCENE`: the flexible model and the rigid reference side by side over time.
// Columns: t, orientation_deg (Kabsch fit of the particles), com_distance [m], max_position_error
// [m], then flexible minus rigid for each observable: kinetic, spring, gravity, total, Lx, Ly, Lz.
#include <cmath>
#include <cstdio>
#include <fstream>

#include "accuracy_commands.hpp"
#include "args.hpp"
#include "commands.hpp"
#include "hooke/rigid.hpp"
#include "hooke/simulation.hpp"

namespace hooke::cli {

int cmd_compare(int argc, char** argv) {
    Args args(argc, argv, 2, {"duration", "every", "integrator", "dt", "csv"});
    const std::string path = args.positional(0, "SCENE");
    Simulation sim = Simulation::from_json_text(read_file(path));
    if (auto name = args.value("integrator")) sim.set_integrator(*name);
    if (auto dt = args.number("dt")) sim.set_dt(*dt);
    const double duration = args.number("duration").value_or(1.0);
    const double every = args.number("every").value_or(0.01);
    const Model& model = sim.model();
    RigidBody body(model, sim.state());
    std::string out = "t,orientation_deg,com_distance,max_position_error,d_kinetic,d_spring,d_gravity,d_total,d_Lx,d_Ly,d_Lz\n";
    std::vector<double> rx(3 * model.n);
    auto row = [&]() {
        const State& s = sim.state();
        body.advance_to(s.t);
        body.positions(rx.data());
        State rs = body.predicted_state();
        rs.dissipated = 0;
        const Diagnostics df = sim.diagnostics(), dr = compute_diagnostics(model, rs);
        double worst = 0;
        for (std::size_t i = 0; i < model.n; ++i) {
            double e2 = 0;
            for (int d = 0; d < 3; ++d) e2 += std::pow(s.x[3 * i + d] - rx[3 * i + d], 2);
            worst = std::max(worst, std::sqrt(e2));
        }
        const double dc = std::sqrt(std::pow(df.com[0] - dr.com[0], 2) + std::pow(df.com[1] - dr.com[1], 2) +
                                    std::pow(df.com[2] - dr.com[2], 2));
        char buf[512];
        std::snprintf(buf, sizeof buf, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t,
                      orientation_difference_deg(model, s.x.data(), rx.data()), dc, worst, df.kinetic - dr.kinetic,
                      df.spring - dr.spring, df.gravity - dr.gravity, df.total - dr.total,
                      df.angular_momentum[0] - dr.angular_momentum[0], df.angular_momentum[1] - dr.angular_momentum[1],
                      df.angular_momentum[2] - dr.angular_momentum[2]);
        out += buf;
    };
    row();
    const double t0 = sim.state().t;
    std::uint64_t k = 1;
    bool last = true;
    while (sim.state().t < duration) {
        if (sim.step(1) == RunStatus::unstable) break;
        last = false;
        if (sim.state().t >= t0 + double(k) * every) {
            row();
            last = true;
            while (t0 + double(k) * every <= sim.state().t) ++k;
        }
    }
    if (!last && sim.status() != RunStatus::unstable) row();
    if (auto file = args.value("csv")) {
        std::ofstream f(*file, std::ios::binary);
        if (!(f << out)) throw std::runtime_error("cannot write " + *file);
    } else {
        std::fwrite(out.data(), 1, out.size(), stdout);
    }
    if (sim.status() == RunStatus::unstable) {
        std::fprintf(stderr, "%s\n", sim.blowup()->message.c_str());
        return kExitUnstable;
    }
    return kExitOk;
}

}  // namespace hooke::cli
