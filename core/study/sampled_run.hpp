#pragma once
#include <cmath>
#include <cstdio>
#include <string>
/// One integrator run that lands exactly on given sample times (internal to core/study).
/// Fixed-step methods step dt, shortening only the step that would pass a sample time; adaptive
/// methods take steps of at most the time left to the next sample. A blow-up (non-finite state,
/// or E + W above E0 by more than the margin) stops the run.
#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "hooke/diagnostics.hpp"
#include "hooke/integrator.hpp"
#include "hooke/model.hpp"

namespace hooke::study_detail {

struct SampledRun {
    bool stable = true;
    double t_end = 0;
    std::uint64_t evals = 0, steps = 0, rejected = 0, iterations = 0;
    double wall_s = 0;
    std::string error;  ///< exception text when the integrator threw (e.g. rk45 step size underflow)
};

/// Energy margin of the monitor [J]: E + W may exceed E0 by ten times the initial scale of the
/// energies (sum of the magnitudes of each term). A stable integrator stays orders of magnitude
/// below it; an unstable one passes it within a few e-foldings of its growth.
inline double energy_margin(const Model& m, const State& s, double factor = 10) {
    const Diagnostics d = compute_diagnostics(m, s);
    const double scale = std::fabs(d.kinetic) + std::fabs(d.spring) + std::fabs(d.gravity) + std::fabs(d.contact);
    return factor * scale + 1e-6;
}

/// `on_sample(k, state)` is called at each sample time (k indexes `samples`). `margin_factor`
/// scales the energy margin (a larger one separates unbounded growth from the bounded, large
/// energy oscillation of symplectic Euler just below its limit). `on_step(state)`, when given, is
/// called after every accepted step; returning false ends the run there (still stable).
inline SampledRun sampled_run(const Model& m, const State& s0, const std::string& integrator,
                              const IntegratorSpec& spec, double dt, const std::vector<double>& samples,
                              const std::function<void(std::size_t, const State&)>& on_sample,
                              double margin_factor = 10,
                              const std::function<bool(const State&)>& on_step = {}) {
    SampledRun r;
    auto integ = make_integrator(integrator, spec);
    const bool adaptive = integ->adaptive();
    Workspace ws;
    State s = s0;
    const double e0 = mechanical_energy(m, s) + s.dissipated;
    const double margin = energy_margin(m, s, margin_factor);
    const auto start = std::chrono::steady_clock::now();
    bool stopped = false;
    try {
        for (std::size_t k = 0; k < samples.size(); ++k) {
            const double target = samples[k];
            while (s.t < target - 1e-12 * std::max(1.0, target)) {
                const double left = target - s.t;
                // adaptive: h only caps the step; fixed: dt unless a sample is closer
                const double h = adaptive ? left : (left < dt * (1 + 1e-9) ? left : dt);
                const StepStats st = advance(m, s, ws, *integ, h);
                if (!adaptive && h == left) s.t = target;  // no drift of the sample grid
                r.evals += std::uint64_t(st.force_evals);
                r.steps += std::uint64_t(st.accepted);
                r.rejected += std::uint64_t(st.rejected);
                r.iterations += std::uint64_t(st.solver_iterations);
                if (on_step && !on_step(s)) {
                    stopped = true;
                    break;
                }
            }
            bool finite = std::isfinite(s.dissipated);
            for (std::size_t i = 0; i < s.x.size() && finite; ++i) finite = std::isfinite(s.x[i]) && std::isfinite(s.v[i]);
            if (!finite || mechanical_energy(m, s) + s.dissipated > e0 + margin) {
                r.stable = false;
                break;
            }
            r.t_end = s.t;
            if (stopped) break;
            if (on_sample) on_sample(k, s);
        }
    } catch (const std::exception& e) {
        r.stable = false;
        r.error = e.what();
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

}  // namespace hooke::study_detail
