// The stroboscope (docs/protocol.md "strobe"): the frames' positions are those of the body at
// flash instants only, one spin period 2 pi / |spin| apart (the top's `spin` diagnostic) or 1/hz
// apart, so a top spinning at 100 rad/s, shown at 30-60 frames per second, does not alias into a
// slow or backward spin: the ring stands still and the precession of the axis shows.
//
// The run itself is not changed: the controller takes the same steps, only split at the flashes,
// and a frame's t, hash and diagnostics stay the current state's (the plots go on as before); its
// positions and strains are those of the last flash, whose time is the diagnostic strobe_t. Flash
// instants are kept on their ideal schedule (t_flash + interval, the interval measured at each
// flash), so the step nearest to each is at most dt/2 away and the error does not accumulate.
#include <cmath>
#include <limits>
#include <numbers>

#include <nlohmann/json.hpp>

#include "hooke/controller.hpp"
#include "protocol/fields.hpp"

namespace hooke {

using nlohmann::json;
using protocol::MessageError;

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double max_strobe_hz = 1000;  ///< flashes per simulated second, at most
}  // namespace

double Controller::strobe_interval() const {
    if (!sim_ || !strobe_on_) return nan;
    if (strobe_hz_ > 0) return 1 / strobe_hz_;
    const double spin = top_spin(sim_->model(), sim_->state(), sim_->diagnostics());
    // a spin too slow to matter (or none) has no flash interval worth waiting for
    return std::isfinite(spin) && std::abs(spin) > 1e-9 ? 2 * std::numbers::pi / std::abs(spin) : nan;
}

void Controller::strobe_flash() {
    strobe_x_ = sim_->state().x;
    strobe_t_ = sim_->state().t;
    strobe_period_ = strobe_interval();
    strobe_next_ = strobe_t_ + strobe_period_;
}

void Controller::strobe_sync() {
    if (!sim_ || !strobe_on_) {
        strobe_x_.clear();
        strobe_t_ = strobe_period_ = strobe_next_ = nan;
        return;
    }
    // The state moved by something other than strobed steps (load, reset, seek, restore, an
    // edit): it is a flash, and the schedule starts again from it.
    if (strobe_x_.size() != sim_->state().x.size() || sim_->revision() != strobe_rev_ ||
        !(sim_->state().t == strobe_cursor_t_)) {
        strobe_rev_ = sim_->revision();
        strobe_cursor_t_ = sim_->state().t;
        strobe_flash();
    }
}

void Controller::step_strobed(std::size_t n) {
    if (!strobe_on_) {
        sim_->step(n);
        return;
    }
    strobe_sync();
    const bool adaptive = sim_->integrator().adaptive();
    while (n > 0 && sim_->status() == RunStatus::ok) {
        std::size_t k = n;
        if (std::isfinite(strobe_next_)) {
            // the step nearest to the next flash (at least one step away)
            const double ahead = (strobe_next_ - sim_->state().t) / sim_->dt();
            const double nearest = ahead < 1 ? 1 : std::round(ahead);
            if (adaptive) k = 1;
            else if (nearest < static_cast<double>(n)) k = static_cast<std::size_t>(nearest);
        }
        sim_->step(k);
        n -= k;
        if (sim_->status() != RunStatus::ok) break;
        const double t = sim_->state().t;
        // a flash when this step is the nearest to the flash instant (adaptive: the first at or past it)
        if (std::isfinite(strobe_next_) && (adaptive ? t >= strobe_next_ : t + 0.5 * sim_->dt() >= strobe_next_)) {
            const double ideal = strobe_next_;
            strobe_flash();
            // keep the ideal schedule: the next flash one interval after this one's ideal instant
            if (std::isfinite(strobe_period_)) strobe_next_ = ideal + strobe_period_;
        } else if (!std::isfinite(strobe_next_)) {
            strobe_flash();  // no interval (not spinning yet): every state is shown; look again
        }
    }
    strobe_cursor_t_ = sim_->state().t;
    strobe_rev_ = sim_->revision();
}

json Controller::strobe_event() const {
    const double period = strobe_on_ ? strobe_interval() : nan;
    return json{{"type", "strobe"},
                {"on", strobe_on_},
                {"hz", strobe_on_ && strobe_hz_ > 0 ? json(strobe_hz_) : json(nullptr)},
                {"period", std::isfinite(period) ? json(period) : json(nullptr)}};
}

Reply Controller::on_strobe(const json& msg, Role) {
    need_scene();
    const bool on = protocol::get_bool(msg, "on", true);
    double hz = 0;
    if (on && msg.contains("hz") && !msg["hz"].is_null()) {
        hz = protocol::get_number(msg, "hz", 0, max_strobe_hz);
        if (!(hz > 0)) throw MessageError("invalid", "/hz", "must be > 0 flashes per second (or null: one flash per spin turn)");
    }
    if (on && hz == 0 && !std::isfinite(top_spin(sim_->model(), sim_->state(), sim_->diagnostics())))
        throw MessageError("invalid", "/hz",
                           "this scene has no spin to follow (it is not a top: no pivot and axis roles); give hz, the flashes per second");
    strobe_on_ = on;
    strobe_hz_ = hz;
    strobe_x_.clear();  // the current state is the first flash
    strobe_sync();
    Reply out;
    out.broadcast.push_back(strobe_event());
    out.frame = true;
    return out;
}

}  // namespace hooke
