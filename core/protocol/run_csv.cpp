// `hooke run` CSV writer (see run_csv.hpp). Rows are sampled on the step grid: a row is written
// after the first step whose time reaches the next sample time t0 + k * every.
#include "hooke/run_csv.hpp"

#include "hooke/csv.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace hooke {

std::string run_csv_header(const std::vector<std::string>& track) {
    std::string h = "t,kinetic,spring,gravity,contact,dissipated,total,px,py,pz,Lx,Ly,Lz,comx,comy,comz,max_strain";
    for (const std::string& id : track) h += ",x_" + id + ",y_" + id + ",z_" + id;
    return h;
}

void append_run_csv_row(std::string& out, const Diagnostics& d, const State& s, const std::vector<long>& tracked) {
    const double cols[] = {d.t, d.kinetic, d.spring, d.gravity, d.contact, d.dissipated, d.total,
                           d.momentum[0], d.momentum[1], d.momentum[2],
                           d.angular_momentum[0], d.angular_momentum[1], d.angular_momentum[2],
                           d.com[0], d.com[1], d.com[2], d.max_strain};
    CsvRow row(out);
    for (double x : cols) row.number(x, 17);
    for (long i : tracked)
        for (int c = 0; c < 3; ++c) row.number(s.x[3 * static_cast<std::size_t>(i) + c], 17);
    row.end();
}

RunCsvResult run_csv(Simulation& sim, const RunCsvOptions& opt) {
    if (!std::isfinite(opt.duration)) throw std::invalid_argument("duration must be finite");
    if (!std::isfinite(opt.every)) throw std::invalid_argument("every must be finite");
    std::vector<long> tracked;
    for (const std::string& id : opt.track) {
        const long i = sim.model().index_of(id);
        if (i < 0) throw std::invalid_argument("unknown particle id \"" + id + "\" to track");
        tracked.push_back(i);
    }
    RunCsvResult r;
    r.csv = run_csv_header(opt.track) + "\n";
    // Row start offsets with their times, so rows past the last good state can be dropped.
    std::vector<std::pair<double, std::size_t>> rows;
    auto row = [&] {
        rows.emplace_back(sim.state().t, r.csv.size());
        append_run_csv_row(r.csv, sim.diagnostics(), sim.state(), tracked);
    };
    row();
    const double t0 = sim.state().t;
    std::uint64_t k = 1;  // index of the next sample time t0 + k * every
    bool last_written = true;
    const std::uint64_t steps0 = sim.steps_taken();
    while (sim.state().t < opt.duration) {
        if (opt.max_steps > 0 && sim.steps_taken() - steps0 >= opt.max_steps) {
            r.status = "limit";
            break;
        }
        if (sim.step(1) == RunStatus::unstable) break;
        last_written = false;
        if (opt.every <= 0) {
            row();
            last_written = true;
        } else if (sim.state().t >= t0 + static_cast<double>(k) * opt.every) {
            row();
            last_written = true;
            while (t0 + static_cast<double>(k) * opt.every <= sim.state().t) ++k;
        }
    }
    r.steps = sim.steps_taken() - steps0;
    if (sim.status() == RunStatus::unstable) {
        r.status = "unstable";
        r.message = sim.blowup()->message;
        const double t_good = sim.blowup()->t_good;
        while (!rows.empty() && rows.back().first > t_good) {
            r.csv.resize(rows.back().second);
            rows.pop_back();
        }
        if (rows.empty() || rows.back().first < sim.state().t) row();  // the restored last good state
    } else if (!last_written) {
        row();
    }
    r.rows = rows.size();
    return r;
}

}  // namespace hooke
