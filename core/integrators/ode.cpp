// Adaptive embedded Runge-Kutta solvers (hooke/ode.hpp): Dormand-Prince 5(4) and DOP853.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "hooke/ode.hpp"
#include "integrators/tableaus.hpp"

namespace hooke::ode {

namespace {
constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string fmt_time(double t) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", t);
    return buf;
}
}  // namespace

int order(Method m) { return m == Method::dopri5 ? 5 : 8; }
const char* method_name(Method m) { return m == Method::dopri5 ? "dopri5" : "dop853"; }

EmbeddedStepper::EmbeddedStepper(Method method, std::size_t dim, Options options)
    : method_(method), options_(options) {
    resize(dim);
}

void EmbeddedStepper::resize(std::size_t dim) {
    dim_ = dim;
    const int s = method_ == Method::dopri5 ? tableau::dopri5::stages : tableau::dop853::stages + 1;
    k_.assign(static_cast<std::size_t>(s), std::vector<double>(dim, 0.0));
    ytmp_.assign(dim, 0.0);
    ynew_.assign(dim, 0.0);
    err5_.assign(dim, 0.0);
    err3_.assign(dim, 0.0);
    if (!custom_ranges_) ranges_ = {{0, dim}};
    restart();
}

void EmbeddedStepper::set_norm_ranges(std::vector<std::pair<std::size_t, std::size_t>> ranges) {
    for (auto& r : ranges)
        if (r.first > r.second || r.second > dim_)
            throw std::invalid_argument("EmbeddedStepper: norm range outside the state");
    ranges_ = std::move(ranges);
    custom_ranges_ = true;
}

// RMS of e_i / (atol + rtol max(|y_i|, |ynew_i|)) over the norm ranges.
double EmbeddedStepper::norm_scaled(const double* e, const double* y, const double* ynew) const {
    double sum = 0;
    std::size_t count = 0;
    for (const auto& [b, end] : ranges_) {
        for (std::size_t i = b; i < end; ++i) {
            const double sk = options_.atol + options_.rtol * std::max(std::fabs(y[i]), std::fabs(ynew[i]));
            const double q = e[i] / sk;
            sum += q * q;
        }
        count += end - b;
    }
    return count ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

// One trial step of size h from (t, y); k_[0] must hold f(t, y). Fills ynew_ and, for FSAL,
// the last k with f(t + h, ynew). Returns the scaled error (inf for non-finite values).
double EmbeddedStepper::attempt(const Rhs& f, double t, const double* y, double h) {
    const std::size_t n = dim_;
    h_trial_ = h;
    double err = 0;
    if (method_ == Method::dopri5) {
        namespace T = tableau::dopri5;
        for (int s = 1; s < T::stages; ++s) {
            double* yt = (s == T::stages - 1) ? ynew_.data() : ytmp_.data();
            for (std::size_t i = 0; i < n; ++i) {
                double acc = 0;
                for (int j = 0; j < s; ++j) acc += T::a[s][j] * k_[j][i];
                yt[i] = y[i] + h * acc;  // y + h sum_j a_sj k_j
            }
            f(t + T::c[s] * h, yt, k_[s].data());
        }
        stats_.evals += T::stages - 1;
        for (std::size_t i = 0; i < n; ++i) {
            double acc = 0;
            for (int j = 0; j < T::stages; ++j) acc += T::e[j] * k_[j][i];
            err5_[i] = h * acc;  // y5 - y4
        }
        err = norm_scaled(err5_.data(), y, ynew_.data());
    } else {
        namespace T = tableau::dop853;
        for (int s = 1; s <= T::stages; ++s) {
            double* yt = (s == T::stages) ? ynew_.data() : ytmp_.data();
            for (std::size_t i = 0; i < n; ++i) {
                double acc = 0;
                for (int j = 0; j < s; ++j) acc += T::a[s][j] * k_[j][i];
                yt[i] = y[i] + h * acc;
            }
            if (s < T::stages) f(t + T::c[s] * h, yt, k_[s].data());
        }
        stats_.evals += T::stages - 1;
        for (std::size_t i = 0; i < n; ++i) {
            double a5 = 0, a3 = 0;
            for (int j = 0; j < T::stages; ++j) {
                a5 += T::e5[j] * k_[j][i];
                a3 += T::e3[j] * k_[j][i];
            }
            err5_[i] = a5;  // scaled by |h| below
            err3_[i] = a3;
        }
        // Hairer: err = |h| e5^2 / sqrt(e5^2 + 0.01 e3^2), e5, e3 the RMS norms of the sums.
        const double e5 = norm_scaled(err5_.data(), y, ynew_.data());
        const double e3 = norm_scaled(err3_.data(), y, ynew_.data());
        const double den = e5 * e5 + 0.01 * e3 * e3;
        err = den > 0 ? std::fabs(h) * e5 * e5 / std::sqrt(den) : 0.0;
    }
    if (!std::isfinite(err)) return std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(ynew_[i])) return std::numeric_limits<double>::infinity();
    return err;
}

// Hairer's starting step (HNW I, II.4): h0 from |y|/|f|, refined with one Euler step's f''.
double EmbeddedStepper::initial_step(const Rhs& f, double t, const double* y, double h_limit) {
    const std::size_t n = dim_;
    const double* f0 = k_[0].data();
    double d0 = 0, d1 = 0;
    std::size_t count = 0;
    for (const auto& [b, end] : ranges_) {
        for (std::size_t i = b; i < end; ++i) {
            const double sk = options_.atol + options_.rtol * std::fabs(y[i]);
            d0 += (y[i] / sk) * (y[i] / sk);
            d1 += (f0[i] / sk) * (f0[i] / sk);
        }
        count += end - b;
    }
    if (count == 0) return h_limit;
    d0 = std::sqrt(d0 / static_cast<double>(count));
    d1 = std::sqrt(d1 / static_cast<double>(count));
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, h_limit);
    for (std::size_t i = 0; i < n; ++i) ytmp_[i] = y[i] + h0 * f0[i];
    f(t + h0, ytmp_.data(), err5_.data());
    ++stats_.evals;
    double d2 = 0;
    for (const auto& [b, end] : ranges_)
        for (std::size_t i = b; i < end; ++i) {
            const double sk = options_.atol + options_.rtol * std::fabs(y[i]);
            const double q = (err5_[i] - f0[i]) / sk;
            d2 += q * q;
        }
    d2 = std::sqrt(d2 / static_cast<double>(count)) / h0;
    if (!std::isfinite(d2)) return 1e-6 * h_limit;
    const double dm = std::max(d1, d2);
    const double h1 = dm <= 1e-15 ? std::max(1e-6, h0 * 1e-3)
                                  : std::pow(0.01 / dm, 1.0 / order(method_));
    return std::min({100 * h0, h1, h_limit});
}

double EmbeddedStepper::step(const Rhs& f, double& t, double* y, double h_limit) {
    if (!(h_limit > 0)) throw std::invalid_argument("EmbeddedStepper::step: h_limit must be > 0");
    if (options_.max_step > 0) h_limit = std::min(h_limit, options_.max_step);
    h_trial_ = h_ > 0 ? std::min(h_, h_limit) : h_limit;
    if (!have_f0_) {
        f(t, y, k_[0].data());
        ++stats_.evals;
        have_f0_ = true;
    }
    double h = h_;
    if (!(h > 0)) h = options_.h0 > 0 ? options_.h0 : initial_step(f, t, y, h_limit);
    h = std::min(h, h_limit);
    // PI controller exponents (HNW II.4, eq. 4.13; q = order of the error estimate + 1).
    const double q = method_ == Method::dopri5 ? 5.0 : 8.0;
    const double alpha = 1.0 / q - 0.75 * options_.beta;
    bool rejected_before = false;
    for (;;) {
        const double floor = std::max(options_.min_step, 16 * kEps * std::fabs(t));
        if (h < floor || !(h > 0))
            throw OdeError("step size underflow at t = " + fmt_time(t) + " (h = " + fmt_time(h) +
                               " below the minimum " + fmt_time(floor) + ")",
                           t);
        const double err = attempt(f, t, y, h);
        if (err <= 1.0) {
            double fac = err > 0 ? std::pow(err, -alpha) * std::pow(err_old_, options_.beta)
                                 : options_.fac_max;
            fac = std::clamp(options_.safety * fac, options_.fac_min,
                             rejected_before ? 1.0 : options_.fac_max);
            err_old_ = std::max(err, 1e-4);
            last_err_ = err;
            const std::size_t n = dim_;
            for (std::size_t i = 0; i < n; ++i) y[i] = ynew_[i];
            t += h;
            // FSAL: the derivative at the new point becomes the next k1.
            if (method_ == Method::dopri5) {
                std::swap(k_[0], k_[tableau::dopri5::stages - 1]);
            } else {
                f(t, y, k_[0].data());
                ++stats_.evals;
            }
            ++stats_.accepted;
            h_ = h * fac;
            return h;
        }
        ++stats_.rejected;
        rejected_before = true;
        const double fac = std::isfinite(err) ? std::max(options_.fac_min, options_.safety * std::pow(err, -alpha))
                                              : options_.fac_min;
        h *= fac;
    }
}

Stats integrate(Method method, const Rhs& f, double t0, std::vector<double>& y, double t_end,
                const Options& options, const std::vector<double>& samples,
                const std::function<void(double, const std::vector<double>&)>& observer) {
    if (!std::isfinite(t0) || !std::isfinite(t_end) || t_end < t0)
        throw std::invalid_argument("ode::integrate: need finite t0 <= t_end, got t0 = " +
                                    fmt_time(t0) + ", t_end = " + fmt_time(t_end));
    for (std::size_t i = 1; i < samples.size(); ++i)
        if (!(samples[i] >= samples[i - 1]))
            throw std::invalid_argument("ode::integrate: sample times must be non-decreasing");
    EmbeddedStepper stepper(method, y.size(), options);
    double t = t0;
    std::size_t next = 0;
    auto emit = [&]() {
        while (next < samples.size() && samples[next] <= t) {
            if (samples[next] == t && observer) observer(t, y);
            ++next;
        }
    };
    emit();
    while (t < t_end) {
        double target = t_end;
        if (next < samples.size() && samples[next] < target) target = samples[next];
        if (stepper.stats().accepted + stepper.stats().rejected >= options.max_steps)
            throw OdeError("step budget of " + std::to_string(options.max_steps) +
                               " steps exhausted at t = " + fmt_time(t), t);
        const double remaining = target - t;
        if (remaining <= 16 * kEps * std::max(1.0, std::fabs(target))) {
            t = target;  // a round-off sliver, not a step
            emit();
            continue;
        }
        const double taken = stepper.step(f, t, y.data(), remaining);
        // A step clipped to the remaining interval lands on the target exactly (no t + h round-off).
        if (taken == remaining) t = target;
        emit();
    }
    return stepper.stats();
}

}  // namespace hooke::ode
