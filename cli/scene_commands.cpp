// hooke info | run | validate | hash: commands that load one scene file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "hooke/simulation.hpp"
#include "hooke/theory.hpp"
#include "hooke/run_csv.hpp"

namespace hooke::cli {

namespace {

Simulation load(const std::string& path) { return Simulation::from_json_text(read_file(path)); }

/// The scene, with `--accuracy TARGET [--measure position|observable] [--horizon T]` turning its
/// integrator into "auto".
Simulation load_with_accuracy(const std::string& path, const Args& args) {
    const auto target = args.number("accuracy");
    if (!target) {
        if (args.value("horizon")) throw UsageError("--horizon: only with --accuracy");
        if (args.value("measure")) throw UsageError("--measure: only with --accuracy");
        return load(path);
    }
    const auto measure = args.value("measure");
    if (measure && *measure != "position" && *measure != "observable")
        throw UsageError("--measure: \"position\" (particle position error [m]) or \"observable\" (relative error of "
                         "the period, or a top's nutation period and precession rate), got \"" + *measure + "\"");
    if (measure && *measure == "observable" && args.value("horizon"))
        throw UsageError("--horizon: not with --measure observable (its horizon is whole cycles of the observables)");
    if (args.value("integrator")) throw UsageError("--accuracy picks the integrator: drop --integrator");
    SceneSpec spec = parse_scene(read_file(path));
    if (auto dt = args.number("dt")) spec.integrator.dt = *dt;
    spec.integrator.name = "auto";
    spec.integrator.options = {{"target", *target}};
    if (auto h = args.number("horizon")) spec.integrator.options["horizon"] = *h;
    spec.integrator.text_options.clear();
    if (measure) spec.integrator.text_options["measure"] = *measure;
    return Simulation(std::move(spec));
}

nlohmann::json auto_json(const AutoChoice& c) {
    nlohmann::json j;
    j["integrator"] = c.spec.name;
    j["dt"] = c.spec.dt;
    j["options"] = c.spec.options;
    j["target"] = c.target;
    j["horizon"] = c.horizon;
    j["met"] = c.met;
    j["predicted_error"] = c.predicted_error;
    j["evals_per_second"] = c.work_per_second;
    j["wall_per_second"] = c.wall_per_second;
    j["pilots"] = c.pilots.size();
    j["summary"] = c.summary();
    j["measure"] = c.measure;
    if (c.measure == "observable") {
        j["cycles"] = c.cycles;
        for (std::size_t i = 0; i < c.observables.size(); ++i)
            j["observables"][c.observables[i]] = {{"reference", c.reference_values[i]},
                                                  {"predicted", i < c.predicted_values.size() ? c.predicted_values[i] : std::nan("")}};
    }
    return j;
}

/// Apply --integrator and --dt overrides (validated like live edits).
void apply_overrides(Simulation& sim, const Args& args) {
    if (auto name = args.value("integrator")) {
        if (!is_integrator(*name)) {
            std::string known;
            for (const auto& n : integrator_names()) known += (known.empty() ? "" : ", ") + n;
            throw UsageError("--integrator: unknown integrator '" + *name + "' (known: " + known + ")");
        }
        sim.set_integrator(*name);
    }
    if (auto dt = args.number("dt")) sim.set_dt(*dt);
}

nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json mat(const Mat3& m) {
    return nlohmann::json::array({{m[0], m[1], m[2]}, {m[3], m[4], m[5]}, {m[6], m[7], m[8]}});
}

}  // namespace

namespace {
nlohmann::json warnings_json(const StabilityReport& r) {
    nlohmann::json w = nlohmann::json::array();
    for (const auto& x : r.warnings)
        w.push_back({{"code", x.code}, {"message", x.message}, {"value", finite_or_null(x.value)}, {"limit", x.limit}});
    return w;
}
}  // namespace

int cmd_info(int argc, char** argv) {
    Args args(argc, argv, 2, {"accuracy", "measure", "horizon"}, {"json"});
    const std::string path = args.positional(0, "SCENE");
    Simulation sim = load_with_accuracy(path, args);
    const Model& m = sim.model();
    const Diagnostics d = sim.diagnostics();
    const StabilityReport adv = sim.advisor();
    const theory::RigidParams rp = theory::rigid_params(m, sim.state());
    // What a constraint method (rattle, rattle4, xpbd) would make of the springs.
    const auto chosen = select_constraints(m.integrator.constraints, m.spring_k, m.spring_rigid);
    std::size_t n_rigid = 0, n_dashpots = 0;
    for (std::size_t k = 0; k < chosen.size(); ++k) {
        n_rigid += chosen[k];
        if (chosen[k] && m.spring_c[k] > 0) ++n_dashpots;
    }
    // How rattle and rattle4 would treat the planes (integrator option planes).
    const auto planes_opt = m.integrator.text_options.find("planes");
    const std::string plane_model =
        planes_are_constraints("rattle", planes_opt == m.integrator.text_options.end() ? "" : planes_opt->second)
            ? "constraint"
            : "penalty";
    const std::string dashpot_note =
        n_dashpots == 0 ? std::string()
                        : std::to_string(n_dashpots) + " of the springs made constraints have dashpots (c > 0): a rigid "
                          "spring does not change length, so its dashpot does no work and is ignored";
    if (args.flag("json")) {
        nlohmann::json j;
        j["name"] = sim.spec().name;
        j["particles"] = m.n;
        j["free_particles"] = m.n_free;
        j["pinned_particles"] = m.n - m.n_free;
        j["springs"] = m.n_springs();
        j["planes"] = m.planes.size();
        j["mass"] = d.mass;
        j["com"] = d.com;
        j["inertia_com"] = mat(d.inertia);
        j["inertia_pivot"] = mat(rp.inertia_pivot);
        j["pivot"] = m.pivot >= 0 ? nlohmann::json(m.ids[std::size_t(m.pivot)]) : nlohmann::json(nullptr);
        j["force_terms"] = m.active_terms();
        j["integrator"] = sim.spec().integrator.name;
        j["dt"] = sim.dt();
        j["omega_max"] = adv.omega_max;
        j["zeta"] = adv.zeta;
        j["omega_body"] = adv.omega_body;
        j["omega_contact"] = adv.omega_contact;
        j["omega_step"] = adv.omega_step;
        j["max_strain"] = adv.max_strain;
        j["pilot_strain"] = finite_or_null(adv.pilot_strain);
        nlohmann::json sd = nlohmann::json::object(), ho = nlohmann::json::object(), basis = nlohmann::json::object();
        for (const auto& l : adv.limits) {
            sd[l.integrator] = finite_or_null(l.stable_dt);
            ho[l.integrator] = finite_or_null(l.h_omega);
            basis[l.integrator] = l.basis;
        }
        j["stable_dt"] = sd;
        j["h_omega_limit"] = ho;
        j["stable_dt_basis"] = basis;
        j["warnings"] = warnings_json(adv);
        nlohmann::json notes = nlohmann::json::object();
        for (const auto& l : adv.limits)
            if (!l.note.empty()) notes[l.integrator] = l.note;
        j["limit_notes"] = notes;
        nlohmann::json limited = nlohmann::json::array();
        for (const auto& l : adv.limits)
            if (l.work_limited) limited.push_back(l.integrator);
        j["advisor_work"] = adv.work;
        j["advisor_work_budget"] = adv.work_budget;
        j["work_limited"] = limited;
        j["constraints"] = {{"springs", n_rigid}, {"ignored_dashpots", n_dashpots}, {"note", dashpot_note}, {"planes", plane_model}};
        if (sim.auto_choice()) j["auto"] = auto_json(*sim.auto_choice());
        std::printf("%s\n", j.dump(2).c_str());
        return kExitOk;
    }
    std::printf("scene          %s\n", sim.spec().name.empty() ? path.c_str() : sim.spec().name.c_str());
    std::printf("particles      %zu (%zu free, %zu pinned)\n", m.n, m.n_free, m.n - m.n_free);
    std::printf("springs        %zu\nplanes         %zu\n", m.n_springs(), m.planes.size());
    std::printf("mass           %.6g kg\n", d.mass);
    std::printf("centre of mass (%.6g, %.6g, %.6g) m\n", d.com[0], d.com[1], d.com[2]);
    auto print_mat = [](const char* title, const Mat3& I) {
        std::printf("%s\n", title);
        for (int r = 0; r < 3; ++r) std::printf("  [%12.6g %12.6g %12.6g]\n", I[3 * r], I[3 * r + 1], I[3 * r + 2]);
    };
    print_mat("inertia about the centre of mass [kg m^2]", d.inertia);
    if (m.pivot >= 0) print_mat(("inertia about the pivot '" + m.ids[std::size_t(m.pivot)] + "' [kg m^2]").c_str(), rp.inertia_pivot);
    std::string terms;
    for (const auto& t : m.active_terms()) terms += (terms.empty() ? "" : ", ") + t;
    std::printf("force terms    %s\n", terms.c_str());
    std::printf("integrator     %s, dt = %.4g s\n", sim.spec().integrator.name.c_str(), sim.dt());
    if (sim.auto_choice()) std::printf("%s\n", sim.auto_choice()->summary().c_str());
    std::printf("omega_max      %.6g rad/s (damping ratio %.3g of that mode)\n", adv.omega_max, adv.zeta);
    std::printf("omega_body     %.6g rad/s (step limited by omega_max + omega_body = %.6g rad/s)\n", adv.omega_body,
                adv.omega_step);
    std::printf("max strain     %.3g now, %.3g in the pilot run\n", adv.max_strain, adv.pilot_strain);
    std::printf("%-18s %12s %14s %10s %7s\n", "integrator", "h*omega lim", "stable dt [s]", "dt/stable", "basis");
    for (const auto& l : adv.limits) {
        const double ratio = sim.dt() / l.stable_dt;
        std::printf("%-18s %12.4g %14.4g %10s %7s\n", l.integrator.c_str(), l.h_omega, l.stable_dt,
                    std::isfinite(ratio) ? (std::to_string(ratio).substr(0, 6)).c_str() : "-", l.basis.c_str());
    }
    for (const auto& w : adv.warnings) std::printf("warning        %s: %s\n", w.code.c_str(), w.message.c_str());
    for (const auto& l : adv.limits)
        if (!l.note.empty()) std::printf("note: %s\n", l.note.c_str());
    std::string limited;
    for (const auto& l : adv.limits)
        if (l.work_limited) limited += (limited.empty() ? "" : ", ") + l.integrator;
    std::printf("advisor work   %.3g spring evaluations (budget %.3g)%s%s\n", adv.work, adv.work_budget,
                limited.empty() ? "" : "; out of budget before its pilots were done: ", limited.c_str());
    std::printf("constraints    rattle, rattle4: %zu of %zu springs rigid\n", n_rigid, m.n_springs());
    if (!m.planes.empty())
        std::printf("planes         rattle, rattle4: %s\n",
                    plane_model == "constraint" ? "inequality constraints (option planes = \"constraint\", the default)"
                                                : "penalty forces with their barrier (option planes = \"penalty\")");
    if (!dashpot_note.empty()) std::printf("note: %s\n", dashpot_note.c_str());
    return kExitOk;
}

int cmd_run(int argc, char** argv) {
    Args args(argc, argv, 2, {"integrator", "dt", "duration", "every", "csv", "accuracy", "measure", "horizon"}, {}, {"track"});
    const std::string path = args.positional(0, "SCENE");
    Simulation sim = load_with_accuracy(path, args);
    if (sim.auto_choice()) std::fprintf(stderr, "%s\n", sim.auto_choice()->summary().c_str());
    else apply_overrides(sim, args);
    RunCsvOptions opt;
    opt.duration = args.number("duration").value_or(1.0);
    opt.every = args.number("every").value_or(0.01);
    opt.track = args.values("track");
    for (const auto& id : opt.track)
        if (sim.model().index_of(id) < 0) throw UsageError("--track: no particle with id '" + id + "'");
    const RunCsvResult r = run_csv(sim, opt);
    if (auto file = args.value("csv")) {
        std::ofstream out(*file, std::ios::binary);
        if (!out) throw std::runtime_error("cannot write " + *file);
        out << r.csv;
        if (!out) throw std::runtime_error("cannot write " + *file);
    } else {
        std::fwrite(r.csv.data(), 1, r.csv.size(), stdout);
    }
    if (is_constraint_method(sim.spec().integrator.name)) {
        // The projections' work and how well the constraints held, on stderr (stdout is the CSV).
        const double steps = double(std::max<std::uint64_t>(sim.steps_taken(), 1));
        std::fprintf(stderr, "%s: %llu steps, %.3g projection sweeps per step, max constraint residual %.3g\n",
                     sim.spec().integrator.name.c_str(), static_cast<unsigned long long>(sim.steps_taken()),
                     double(sim.solver_iterations()) / steps, sim.max_constraint_residual());
    }
    if (r.status == "unstable") {
        std::fprintf(stderr, "%s\n", r.message.c_str());
        return kExitUnstable;
    }
    return kExitOk;
}

int cmd_validate(int argc, char** argv) {
    Args args(argc, argv, 2, {});
    const std::string path = args.positional(0, "SCENE");
    const auto issues = validate_scene(read_file(path));
    if (!issues.empty()) {
        for (const auto& i : issues) std::fprintf(stderr, "%s\n", i.to_string().c_str());
        return kExitBadInput;
    }
    const SceneSpec spec = parse_scene(read_file(path));
    // What only the integrator can say: its options, and whether it can run this model.
    try {
        if (spec.integrator.name == "auto") (void)auto_options(spec.integrator);
        else make_integrator(spec.integrator.name, spec.integrator)->check_model(compile(spec));
    } catch (const AutoOptionError& e) {
        std::fprintf(stderr, "/integrator/options/%s: %s\n", e.option.c_str(), e.what());
        return kExitBadInput;
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "/integrator/options: %s\n", e.what());
        return kExitBadInput;
    } catch (const SceneError& e) {
        for (const auto& i : e.issues()) std::fprintf(stderr, "%s\n", i.to_string().c_str());
        return kExitBadInput;
    }
    std::printf("ok: %zu particles, %zu springs, %zu planes\n", spec.particles.size(), spec.springs.size(), spec.planes.size());
    return kExitOk;
}

int cmd_hash(int argc, char** argv) {
    Args args(argc, argv, 2, {"steps", "integrator", "dt"});
    const std::string path = args.positional(0, "SCENE");
    const auto steps = args.integer("steps", 0);
    if (!steps) throw UsageError("--steps N is required");
    Simulation sim = load(path);
    apply_overrides(sim, args);
    sim.step(std::size_t(*steps));
    std::printf("%s\n", hash_hex(sim.hash()).c_str());
    if (sim.blowup()) {
        std::fprintf(stderr, "%s\n", sim.blowup()->message.c_str());
        return kExitUnstable;
    }
    return kExitOk;
}

}  // namespace hooke::cli
