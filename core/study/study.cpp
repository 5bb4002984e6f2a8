// Work-precision study: runs, references, errors and the CSV files (hooke/study.hpp).
#include "hooke/study.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "hooke/constraints.hpp"
#include "hooke/csv.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/integrator.hpp"
#include "hooke/rigid.hpp"
#include "study/sampled_run.hpp"

namespace hooke {

namespace {
using study_detail::sampled_run;

double max_particle_error(const std::vector<double>& a, const std::vector<double>& b, double* sum_sq = nullptr) {
    double worst = 0, sum = 0;
    for (std::size_t i = 0; 3 * i < a.size(); ++i) {
        const double dx = a[3 * i] - b[3 * i], dy = a[3 * i + 1] - b[3 * i + 1], dz = a[3 * i + 2] - b[3 * i + 2];
        const double e2 = dx * dx + dy * dy + dz * dz;
        sum += e2;
        worst = std::max(worst, std::sqrt(e2));
    }
    if (sum_sq) *sum_sq = sum;
    return worst;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}
}  // namespace

StudyResult run_study(const SceneSpec& spec, const StudyOptions& opt_in) {
    StudyOptions opt = opt_in;
    if (!(opt.duration > 0) || !std::isfinite(opt.duration))
        throw std::invalid_argument("study: duration must be > 0");
    if (opt.samples < 1) throw std::invalid_argument("study: samples must be >= 1");
    if (opt.repeats < 1) throw std::invalid_argument("study: repeats must be >= 1");
    if (opt.integrators.empty())
        for (const auto& n : integrator_names())
            if (n != "dop853") opt.integrators.push_back(n);
    for (const auto& n : opt.integrators)
        if (!is_integrator(n)) throw std::invalid_argument("study: unknown integrator '" + n + "'");
    // The default steps: around the scene's dt; the constraint methods (rattle, rattle4, xpbd), which
    // are not limited by the stiffest spring, from the scene's dt up to 64 times it.
    const bool default_dts = opt.dts.empty();
    std::vector<double> large_dts;
    if (default_dts) {
        for (double f : {4.0, 2.0, 1.0, 0.5, 0.25}) opt.dts.push_back(spec.integrator.dt * f);
        for (double f : {64.0, 32.0, 16.0, 8.0, 4.0, 2.0, 1.0}) large_dts.push_back(spec.integrator.dt * f);
    }
    if (opt.tols.empty()) opt.tols = {1e-4, 1e-6, 1e-8, 1e-10};
    for (double d : opt.dts)
        if (!(d > 0) || !std::isfinite(d)) throw std::invalid_argument("study: every dt must be > 0");
    for (double t : opt.tols)
        if (!(t > 0) || !(t < 1)) throw std::invalid_argument("study: every tolerance must be in (0, 1)");

    const Model model = compile(spec);
    const State s0 = initial_state(spec, model);
    StudyResult res;
    res.scene = spec.name;
    res.duration = opt.duration;
    for (int k = 1; k <= opt.samples; ++k) res.sample_times.push_back(opt.duration * k / opt.samples);
    const std::size_t ns = res.sample_times.size();

    // The reference: DOP853 at rtol = atol = 1e-12 on the same spring model.
    auto report = [&](double f, const std::string& what) {
        if (opt.progress) opt.progress(f, what);
    };
    report(0, "dop853 reference");
    std::vector<std::vector<double>> ref(ns);
    IntegratorSpec ref_spec;
    ref_spec.name = "dop853";
    ref_spec.options = {{"rtol", 1e-12}, {"atol", 1e-12}};
    const auto rr = sampled_run(model, s0, "dop853", ref_spec, 0, res.sample_times,
                                [&](std::size_t k, const State& s) { ref[k] = s.x; });
    if (!rr.stable)
        throw std::runtime_error("study: the DOP853 reference failed at t = " + std::to_string(rr.t_end) +
                                 (rr.error.empty() ? "" : ": " + rr.error));
    res.reference_evals = rr.evals;

    // The rigid reference at T (when the body has one).
    std::vector<double> rigid_x;
    try {
        RigidBody body(model, s0);
        body.advance_to(opt.duration);
        rigid_x.resize(3 * model.n);
        body.positions(rigid_x.data());
    } catch (const std::exception& e) {
        res.rigid_note = e.what();
    }

    const Diagnostics d0 = compute_diagnostics(model, s0);
    const double e0 = d0.total;
    const double L0 = norm(d0.angular_momentum);
    const double lz0 = d0.angular_momentum[2];

    // Every (integrator, dt | tol) configuration.
    struct Config {
        std::string name;
        double dt, tol;
    };
    std::vector<Config> configs;
    for (const auto& n : opt.integrators) {
        if (make_integrator(n)->adaptive())
            for (double t : opt.tols) configs.push_back({n, 0, t});
        else
            for (double d : default_dts && (is_constraint_method(n) || n == "xpbd") ? large_dts : opt.dts)
                configs.push_back({n, d, 0});
    }
    for (std::size_t c = 0; c < configs.size(); ++c) {
        const Config& cf = configs[c];
        char label[96];
        std::snprintf(label, sizeof label, "%s %s %.3g", cf.name.c_str(), cf.tol > 0 ? "tol" : "dt",
                      cf.tol > 0 ? cf.tol : cf.dt);
        report(double(c + 1) / double(configs.size() + 1), label);
        IntegratorSpec is;
        is.name = cf.name;
        is.dt = cf.dt > 0 ? cf.dt : spec.integrator.dt;
        if (cf.tol > 0) is.options = {{"rtol", cf.tol}, {"atol", cf.tol}};
        StudyRow row;
        row.integrator = cf.name;
        row.dt = cf.dt;
        row.tol = cf.tol;
        double sum_sq = 0;
        std::size_t count = 0;
        std::vector<double> last_x;
        const auto run = sampled_run(model, s0, cf.name, is, cf.dt, res.sample_times, [&](std::size_t k, const State& s) {
            double sq = 0;
            const double worst = max_particle_error(s.x, ref[k], &sq);
            sum_sq += sq;
            count += model.n;
            if (k + 1 == ns) row.max_error = worst;
            const Diagnostics d = compute_diagnostics(model, s);
            row.energy_drift = std::max(row.energy_drift, std::fabs(d.total - e0));
            row.lz_drift = std::max(row.lz_drift, std::fabs(d.angular_momentum[2] - lz0) / (L0 > 0 ? L0 : 1.0));
            if (L0 > 0) row.spin.push_back(norm(d.angular_momentum) / L0);
            last_x = s.x;
        });
        row.stable = run.stable;
        row.t_end = run.t_end;
        row.force_evals = run.evals;
        row.steps = run.steps;
        row.rejected = run.rejected;
        row.solver_iterations = run.iterations;
        row.rms_error = count ? std::sqrt(sum_sq / double(count)) : std::numeric_limits<double>::quiet_NaN();
        if (!run.stable) {
            row.max_error = row.rms_error = std::numeric_limits<double>::quiet_NaN();
        }
        row.rigid_error = (run.stable && !rigid_x.empty()) ? max_particle_error(last_x, rigid_x)
                                                           : std::numeric_limits<double>::quiet_NaN();
        std::vector<double> walls = {run.wall_s};
        if (run.stable)
            for (int r = 1; r < opt.repeats; ++r)
                walls.push_back(sampled_run(model, s0, cf.name, is, cf.dt, res.sample_times, {}).wall_s);
        row.wall_s = median(walls);
        res.rows.push_back(std::move(row));
    }
    report(1, "done");
    return res;
}

std::string study_csv(const StudyResult& r) {
    std::string out =
        "integrator,dt,tol,stable,t_end,max_error,rms_error,rigid_error,energy_drift,lz_drift,force_evals,steps,"
        "rejected,solver_iterations,wall_s\n";
    for (const auto& row : r.rows) {
        CsvRow c(out);
        c.text(row.integrator).number(row.dt).number(row.tol).flag(row.stable);
        for (double x : {row.t_end, row.max_error, row.rms_error, row.rigid_error, row.energy_drift, row.lz_drift}) c.number(x);
        c.integer(row.force_evals).integer(row.steps).integer(row.rejected).integer(row.solver_iterations);
        c.number(row.wall_s).end();
    }
    return out;
}

std::string spin_csv(const StudyResult& r) {
    std::string out = "integrator,dt,tol,t,L_over_L0\n";
    for (const auto& row : r.rows) {
        if (!row.stable) continue;
        for (std::size_t k = 0; k < row.spin.size() && k < r.sample_times.size(); ++k)
            CsvRow(out).text(row.integrator).number(row.dt).number(row.tol).number(r.sample_times[k]).number(row.spin[k], 12).end();
    }
    return out;
}

}  // namespace hooke
