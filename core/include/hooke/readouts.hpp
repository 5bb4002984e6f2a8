#pragma once
/// Live readouts of a run, fed one state per step (Simulation::enable_readouts): the period of an
/// oscillating coordinate (the centre of mass or one particle's x, y or z) and, for a top (a
/// model with the pivot and axis roles), the nutation period and the mean precession rate.
#include <cstddef>
#include <limits>
#include <string>

#include "hooke/model.hpp"

namespace hooke {

/// Period of a sampled coordinate y(t) from its upward crossings of the mid level between its
/// latest maximum and minimum. Crossings count once the coordinate has turned at a maximum and at
/// a minimum; the turning values and each crossing are located inside their sample interval by
/// cubic Hermite interpolation when the rate dy/dt is known, else from the samples (linearly). The period is the mean over every whole
/// cycle seen, (last - first crossing) / cycles, so sampling errors do not add up.
class CrossingMeter {
public:
    /// One sample at time t: value y and rate dy/dt (NaN: unknown).
    void sample(double t, double y, double rate = std::numeric_limits<double>::quiet_NaN());
    void reset() { *this = CrossingMeter(); }
    /// Mean period [s]; NaN before two counted crossings.
    double period() const;
    std::size_t cycles() const { return crossings_ > 0 ? crossings_ - 1 : 0; }
    std::size_t crossings() const { return crossings_; }
    /// max - min of the samples seen (how much this coordinate moves) [its unit].
    double range() const { return seen_ ? hi_all_ - lo_all_ : 0.0; }
    double first_crossing() const { return first_; }
    double last_crossing() const { return last_; }

private:
    static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    bool seen_ = false;
    double t0_ = 0, y0_ = 0, r0_ = kNaN;  ///< the previous sample
    int dir_ = 0;                         ///< +1 rising, -1 falling, 0 unknown
    bool have_max_ = false, have_min_ = false;
    double max_ = 0, min_ = 0;            ///< latest turning values
    double hi_all_ = 0, lo_all_ = 0;
    std::size_t crossings_ = 0;
    double first_ = kNaN, last_ = kNaN;
};

/// What the readouts show now (NaN where nothing is measured yet).
struct ReadoutValues {
    double period = std::numeric_limits<double>::quiet_NaN();           ///< [s]
    std::size_t period_cycles = 0;                                       ///< whole cycles averaged
    int period_axis = -1;                                                ///< 0, 1, 2 = x, y, z; -1 none
    std::string period_source = "com";                                   ///< "com" or a particle id
    double nutation_period = std::numeric_limits<double>::quiet_NaN();  ///< [s]
    double precession_rate = std::numeric_limits<double>::quiet_NaN();  ///< mean over whole nutations [rad/s]
    std::size_t nutation_cycles = 0;
};

class Readouts {
public:
    /// Measure the period of `particle`'s coordinate (empty: the centre of mass) along `axis`
    /// (0, 1, 2; -1: the axis along which it moves most). Takes effect at the next restart().
    void choose(std::string particle, int axis);
    const std::string& particle() const { return particle_; }
    int axis() const { return axis_; }
    /// Start over for this model (after a load, an edit, a restore): resolves the particle.
    void restart(const Model& model);
    /// One state (after each step).
    void observe(const Model& model, const State& state);
    ReadoutValues values() const;

private:
    std::string particle_;
    int axis_ = -1;
    long index_ = -1;  ///< model index of particle_ (-1: the centre of mass)
    bool top_ = false;
    CrossingMeter coord_[3];
    CrossingMeter tilt_;
    // precession: the unwrapped azimuth at the first and last counted tilt crossing
    double phi_raw_ = 0, phi_ = 0, t_prev_ = 0;  ///< the previous sample's azimuth, raw and unwrapped
    bool phi_started_ = false;
    double phi_first_ = std::numeric_limits<double>::quiet_NaN(), phi_last_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace hooke
