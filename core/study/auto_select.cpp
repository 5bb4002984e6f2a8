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
#include "hooke/readouts.hpp"
#include "study/sampled_run.hpp"

namespace hooke {

namespace {
std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The observables of measure "observable", read from the page's readouts once `need` whole
/// cycles are counted: a top's nutation period and mean precession rate, else the period of the
/// centre of mass along `axis` (-1: the axis it moves most along, fixed by the reference's run).
class ObservableMeter {
public:
    ObservableMeter(const Model& m, const State& s0, std::size_t need, int axis) : need_(need) {
        top_ = m.role_pivot >= 0 && m.role_axis >= 0;
        ro_.choose("", axis);
        ro_.restart(m);
        ro_.observe(m, s0);
    }
    /// After each step; true once the values are read (then they stay as read).
    bool step(const Model& m, const State& s) {
        if (done_) return true;
        ro_.observe(m, s);
        const ReadoutValues v = ro_.values();
        const std::size_t counted = top_ ? v.nutation_cycles : v.period_cycles;
        most_ = std::max(most_, counted);
        if (counted < need_) return false;
        done_ = true;
        t_done_ = s.t;
        axis_ = v.period_axis;
        values_ = top_ ? std::vector<double>{v.nutation_period, v.precession_rate} : std::vector<double>{v.period};
        return true;
    }
    bool done() const { return done_; }
    double t_done() const { return t_done_; }
    int axis() const { return axis_; }
    std::size_t most_cycles() const { return most_; }
    const std::vector<double>& values() const { return values_; }
    static std::vector<std::string> names(const Model& m) {
        if (m.role_pivot >= 0 && m.role_axis >= 0) return {"nutation_period", "precession_rate"};
        return {"period"};
    }

private:
    Readouts ro_;
    std::size_t need_, most_ = 0;
    bool top_ = false, done_ = false;
    double t_done_ = kNaN;
    int axis_ = -1;
    std::vector<double> values_;
};

std::string label_of(const std::string& name) {
    if (name == "nutation_period") return "nutation period";
    if (name == "precession_rate") return "precession rate";
    return "period";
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
        } else if (key == "cycles") {
            if (!(value >= 1 && value <= 20) || value != std::floor(value))
                throw AutoOptionError("cycles", "auto: option 'cycles' must be a whole number in [1, 20], got " + num(value));
            o.cycles = int(value);
        } else {
            throw std::invalid_argument("auto: unknown option '" + key + "' (known: target, horizon, samples, measure, cycles)");
        }
    }
    if (const auto it = spec.text_options.find("measure"); it != spec.text_options.end()) {
        if (it->second != "position" && it->second != "observable")
            throw AutoOptionError("measure", "auto: option 'measure' must be \"position\" or \"observable\", got \"" +
                                                 it->second + "\"");
        o.measure = it->second;
    }
    if (!has_target) throw std::invalid_argument("auto: option 'target' (the position error accepted [m]) is required");
    if (o.measure == "observable") {
        for (const char* k : {"horizon", "samples"})
            if (spec.options.count(k))
                throw AutoOptionError("measure", std::string("auto: option '") + k +
                                                     "' does not go with measure \"observable\" (its horizon is set by "
                                                     "'cycles': whole cycles of the observables)");
    } else if (spec.options.count("cycles")) {
        throw AutoOptionError("cycles", "auto: option 'cycles' goes with measure \"observable\" only");
    }
    return o;
}

struct AutoReference::Impl {
    AutoOptions options;
    Model model;
    State s0;
    std::vector<double> times;
    std::vector<std::vector<double>> ref;
    std::uint64_t ref_work = 0;
    double horizon = 0;
    // measure "observable"
    std::vector<std::string> names;
    std::vector<double> ref_values;
    int axis = -1;
    void observable_reference();
};

void AutoReference::Impl::observable_reference() {
    IntegratorSpec rs;
    rs.name = "dop853";
    rs.options = {{"rtol", 1e-12}, {"atol", 1e-12}};
    names = ObservableMeter::names(model);
    ObservableMeter meter(model, s0, std::size_t(options.cycles), -1);
    const double springs = double(std::max<std::size_t>(model.n_springs(), 1));
    std::uint64_t evals = 0;
    bool costly = false;
    const auto r = study_detail::sampled_run(model, s0, "dop853", rs, 0, {options.max_horizon}, {}, 10, [&](const State& s) {
        ++evals;  // a lower bound (one per accepted step) that stops a reference past the budget
        if (double(evals) * springs > options.max_spring_evals) {
            costly = true;
            return false;
        }
        return !meter.step(model, s);
    });
    std::string what = label_of(names[0]);
    if (!r.stable)
        throw AutoOptionError("measure", "auto: the DOP853 reference of this scene failed (" + r.error + ")");
    if (costly)
        throw AutoOptionError("measure", "auto: measure \"observable\": the DOP853 reference passed the budget of " +
                                             num(options.max_spring_evals) + " spring evaluations before counting " +
                                             std::to_string(options.cycles) + " cycles of the " + what);
    if (!meter.done())
        throw AutoOptionError("measure", "auto: measure \"observable\": the DOP853 reference counted " +
                                             std::to_string(meter.most_cycles()) + " whole cycles of the " + what + " in " +
                                             num(options.max_horizon) + " s, not the " + std::to_string(options.cycles) +
                                             " it needs (use measure \"position\" for this scene)");
    ref_work = r.evals + r.iterations;
    ref_values = meter.values();
    axis = meter.axis();
    horizon = 1.1 * meter.t_done();
    for (std::size_t i = 0; i < ref_values.size(); ++i)
        if (!std::isfinite(ref_values[i]) || ref_values[i] == 0)
            throw AutoOptionError("measure", "auto: measure \"observable\": the reference's " + label_of(names[i]) +
                                                 " is " + num(ref_values[i]) + ", no relative error can be taken");
}

AutoReference::AutoReference(const SceneSpec& spec, const AutoOptions& options) : impl_(new Impl) {
    Impl& d = *impl_;
    d.options = options;
    d.model = compile(spec);
    d.s0 = initial_state(spec, d.model);
    d.horizon = options.horizon;
    if (options.measure == "observable") {
        try {
            d.observable_reference();
        } catch (...) {
            delete impl_;
            throw;
        }
        return;
    }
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
double AutoReference::horizon() const { return impl_->horizon; }
const std::vector<std::string>& AutoReference::observables() const { return impl_->names; }
const std::vector<double>& AutoReference::reference_values() const { return impl_->ref_values; }

AutoPilot AutoReference::measure(const IntegratorSpec& spec) const {
    const Impl& d = *impl_;
    AutoPilot p;
    p.spec = spec;
    if (d.options.measure == "observable") {
        ObservableMeter meter(d.model, d.s0, std::size_t(d.options.cycles), d.axis);
        const auto r = study_detail::sampled_run(d.model, d.s0, spec.name, spec, spec.dt, {d.horizon}, {}, 10,
                                                 [&](const State& s) {
                                                     meter.step(d.model, s);
                                                     return true;
                                                 });
        p.stable = r.stable;
        p.values = meter.done() ? meter.values() : std::vector<double>(d.ref_values.size(), kNaN);
        double worst = 0;
        for (std::size_t i = 0; i < d.ref_values.size(); ++i) {
            const double e = std::fabs(p.values[i] - d.ref_values[i]) / std::fabs(d.ref_values[i]);
            worst = std::isfinite(e) ? std::max(worst, e) : std::numeric_limits<double>::infinity();
        }
        p.error = r.stable ? worst : std::numeric_limits<double>::infinity();
        p.work = r.evals + r.iterations;
        p.work_per_second = double(p.work) / d.horizon;
        p.wall_s = r.wall_s;
        p.meets = p.stable && p.error <= d.options.target;
        return p;
    }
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
    if (opt.measure != "position" && opt.measure != "observable")
        throw AutoOptionError("measure", "auto: measure must be \"position\" or \"observable\", got \"" + opt.measure + "\"");
    if (opt.measure == "observable" && !(opt.cycles >= 1 && opt.cycles <= 20))
        throw AutoOptionError("cycles", "auto: cycles must be a whole number in [1, 20]");
    std::vector<std::string> names = opt.candidates.empty() ? integrator_names() : opt.candidates;
    for (const auto& n : names)
        if (!is_integrator(n)) throw std::invalid_argument("auto: unknown candidate '" + n + "'");
    AutoReference ref(spec, opt);
    AutoChoice c;
    c.target = opt.target;
    c.horizon = ref.horizon();
    c.reference_work = ref.reference_work();
    c.measure = opt.measure;
    c.observables = ref.observables();
    c.reference_values = ref.reference_values();
    if (opt.measure == "observable") c.cycles = opt.cycles;
    long best = -1, closest = -1;  // closest: the most accurate stable pilot, when none meets the target
    auto consider = [&](const AutoPilot& p) {
        c.pilots.push_back(p);
        const long q = long(c.pilots.size()) - 1;
        if (p.meets && (best < 0 || p.work < c.pilots[std::size_t(best)].work)) best = q;
        if (p.stable && std::isfinite(p.error) && (closest < 0 || p.error < c.pilots[std::size_t(closest)].error)) closest = q;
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
                const double steps = c.horizon / is.dt;
                if (steps > double(opt.max_steps)) break;
                const double estimate = double(std::max(make_integrator(name)->evals_per_step(), 1)) * steps;
                if (best >= 0 && estimate >= double(best_work())) break;
                if (!affordable(estimate)) break;
                consider(ref.measure(is));
                spent += double(c.pilots.back().work) * springs;
                if (c.pilots.back().meets) break;
                // a smaller step of the same method costs more than this pilot, which already costs
                // no less than the best run found (the estimate misses substeps and solver iterations)
                if (best >= 0 && c.pilots.back().work >= best_work()) break;
            }
        }
    }
    if (best < 0 && closest < 0) throw std::invalid_argument("auto: no candidate integrator ran this scene stably over the horizon");
    const AutoPilot& pick = c.pilots[std::size_t(best >= 0 ? best : closest)];
    c.met = best >= 0;
    c.spec = pick.spec;
    c.predicted_error = pick.error;
    c.work_per_second = pick.work_per_second;
    c.wall_per_second = pick.wall_s / c.horizon;
    c.predicted_values = pick.values;
    return c;
}

std::string AutoChoice::summary() const {
    const bool adaptive = spec.options.count("rtol") != 0;
    const std::string method = "auto: " + spec.name + (adaptive ? " tol " + num(spec.options.at("rtol")) : " dt " + num(spec.dt) + " s");
    const std::string tail = std::string(met ? "" : ", not met: the most accurate pilot") + "), " + num(work_per_second) +
                             " evaluations per simulated second, " + std::to_string(pilots.size()) + " pilots";
    if (measure == "observable") {
        std::string what;
        for (std::size_t i = 0; i < observables.size(); ++i)
            what += (i ? (i + 1 == observables.size() ? " and " : ", ") : "") + label_of(observables[i]);
        return method + ", predicted error " + num(predicted_error) + " (relative) of the " + what + " over " +
               std::to_string(cycles) + " cycles, " + num(horizon) + " s (target " + num(target) + tail;
    }
    return method + ", predicted error " + num(predicted_error) + " m over " + num(horizon) + " s (target " + num(target) + " m" + tail;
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
