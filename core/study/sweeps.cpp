// Stiffness and resolution sweeps of the study (hooke/study.hpp).
#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "hooke/csv.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/integrator.hpp"
#include "hooke/observables.hpp"
#include "hooke/rigid.hpp"
#include "hooke/study.hpp"
#include "study/sampled_run.hpp"

namespace hooke {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

std::vector<RigidityRow> rigidity_sweep(const SceneSpec& spec_in, const std::vector<double>& ks,
                                        const std::vector<std::string>& integrators, double duration,
                                        const std::function<void(double, const std::string&)>& progress) {
    std::vector<RigidityRow> rows;
    std::size_t done = 0;
    // A scene that starts stretched as its spin needs (the tops) is stretched again for every k,
    // so each k starts without ringing as the lesson does; other scenes keep their positions.
    const std::optional<RigidMotion> motion = equilibrium_motion(spec_in);
    for (double k : ks) {
        if (!(k > 0)) throw std::invalid_argument("rigidity sweep: every k must be > 0");
        SceneSpec spec = spec_in;
        for (auto& s : spec.springs) s.k = k;
        if (motion) start_in_rigid_motion(spec, motion->origin, motion->velocity, motion->omega);
        const Model model = compile(spec);
        const State s0 = initial_state(spec, model);
        RigidBody body(model, s0);
        body.advance_to(duration);
        std::vector<double> rigid_x(3 * model.n);
        body.positions(rigid_x.data());
        const StabilityReport adv = advise(model, s0);
        const auto* rk4 = adv.find("rk4");
        for (const auto& name : integrators) {
            if (progress) {
                char label[96];
                std::snprintf(label, sizeof label, "%s k %.3g", name.c_str(), k);
                progress(double(done++) / double(ks.size() * integrators.size()), label);
            }
            auto probe = make_integrator(name);
            if (probe->adaptive()) continue;  // a tolerance, not a step, sets their cost
            const auto* lim = adv.find(name);
            // 0.5 of the advised stable dt; unconditionally stable methods at RK4's (inf otherwise).
            double dt = lim && std::isfinite(lim->stable_dt) && lim->stable_dt > 0 ? 0.5 * lim->stable_dt
                                                                                  : (rk4 ? 0.5 * rk4->stable_dt : 1e-4);
            if (lim && lim->stable_dt == 0) continue;  // never stable (explicit Euler, undamped)
            RigidityRow row;
            row.k = k;
            row.integrator = name;
            row.dt = dt;
            IntegratorSpec is;
            is.name = name;
            is.dt = dt;
            std::vector<double> last;
            const auto run = study_detail::sampled_run(model, s0, name, is, dt, {duration},
                                                       [&](std::size_t, const State& s) { last = s.x; });
            row.stable = run.stable;
            row.force_evals = run.evals;
            row.wall_s = run.wall_s;
            if (run.stable) {
                double worst = 0;
                for (std::size_t i = 0; i < model.n; ++i) {
                    double e2 = 0;
                    for (int d = 0; d < 3; ++d) e2 += std::pow(last[3 * i + d] - rigid_x[3 * i + d], 2);
                    worst = std::max(worst, std::sqrt(e2));
                }
                row.rigid_error = worst;
                row.orientation_deg = orientation_difference_deg(model, last.data(), rigid_x.data());
            } else {
                row.rigid_error = row.orientation_deg = kNaN;
            }
            rows.push_back(row);
        }
    }
    return rows;
}

std::string rigidity_csv(const std::vector<RigidityRow>& rows) {
    std::string out = "k,integrator,dt,stable,rigid_error,orientation_deg,force_evals,wall_s\n";
    for (const auto& r : rows)
        CsvRow(out).number(r.k).text(r.integrator).number(r.dt).flag(r.stable).number(r.rigid_error)
            .number(r.orientation_deg).integer(r.force_evals).number(r.wall_s).end();
    return out;
}

std::vector<ResolutionRow> resolution_sweep(const std::string& kind, double duration,
                                            const std::function<void(double, const std::string&)>& progress) {
    std::vector<std::pair<std::string, SceneSpec>> models;
    std::string analysis;
    if (kind == "top") {
        for (int n : {3, 4, 6, 12, 24, 48}) {
            TopParams p;
            p.n = n;
            models.emplace_back("top n=" + std::to_string(n), make_top(p));
        }
        analysis = "top";
    } else if (kind == "cube") {
        for (int l : {1, 2, 3}) {
            CubeParams p;
            p.lattice = l;
            models.emplace_back("cube lattice=" + std::to_string(l), make_cube(p));
        }
        analysis = "pendulum";
    } else {
        throw std::invalid_argument("resolution sweep: kind must be 'top' or 'cube', got '" + kind + "'");
    }
    std::vector<ResolutionRow> rows;
    for (std::size_t i = 0; i < models.size(); ++i) {
        auto& [label, spec] = models[i];
        if (progress) progress(double(i) / double(models.size()), label);
        const Model model = compile(spec);
        const State s0 = initial_state(spec, model);
        const StabilityReport adv = advise(model, s0);
        const double stable = adv.find("rk4") ? adv.find("rk4")->stable_dt : spec.integrator.dt;
        // Run every model safely inside RK4's limit (finer models have lighter particles).
        spec.integrator.name = "rk4";
        spec.integrator.dt = std::min(spec.integrator.dt, 0.5 * stable);
        // A period needs two upward crossings: the cube pendulum (T ~ 2.4 s) runs at least 6 s.
        const double run_for = analysis == "pendulum" ? std::max(duration, 6.0) : duration;
        const LessonReport rep = analyze_lesson(spec, analysis, run_for);
        // Cost of one simulated second with RK4 at 0.8 of the stable dt.
        IntegratorSpec is;
        is.name = "rk4";
        is.dt = 0.8 * stable;
        const auto run = study_detail::sampled_run(model, s0, "rk4", is, is.dt, {1.0}, {});
        for (const auto& o : rep.observables) {
            if (std::isnan(o.theory) || o.key.find("drift") != std::string::npos) continue;
            ResolutionRow r;
            r.model = label;
            r.particles = model.n;
            r.springs = model.n_springs();
            r.observable = o.key;
            r.value = o.value;
            r.theory = o.theory;
            r.error = o.error();
            r.stable_dt = stable;
            r.cost_per_second = run.wall_s;
            r.spring_evals_per_second = run.evals * model.n_springs();
            rows.push_back(r);
        }
    }
    return rows;
}

std::string resolution_csv(const std::vector<ResolutionRow>& rows) {
    std::string out = "model,particles,springs,observable,value,theory,error,stable_dt,cost_per_second,spring_evals_per_second\n";
    for (const auto& r : rows)
        CsvRow(out).text(r.model).integer(r.particles).integer(r.springs).text(r.observable).number(r.value, 9)
            .number(r.theory, 9).number(r.error).number(r.stable_dt).number(r.cost_per_second)
            .integer(r.spring_evals_per_second).end();
    return out;
}

}  // namespace hooke
