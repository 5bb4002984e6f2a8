// Live readouts (hooke/readouts.hpp): period by mid-level crossings, a top's nutation and precession.
#include "hooke/readouts.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "hooke/observables.hpp"

namespace hooke {

namespace {
/// Cubic Hermite on [0, 1] through (y0, d0) and (y1, d1), slopes already scaled by the interval.
double hermite(double s, double y0, double d0, double y1, double d1) {
    const double s2 = s * s, s3 = s2 * s;
    return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * d0 + (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * d1;
}
}  // namespace

void CrossingMeter::sample(double t, double y, double rate) {
    if (!std::isfinite(y)) return;
    if (!seen_) {
        seen_ = true;
        t0_ = t, y0_ = y, r0_ = rate;
        hi_all_ = lo_all_ = y;
        return;
    }
    if (!(t > t0_)) {  // time went back or stood still: a new record
        reset();
        sample(t, y, rate);
        return;
    }
    hi_all_ = std::max(hi_all_, y);
    lo_all_ = std::min(lo_all_, y);
    // Turning points: the rate (or the value) changes sign.
    const bool rates = std::isfinite(rate) && std::isfinite(r0_);
    const int dir = rates ? (rate > 0 ? 1 : rate < 0 ? -1 : dir_) : (y > y0_ ? 1 : y < y0_ ? -1 : dir_);
    if (dir_ != 0 && dir == -dir_) {
        // the turning value: with rates, the Hermite cubic where the (linearly interpolated) rate
        // vanishes, O(h^3); without, the nearer sample
        double turn = dir_ == 1 ? std::max(y0_, y) : std::min(y0_, y);
        if (rates && r0_ != rate) {
            const double s = std::clamp(r0_ / (r0_ - rate), 0.0, 1.0), h = t - t0_;
            turn = hermite(s, y0_, r0_ * h, y, rate * h);
        }
        if (dir_ == 1) {
            have_max_ = true;
            max_ = turn;
        } else {
            have_min_ = true;
            min_ = turn;
        }
    }
    if (have_max_ && have_min_ && max_ > min_) {
        const double level = 0.5 * (max_ + min_);
        if (y0_ < level && y >= level) {
            const double h = t - t0_;
            double s = (level - y0_) / (y - y0_);  // linear
            if (rates) {
                // bisection on the Hermite cubic, bracketed by the linear guess's interval [0, 1]
                double a = 0, b = 1;
                const double d0 = r0_ * h, d1 = rate * h;
                for (int i = 0; i < 60; ++i) {
                    const double m = 0.5 * (a + b);
                    if (hermite(m, y0_, d0, y, d1) < level) a = m;
                    else b = m;
                }
                s = 0.5 * (a + b);
            }
            const double tc = t0_ + s * h;
            if (crossings_ == 0) first_ = tc;
            last_ = tc;
            ++crossings_;
        }
    }
    dir_ = dir;
    t0_ = t, y0_ = y, r0_ = rate;
}

double CrossingMeter::period() const {
    if (crossings_ < 2) return std::numeric_limits<double>::quiet_NaN();
    return (last_ - first_) / static_cast<double>(crossings_ - 1);
}

void Readouts::choose(std::string particle, int axis) {
    particle_ = std::move(particle);
    axis_ = axis;
}

void Readouts::restart(const Model& model) {
    for (auto& m : coord_) m.reset();
    tilt_.reset();
    phi_started_ = false;
    phi_first_ = phi_last_ = std::numeric_limits<double>::quiet_NaN();
    index_ = particle_.empty() ? -1 : model.index_of(particle_);
    top_ = model.role_pivot >= 0 && model.role_axis >= 0;
}

void Readouts::observe(const Model& m, const State& s) {
    if (index_ >= 0 && std::size_t(index_) < m.n) {
        const std::size_t i = 3 * std::size_t(index_);
        for (int c = 0; c < 3; ++c) coord_[c].sample(s.t, s.x[i + c], s.v[i + c]);
    } else {
        double mass = 0, x[3] = {0, 0, 0}, p[3] = {0, 0, 0};
        for (std::size_t q = 0; q < m.n; ++q) {
            const double mq = m.mass[q];
            mass += mq;
            for (int c = 0; c < 3; ++c) {
                x[c] += mq * s.x[3 * q + c];
                p[c] += mq * s.v[3 * q + c];
            }
        }
        if (mass > 0)
            for (int c = 0; c < 3; ++c) coord_[c].sample(s.t, x[c] / mass, p[c] / mass);
    }
    if (!top_) return;
    const auto u = top_axis(m, s.x.data());
    if (!u) return;
    // the azimuth, unwrapped (moved by whole turns to within pi of the previous sample)
    double phi = u->azimuth;
    const double phi_old = phi_, t_old = t_prev_;
    const bool continued = phi_started_ && s.t > t_prev_;
    if (continued) {
        double d = u->azimuth - phi_raw_;
        while (d > std::numbers::pi) d -= 2 * std::numbers::pi;
        while (d < -std::numbers::pi) d += 2 * std::numbers::pi;
        phi = phi_ + d;
    }
    phi_started_ = true;
    phi_raw_ = u->azimuth;
    phi_ = phi;
    t_prev_ = s.t;
    const std::size_t before = tilt_.crossings();
    tilt_.sample(s.t, u->tilt);
    if (tilt_.crossings() > before && continued) {
        // the azimuth at the tilt's crossing, linearly inside the step
        const double w = (tilt_.last_crossing() - t_old) / (s.t - t_old);
        const double phi_c = phi_old + w * (phi - phi_old);
        if (tilt_.crossings() == 1) phi_first_ = phi_c;
        phi_last_ = phi_c;
    }
}

ReadoutValues Readouts::values() const {
    ReadoutValues r;
    int axis = axis_;
    if (axis < 0 || axis > 2) {  // the axis along which it moves most
        axis = 0;
        for (int c = 1; c < 3; ++c)
            if (coord_[c].range() > coord_[axis].range()) axis = c;
    }
    if (coord_[axis].range() > 0) {
        r.period = coord_[axis].period();
        r.period_cycles = coord_[axis].cycles();
        r.period_axis = axis;
    }
    r.period_source = index_ >= 0 ? particle_ : "com";
    if (top_) {
        r.nutation_period = tilt_.period();
        r.nutation_cycles = tilt_.cycles();
        if (tilt_.cycles() > 0 && std::isfinite(phi_first_))
            r.precession_rate = (phi_last_ - phi_first_) / (tilt_.last_crossing() - tilt_.first_crossing());
    }
    return r;
}

}  // namespace hooke
