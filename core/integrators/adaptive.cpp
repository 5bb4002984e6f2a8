// Adaptive model integrators on top of ode::EmbeddedStepper (integrators/adaptive.hpp).
#include "integrators/adaptive.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "forces/forces.hpp"

namespace hooke::detail {

namespace {
std::string known_options() { return "rtol, atol, h0, min_step, max_step, safety, beta"; }
}  // namespace

AdaptiveModelIntegrator::AdaptiveModelIntegrator(ode::Method method, const IntegratorSpec& spec, std::string name,
                                                 std::string label, double default_tol)
    : name_(std::move(name)), label_(std::move(label)), stepper_(method, 0) {
    ode::Options o;
    o.rtol = o.atol = default_tol;
    for (const auto& option : spec.options) {
        // (no structured bindings here: emscripten 3.1.6's clang cannot capture them in a lambda)
        const std::string& key = option.first;
        const double value = option.second;
        auto positive = [&](double& field) {
            if (!(value > 0) || !std::isfinite(value))
                throw std::invalid_argument(name_ + ": option '" + key + "' must be > 0, got " + std::to_string(value));
            field = value;
        };
        if (key == "rtol") positive(o.rtol);
        else if (key == "atol") positive(o.atol);
        else if (key == "h0") positive(o.h0);
        else if (key == "min_step") positive(o.min_step);
        else if (key == "max_step") positive(o.max_step);
        else if (key == "safety") positive(o.safety);
        else if (key == "beta") {
            if (!(value >= 0 && value < 0.2))
                throw std::invalid_argument(name_ + ": option 'beta' must be in [0, 0.2), got " + std::to_string(value));
            o.beta = value;
        } else {
            throw std::invalid_argument(name_ + ": unknown option '" + key + "' (known: " + known_options() + ")");
        }
    }
    stepper_.options() = o;
}

void AdaptiveModelIntegrator::rhs(const double* y, double* dydt) const {
    const Model& m = *model_;
    const std::size_t n3 = n3_, f3 = 3 * m.n_free;
    const double* x = y;
    const double* v = y + n3;
    // x' = v, v' = a(x, v), W' = P (dissipation power).
    std::copy(v, v + n3, dydt);
    const double power = eval_accel(m, x, v, stepper_.trial_step(), dydt + n3);
    std::fill(dydt + n3 + f3, dydt + 2 * n3, 0.0);  // pinned: no acceleration (eval_accel's scratch)
    std::fill(dydt + f3, dydt + n3, 0.0);           // pinned: no velocity
    dydt[2 * n3] = power;
}

StepStats AdaptiveModelIntegrator::step(const Model& m, State& s, Workspace& ws, double h) {
    const std::size_t n3 = 3 * m.n;
    bool fresh = !ws.cache_valid || model_ != &m || n3 != n3_ || s.t != t_end_;
    if (2 * n3 + 1 != stepper_.dim() || m.n_free != n_free_) {
        stepper_.resize(2 * n3 + 1);  // allocation only when the model's size changes
        y_.assign(2 * n3 + 1, 0.0);
        const std::size_t f3 = 3 * m.n_free;
        stepper_.set_norm_ranges({{0, f3}, {n3, n3 + f3}, {2 * n3, 2 * n3 + 1}});
        n_free_ = m.n_free;
        fresh = true;
    }
    model_ = &m;
    n3_ = n3;
    if (!fresh) {
        fresh = !std::equal(s.x.begin(), s.x.end(), y_.begin()) ||
                !std::equal(s.v.begin(), s.v.end(), y_.begin() + long(n3)) || y_[2 * n3] != s.dissipated;
    }
    if (fresh) {
        std::copy(s.x.begin(), s.x.end(), y_.begin());
        std::copy(s.v.begin(), s.v.end(), y_.begin() + long(n3));
        y_[2 * n3] = s.dissipated;
        stepper_.invalidate();
    }
    // The friction cap depends on h: a derivative from the previous step's h is not reusable.
    if (m.terms.plane_friction) stepper_.invalidate();
    const ode::Stats before = stepper_.stats();
    const ode::Rhs f = [this](double, const double* y, double* dydt) { rhs(y, dydt); };
    double t = s.t;
    const double taken = stepper_.step(f, t, y_.data(), h);
    s.t = t;
    std::copy(y_.begin(), y_.begin() + long(n3), s.x.begin());
    std::copy(y_.begin() + long(n3), y_.begin() + long(2 * n3), s.v.begin());
    s.dissipated = y_[2 * n3];
    t_end_ = s.t;
    ws.cache_valid = true;
    const ode::Stats& after = stepper_.stats();
    StepStats st;
    st.force_evals = int(after.evals - before.evals);
    st.accepted = 1;
    st.rejected = int(after.rejected - before.rejected);
    st.h = taken;
    st.error_estimate = stepper_.last_error();
    return st;
}

}  // namespace hooke::detail
