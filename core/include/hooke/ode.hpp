#pragma once
/// Generic adaptive ODE solvers y' = f(t, y) on flat arrays: Dormand-Prince 5(4) and Hairer's
/// DOP853 8(5,3) with embedded error estimates, a PI step-size controller, step rejection,
/// min/max step and a step budget. Used for reference solutions (dop853 at rtol = atol = 1e-12),
/// by the rigid-body reference and, through EmbeddedStepper, by the model integrators rk45/dop853.
/// A solver never hangs: it either reaches t_end or throws OdeError
/// ("step size underflow at t = ...", "step budget of N steps exhausted at t = ...").
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace hooke::ode {

enum class Method {
    dopri5,  ///< Dormand-Prince 5(4), 7 stages (FSAL), error order 4
    dop853,  ///< Hairer's DOP853: order 8, error estimators of orders 5 and 3, 12 stages
};

/// Order of the propagated solution (5 or 8).
int order(Method m);
/// "dopri5" / "dop853".
const char* method_name(Method m);

/// Step-size control. Error norm: sqrt(mean((e_i / (atol + rtol max(|y_i|, |ynew_i|)))^2)) <= 1.
struct Options {
    double rtol = 1e-6;           ///< relative tolerance [-]
    double atol = 1e-6;           ///< absolute tolerance [units of y]
    double h0 = 0;                ///< first trial step [units of t]; 0: Hairer's starting-step heuristic
    double min_step = 0;          ///< smallest allowed step; the floor is always >= 16 eps |t|
    double max_step = 0;          ///< largest step; 0: unlimited
    double safety = 0.9;          ///< factor on the optimal step [-]
    double fac_min = 0.2;         ///< largest shrink per step [-]
    double fac_max = 10.0;        ///< largest growth per step [-]
    double beta = 0.04;           ///< PI controller: h_new = h err^-(1/q - 0.75 beta) err_old^beta
    std::size_t max_steps = 50'000'000;  ///< step budget (accepted + rejected) per integrate() call
};

/// Thrown when a solver cannot continue; what() names the time.
class OdeError : public std::runtime_error {
public:
    OdeError(const std::string& what, double t) : std::runtime_error(what), t_(t) {}
    double t() const { return t_; }  ///< time reached [units of t]
private:
    double t_;
};

/// Right-hand side: dydt = f(t, y); arrays of the solver's dimension.
using Rhs = std::function<void(double t, const double* y, double* dydt)>;

/// Counters since construction (or reset_stats()).
struct Stats {
    std::size_t accepted = 0;  ///< accepted steps
    std::size_t rejected = 0;  ///< rejected trial steps
    std::size_t evals = 0;     ///< calls of f
};

/// One embedded Runge-Kutta method with its controller state. Storage is sized at construction
/// (or resize()); attempt()/step() never allocate.
class EmbeddedStepper {
public:
    EmbeddedStepper(Method method, std::size_t dim, Options options = {});
    void resize(std::size_t dim);
    std::size_t dim() const { return dim_; }
    Method method() const { return method_; }
    Options& options() { return options_; }
    const Options& options() const { return options_; }

    /// Entries [begin, end) that enter the error norm (default: all). Entries outside never move
    /// when their derivative is zero (pinned particles), so they need not dilute the norm.
    void set_norm_ranges(std::vector<std::pair<std::size_t, std::size_t>> ranges);

    /// Forget the FSAL derivative (call when y or f changed outside the stepper).
    void invalidate() { have_f0_ = false; }
    /// Forget the step-size history too (next step uses h0 or the heuristic).
    void restart() { have_f0_ = false; h_ = 0; err_old_ = 1e-4; }

    /// One accepted step of at most h_limit (> 0) from (t, y): retries with smaller steps after
    /// rejections. Updates t and y (dim entries), returns the step taken. `h_hint`, the
    /// controller's proposal for the next step, is kept internally. Throws OdeError on underflow.
    double step(const Rhs& f, double& t, double* y, double h_limit);

    /// The step of the trial in progress (read by right-hand sides that depend on h, such as the
    /// plane friction cap); after step() returns, the accepted step.
    double trial_step() const { return h_trial_; }
    /// Proposed next step (0 before the first step).
    double proposed_step() const { return h_; }
    /// Scaled error of the last accepted step (<= 1).
    double last_error() const { return last_err_; }
    const Stats& stats() const { return stats_; }
    void reset_stats() { stats_ = {}; }

private:
    double attempt(const Rhs& f, double t, const double* y, double h);  // fills ynew_, returns err
    double initial_step(const Rhs& f, double t, const double* y, double h_limit);
    double norm_scaled(const double* e, const double* y, const double* ynew) const;

    Method method_;
    std::size_t dim_ = 0;
    Options options_;
    std::vector<std::vector<double>> k_;  // stage derivatives
    std::vector<double> ytmp_, ynew_, err5_, err3_;
    std::vector<std::pair<std::size_t, std::size_t>> ranges_;
    bool custom_ranges_ = false;
    bool have_f0_ = false;   // k_[0] holds f(t, y) of the current point (FSAL)
    double h_ = 0;           // proposed next step
    double h_trial_ = 0;     // step of the current trial
    double err_old_ = 1e-4;  // PI controller memory
    double last_err_ = 0;
    Stats stats_;
};

/// Integrate y from t0 to t_end (hits t_end exactly). Samples, if given, are the times at which
/// `observer(t, y)` is called (each reached exactly; t0 itself is observed when listed).
/// Throws OdeError (underflow, exhausted budget) and std::invalid_argument (bad arguments).
Stats integrate(Method method, const Rhs& f, double t0, std::vector<double>& y, double t_end,
                const Options& options = {}, const std::vector<double>& samples = {},
                const std::function<void(double, const std::vector<double>&)>& observer = {});

}  // namespace hooke::ode
