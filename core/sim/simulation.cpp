// Simulation: model + state + integrator + the blow-up monitor (PHYSICS.md section 3).
#include "hooke/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "forces/forces.hpp"

namespace hooke {

namespace {

/// Steps between monitor checks. Checking costs about one force evaluation; a blow-up grows by
/// orders of magnitude per step, so 16 steps late is still long before anything overflows.
constexpr std::uint64_t kCheckEvery = 16;
/// E + W may exceed its reference by this fraction of the energy scale before we call it a blow-up.
constexpr double kEnergyMargin = 1e-2;
/// Steps between looks at whether the advice still describes the state (one strain and one
/// rotation-rate pass: cheap next to the steps), and how far the state must have moved for a
/// re-linearisation: strain changed by 1e-3 + 10 % of the last value, or the rotation rate by
/// 5 % of the step frequency omega_max + |omega_body|.
constexpr std::uint64_t kAdviceEvery = 256;
constexpr double kAdviceStrainMove = 1e-3, kAdviceStrainRel = 0.1, kAdviceSpinMove = 0.05;
/// A re-linearisation may cost at most this share of the stepping since the last one (both in
/// spring evaluations, the last one's work standing for the next one's): on a large model it waits
/// until enough steps have gone by. Below kAdviceFreeWork (about 5 ms natively) it is not deferred.
constexpr double kAdviceShare = 0.05, kAdviceFreeWork = 1e6;

bool all_finite(const State& s) {
    double acc = s.t + s.dissipated;
    for (double e : s.x) acc += e * 0.0;  // NaN/inf propagate through the product
    for (double e : s.v) acc += e * 0.0;
    return std::isfinite(acc);
}

}  // namespace

namespace {
/// A scene asking for "auto" becomes the scene with the dial's choice (hooke/auto_select.hpp).
SceneSpec resolve_scene(SceneSpec spec, const Limits& limits, std::optional<AutoChoice>& choice) {
    if (spec.integrator.name != "auto") return spec;
    (void)compile(spec, limits);  // scene errors first, with their own pointers
    AutoChoice c;
    try {
        spec = resolve_auto(std::move(spec), &c);
    } catch (const AutoOptionError& e) {
        throw SceneError("/integrator/options/" + e.option, e.what());
    } catch (const std::invalid_argument& e) {
        throw SceneError("/integrator/options", e.what());
    }
    choice = std::move(c);
    return spec;
}
}  // namespace

Simulation::Simulation(SceneSpec spec, Limits limits) : limits_(limits) {
    spec = resolve_scene(std::move(spec), limits_, auto_choice_);
    State s = initial_state(spec, compile(spec, limits_));
    install(std::move(spec), std::move(s), false);
}

Simulation Simulation::from_json_text(std::string_view text, Limits limits) {
    return Simulation(parse_scene(text, limits), limits);
}

Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;
Simulation::~Simulation() = default;

void Simulation::install(SceneSpec spec, State state, bool keep_energy_reference) {
    fill_spring_ids(spec);  // edits and events address springs by id
    Model model = compile(spec, limits_);  // throws before anything changes
    std::unique_ptr<Integrator> integrator;
    try {
        integrator = make_integrator(spec.integrator.name, spec.integrator);
    } catch (const std::invalid_argument& e) {  // a bad method option, e.g. rtol <= 0
        throw SceneError("/integrator/options", e.what());
    }
    integrator->check_model(model);
    if (spec.integrator.name == "xpbd") drag_.reset();  // xpbd has no force terms to add it to
    attach_drag(model);  // the user's drag spring stays attached across edits
    double drift = 0;
    if (keep_energy_reference && !state_.x.empty()) drift = diagnostics().total - energy_reference_;
    spec_ = std::move(spec);
    model_ = std::move(model);
    state_ = std::move(state);
    integrator_ = std::move(integrator);
    ws_ = Workspace{};
    const Diagnostics d = compute_diagnostics(model_, state_);
    // Work injected by an edit moves the reference; the integration drift so far is kept.
    energy_reference_ = d.total - drift;
    energy_scale_ = std::max({std::fabs(d.total), d.kinetic + d.spring + std::fabs(d.gravity) + d.contact, 1e-9});
    checkpoint_ = state_;
    steps_since_check_ = 0;
    steps_since_advice_ = 0;
    advice_.reset();
    ++advice_revision_;
    ++revision_;
    readouts_.restart(model_);
}

const StabilityReport& Simulation::advisor() const {
    if (!advice_) {
        AdviseOptions o;
        o.pilot = true;
        advice_ = advise(model_, state_, o);
        // The next refresh is a re-linearisation without pilots: a warm-started one costs less.
        last_refresh_work_ = 0;
        advice_evals_ = force_evals_;
        advice_solves_ = solver_iterations_;
    }
    return *advice_;
}

void Simulation::follow_advice() {
    steps_since_advice_ = 0;
    if (!advice_) return;  // nobody asked for advice on this install
    const StabilityReport& a = *advice_;
    double strain = 0;
    spring_energy(model_, state_.x.data(), &strain);
    const double spin = body_rotation_rate(model_, state_);
    const bool moved = std::fabs(strain - a.max_strain) > kAdviceStrainMove + kAdviceStrainRel * a.max_strain ||
                       std::fabs(spin - a.omega_body) > kAdviceSpinMove * a.omega_step;
    if (!moved) return;
    auto since = [](std::uint64_t now, std::uint64_t then) { return now > then ? double(now - then) : 0.0; };
    const double stepped = since(force_evals_, advice_evals_) * double(model_.n_springs() + model_.n) +
                           since(solver_iterations_, advice_solves_) * double(model_.n_springs());
    if (last_refresh_work_ > kAdviceFreeWork && kAdviceShare * stepped < last_refresh_work_) return;
    AdviseOptions o;
    o.previous = &a;
    StabilityReport next = advise(model_, state_, o);
    next.warnings = a.warnings;  // the warnings are about the run as a whole (from the pilots)
    next.pilot_strain = a.pilot_strain;
    last_refresh_work_ = next.work;
    advice_evals_ = force_evals_;
    advice_solves_ = solver_iterations_;
    advice_ = std::move(next);
    ++advice_revision_;
}

std::string Simulation::problem(const State& s, bool energy) const {
    return problem_report(s, energy).message;
}

CodedMessage Simulation::problem_report(const State& s, bool energy) const {
    if (!all_finite(s)) return {"non_finite", {}, "non-finite state"};
    if (!energy) return {};
    const double e = mechanical_energy(model_, s.x.data(), s.v.data()) + s.dissipated;
    const double excess = e - energy_reference_;
    if (std::isfinite(e) && excess <= kEnergyMargin * energy_scale_) return {};
    char buf[160];
    std::snprintf(buf, sizeof buf, "energy E + W grew by %.3g J (limit %.3g J)", excess, kEnergyMargin * energy_scale_);
    return {"energy_grew", {num_param("excess", excess), num_param("excess_limit", kEnergyMargin * energy_scale_)}, buf};
}

void Simulation::check_monitor(bool energy) {
    const std::uint64_t since_checkpoint = steps_since_check_;
    if (energy) steps_since_check_ = 0;
    const CodedMessage why = problem_report(state_, energy);
    const std::string& reason = why.message;
    if (reason.empty()) {
        if (energy) {
            checkpoint_ = state_;
            if ((steps_since_advice_ += since_checkpoint) >= kAdviceEvery) follow_advice();
        }
        return;
    }
    BlowUp b;
    b.t_detected = state_.t;
    b.h = dt();
    // Replay from the last checkpoint one step at a time, checking each, to stop at the very last
    // good state (the run is deterministic, so the replay retraces the same steps).
    state_ = checkpoint_;
    ws_.cache_valid = false;
    for (std::uint64_t i = 0; i < since_checkpoint; ++i) {
        const State before = state_;
        advance(model_, state_, ws_, *integrator_, b.h);
        if (!problem(state_, true).empty()) {
            state_ = before;
            break;
        }
    }
    const StabilityReport report = stop(b, reason);
    CodedMessage coded = instability_report(b.t_detected, b.h, report, spec_.integrator.name);
    b.message = coded.message + " (" + reason + ")";
    b.code = std::move(coded.code);
    b.reason_code = why.code;
    b.params = std::move(coded.params);
    b.params.insert(b.params.end(), why.params.begin(), why.params.end());
    blowup_ = std::move(b);
}

StabilityReport Simulation::stop(BlowUp& b, const std::string& reason) {
    ws_.cache_valid = false;
    checkpoint_ = state_;
    steps_since_check_ = 0;
    b.t_good = state_.t;
    AdviseOptions o;
    o.previous = advice_ ? &*advice_ : nullptr;
    StabilityReport report = advise(model_, state_, o);
    b.omega_max = report.omega_max;
    if (const auto* l = report.find(spec_.integrator.name)) b.stable_dt = l->stable_dt;
    b.reason = reason;
    return report;
}

void Simulation::fail_step(const std::string& why) {
    BlowUp b;
    b.t_detected = state_.t;
    b.h = dt();
    state_ = checkpoint_;
    stop(b, why);
    char t[32];
    std::snprintf(t, sizeof t, "%.6g", b.t_detected);
    b.message = std::string("step failed at t = ") + t + ": " + why;
    b.code = b.reason_code = "step_failed";
    b.params = {num_param("t", b.t_detected), text_param("why", why)};
    blowup_ = std::move(b);
}

RunStatus Simulation::step(std::size_t n) {
    if (blowup_) return RunStatus::unstable;
    // One try around the whole loop, not one per step: with Emscripten's exceptions every call
    // inside a try block goes through a JavaScript trampoline.
    try {
        step_unguarded(n);
    } catch (const std::runtime_error& e) {
        // An integrator that cannot take the step (Newton without convergence, step size
        // underflow) stops the run like a blow-up: back to the last good state, explained.
        fail_step(e.what());
        return RunStatus::unstable;
    }
    if (blowup_) return RunStatus::unstable;
    if (steps_since_check_ > 0) check_monitor(false);  // a NaN never leaves the core
    return status();
}

void Simulation::step_unguarded(std::size_t n) {
    const double h = dt();
    for (std::size_t i = 0; i < n; ++i) {
        const StepStats st = advance(model_, state_, ws_, *integrator_, h);
        if (readouts_on_) readouts_.observe(model_, state_);
        ++steps_;
        force_evals_ += std::uint64_t(st.force_evals);
        rejected_ += std::uint64_t(st.rejected);
        solver_iterations_ += std::uint64_t(st.solver_iterations);
        max_constraint_residual_ = std::max(max_constraint_residual_, st.constraint_residual);
        if (++steps_since_check_ >= kCheckEvery) {
            check_monitor(true);
            if (blowup_) return;
        }
    }
}

RunStatus Simulation::run_until(double t_end) {
    // Fixed-step methods: the number of steps is decided up front, so t is n*h exactly as in
    // `hooke hash --steps N` and nothing depends on how the run is chunked.
    while (!blowup_ && state_.t < t_end) {
        const double remaining = (t_end - state_.t) / dt();
        const std::size_t chunk = remaining > 4096 ? 4096 : std::size_t(std::ceil(remaining - 1e-9));
        step(chunk > 0 ? chunk : 1);
    }
    return status();
}

Snapshot Simulation::snapshot() const { return {spec_, state_, energy_reference_, revision_, user_work_}; }

void Simulation::restore(const Snapshot& snap) {
    // A snapshot holds no drag spring: restoring one lets go (the compile check comes first).
    compile(snap.spec, limits_);
    drag_.reset();
    install(snap.spec, snap.state, false);
    energy_reference_ = snap.energy_reference;
    user_work_ = snap.user_work;
    blowup_.reset();
}

void Simulation::reset() {
    State s = initial_state(spec_, model_);
    drag_.reset();
    user_work_ = 0;
    install(spec_, std::move(s), false);
    blowup_.reset();
    steps_ = force_evals_ = rejected_ = solver_iterations_ = 0;
    max_constraint_residual_ = 0;
}

void Simulation::load(SceneSpec spec) {
    std::optional<AutoChoice> choice;
    spec = resolve_scene(std::move(spec), limits_, choice);
    State s = initial_state(spec, compile(spec, limits_));
    std::optional<DragState> drag = std::move(drag_);
    drag_.reset();
    try {
        install(std::move(spec), std::move(s), false);  // throws before anything changes
    } catch (...) {
        drag_ = std::move(drag);
        throw;
    }
    user_work_ = 0;
    auto_choice_ = std::move(choice);
    blowup_.reset();
    steps_ = force_evals_ = rejected_ = solver_iterations_ = 0;
    max_constraint_residual_ = 0;
}

}  // namespace hooke
