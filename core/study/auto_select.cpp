// The accuracy dial (hooke/auto_select.hpp): pilot runs of every candidate against one DOP853
// reference of the scene, the cheapest that meets the target wins.
#include "hooke/auto_select.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "hooke/integrator.hpp"
#include "hooke/model.hpp"
#include "study/sampled_run.hpp"

namespace hooke {

namespace {
std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}
}  // namespace

AutoOptions auto_options(const IntegratorSpec& spec) {
    AutoOptions o;
    bool has_target = false;
    for (const auto& [key, value] : spec.options) {
        if (key == "target") {
            if (!(value > 0) || !std::isfinite(value))
                throw std::invalid_argument("auto: option 'target' must be a position error > 0 [m], got " + num(value));
            o.target = value;
            has_target = true;
        } else if (key == "horizon") {
            if (!(value > 0) || !(value <= 10))
                throw std::invalid_argument("auto: option 'horizon' must be in (0, 10] [s], got " + num(value));
            o.horizon = value;
        } else if (key == "samples") {
            if (!(value >= 1 && value <= 1000) || value != std::floor(value))
                throw std::invalid_argument("auto: option 'samples' must be a whole number in [1, 1000], got " + num(value));
            o.samples = int(value);
        } else {
            throw std::invalid_argument("auto: unknown option '" + key + "' (known: target, horizon, samples)");
        }
    }
    if (!has_target) throw std::invalid_argument("auto: option 'target' (the position error accepted [m]) is required");
    return o;
}

struct AutoReference::Impl {
    AutoOptions options;
    Model model;
    State s0;
    std::vector<double> times;
    std::vector<std::vector<double>> ref;
    std::uint64_t ref_work = 0;
};

AutoReference::AutoReference(const SceneSpec& spec, const AutoOptions& options) : impl_(new Impl) {
    Impl& d = *impl_;
    d.options = options;
    d.model = compile(spec);
    d.s0 = initial_state(spec, d.model);
    for (int k = 1; k <= options.samples; ++k) d.times.push_back(options.horizon * k / options.samples);
    d.ref.resize(d.times.size());
    IntegratorSpec rs;
    rs.name = "dop853";
    rs.options = {{"rtol", 1e-12}, {"atol", 1e-12}};
    const auto r = study_detail::sampled_run(d.model, d.s0, "dop853", rs, 0, d.times,
                                             [&](std::size_t k, const State& s) { d.ref[k] = s.x; });
    if (!r.stable) {
        delete impl_;
        throw std::invalid_argument("auto: the DOP853 reference of this scene failed (" + r.error + ")");
    }
    d.ref_work = r.evals + r.iterations;
}

AutoReference::~AutoReference() { delete impl_; }
std::uint64_t AutoReference::reference_work() const { return impl_->ref_work; }
const AutoOptions& AutoReference::options() const { return impl_->options; }

AutoPilot AutoReference::measure(const IntegratorSpec& spec) const {
    const Impl& d = *impl_;
    AutoPilot p;
    p.spec = spec;
    double worst = 0;
    const auto r = study_detail::sampled_run(d.model, d.s0, spec.name, spec, spec.dt, d.times, [&](std::size_t k, const State& s) {
        for (std::size_t i = 0; i < s.x.size(); i += 3) {
            const double dx = s.x[i] - d.ref[k][i], dy = s.x[i + 1] - d.ref[k][i + 1], dz = s.x[i + 2] - d.ref[k][i + 2];
            worst = std::max(worst, std::sqrt(dx * dx + dy * dy + dz * dz));
        }
    });
    p.stable = r.stable;
    p.error = r.stable ? worst : std::numeric_limits<double>::infinity();
    p.work = r.evals + r.iterations;
    p.work_per_second = double(p.work) / d.options.horizon;
    p.wall_s = r.wall_s;
    p.meets = p.stable && p.error <= d.options.target;
    return p;
}

AutoChoice choose_integrator(const SceneSpec& spec, const AutoOptions& opt) {
    if (!(opt.target > 0) || !(opt.horizon > 0) || opt.samples < 1)
        throw std::invalid_argument("auto: target, horizon and samples must be > 0");
    std::vector<std::string> names = opt.candidates.empty() ? integrator_names() : opt.candidates;
    for (const auto& n : names)
        if (!is_integrator(n)) throw std::invalid_argument("auto: unknown candidate '" + n + "'");
    AutoReference ref(spec, opt);
    AutoChoice c;
    c.target = opt.target;
    c.horizon = opt.horizon;
    c.reference_work = ref.reference_work();
    long best = -1, closest = -1;  // closest: the most accurate stable pilot, when none meets the target
    auto consider = [&](const AutoPilot& p) {
        c.pilots.push_back(p);
        const long q = long(c.pilots.size()) - 1;
        if (p.meets && (best < 0 || p.work < c.pilots[std::size_t(best)].work)) best = q;
        if (p.stable && (closest < 0 || p.error < c.pilots[std::size_t(closest)].error)) closest = q;
    };
    auto best_work = [&] { return c.pilots[std::size_t(best)].work; };
    const double springs = double(std::max<std::size_t>(compile(spec).n_springs(), 1));
    double spent = double(ref.reference_work()) * springs;
    auto affordable = [&](double work) { return spent + work * springs <= opt.max_spring_evals; };
    for (const auto& name : names) {
        const bool adaptive = make_integrator(name)->adaptive();
        if (adaptive) {
            for (double tol = 1e-3; tol >= 1e-12 * 0.99; tol /= 10) {
                IntegratorSpec is;
                is.name = name;
                is.dt = spec.integrator.dt;
                is.options = {{"rtol", tol}, {"atol", tol}};
                if (!affordable(0)) break;
                consider(ref.measure(is));
                const AutoPilot& p = c.pilots.back();
                spent += double(p.work) * springs;
                if (p.meets) break;
                if (best >= 0 && p.work >= best_work()) break;  // tighter tolerances only cost more
            }
        } else {
            for (int j = 6; j >= -6; --j) {
                IntegratorSpec is;
                is.name = name;
                is.dt = std::ldexp(spec.integrator.dt, j);
                const double steps = opt.horizon / is.dt;
                if (steps > double(opt.max_steps)) break;
                const double estimate = double(std::max(make_integrator(name)->evals_per_step(), 1)) * steps;
                if (best >= 0 && estimate >= double(best_work())) break;
                if (!affordable(estimate)) break;
                consider(ref.measure(is));
                spent += double(c.pilots.back().work) * springs;
                if (c.pilots.back().meets) break;
            }
        }
    }
    if (best < 0 && closest < 0) throw std::invalid_argument("auto: no candidate integrator ran this scene stably over the horizon");
    const AutoPilot& pick = c.pilots[std::size_t(best >= 0 ? best : closest)];
    c.met = best >= 0;
    c.spec = pick.spec;
    c.predicted_error = pick.error;
    c.work_per_second = pick.work_per_second;
    c.wall_per_second = pick.wall_s / opt.horizon;
    return c;
}

std::string AutoChoice::summary() const {
    const bool adaptive = spec.options.count("rtol") != 0;
    std::string s = "auto: " + spec.name + (adaptive ? " tol " + num(spec.options.at("rtol")) : " dt " + num(spec.dt) + " s") +
                    ", predicted error " + num(predicted_error) + " m over " + num(horizon) + " s (target " + num(target) +
                    " m" + (met ? "" : ", not met: the most accurate pilot") + "), " + num(work_per_second) +
                    " evaluations per simulated second, " + std::to_string(pilots.size()) + " pilots";
    return s;
}

SceneSpec resolve_auto(SceneSpec spec, AutoChoice* choice) {
    if (spec.integrator.name != "auto") {
        if (choice) {
            *choice = AutoChoice{};
            choice->spec = spec.integrator;
        }
        return spec;
    }
    const AutoOptions o = auto_options(spec.integrator);
    AutoChoice c = choose_integrator(spec, o);
    spec.integrator = c.spec;
    if (choice) *choice = std::move(c);
    return spec;
}

}  // namespace hooke
