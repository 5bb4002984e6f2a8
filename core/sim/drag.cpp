// The user's drag spring (Simulation::grab, drag_to, release): a force term of the model only while
// a user drags. Its energy is part of E (Diagnostics::drag); every change of it that the user makes
// (attaching it stretched, moving its end, letting go) is work done on the system, added to the
// energy reference and to user_work(), so E + W - reference stays the integration's own drift.
#include <algorithm>
#include <cmath>

#include "forces/forces.hpp"
#include "hooke/simulation.hpp"
#include "scenes/json_reader.hpp"

namespace hooke {

using detail::fmt_num;

void Simulation::attach_drag(Model& m) {
    m.drag = DragSpring{};
    m.terms.drag = false;
    if (!drag_) return;
    const long p = m.index_of(drag_->id);
    if (p < 0 || std::size_t(p) >= m.n_free) {  // removed or pinned by an edit: let go
        drag_.reset();
        return;
    }
    m.drag = DragSpring{p, drag_->target, drag_->k, drag_->c};
    m.terms.drag = true;
}

void Simulation::drag_changed() {
    ws_.cache_valid = false;  // cached forces are stale
    checkpoint_ = state_;     // a blow-up replay must not cross the change
    steps_since_check_ = 0;
    // The monitor's margin is relative to the size of the energies: the hand may have put in far
    // more than the scene had (a body at rest has none), so the size grows with it.
    const Diagnostics d = compute_diagnostics(model_, state_);
    energy_scale_ = std::max({energy_scale_, std::fabs(d.total), d.kinetic + d.spring + std::fabs(d.gravity) + d.contact + d.drag});
}

double Simulation::drag_stiffness(std::string_view id) const {
    const long p = model_.index_of(id);
    if (p < 0) throw SceneError("/particle", "no particle with id '" + std::string(id) + "'");
    const double omega = std::min(drag_omega_max, 0.1 / dt());
    return model_.mass[std::size_t(p)] * omega * omega;
}

void Simulation::grab(std::string_view id, const Vec3& target, std::optional<double> k, std::optional<double> c) {
    const long p = model_.index_of(id);
    if (p < 0) throw SceneError("/particle", "no particle with id '" + std::string(id) + "'");
    if (std::size_t(p) >= model_.n_free)
        throw SceneError("/particle", "particle '" + std::string(id) + "' is pinned: it cannot be dragged");
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(target[i])) throw SceneError("/target/" + std::to_string(i), "must be a finite number, got " + fmt_num(target[i]));
    if (spec_.integrator.name == "xpbd")
        throw SceneError("/particle", "xpbd moves positions, not forces: the drag spring needs a force-based integrator "
                                      "(set_integrator rk4, verlet, ...)");
    const double m = model_.mass[std::size_t(p)];
    const double kk = k.value_or(drag_stiffness(id));
    if (!std::isfinite(kk) || !(kk > 0)) throw SceneError("/k", "must be > 0, got " + fmt_num(kk));
    const double h_omega = dt() * std::sqrt(kk / m);
    if (h_omega > drag_h_omega_max)
        throw SceneError("/k", "k = " + fmt_num(kk) + " N/m is too stiff for dt = " + fmt_num(dt()) + " s on a particle of " +
                                   fmt_num(m) + " kg: dt sqrt(k/m) = " + fmt_num(h_omega) + " > " + fmt_num(drag_h_omega_max) +
                                   " (at most " + fmt_num(m * std::pow(drag_h_omega_max / dt(), 2)) + " N/m)");
    const double cc = c.value_or(2 * std::sqrt(kk * m));
    if (!std::isfinite(cc) || !(cc >= 0)) throw SceneError("/c", "must be >= 0, got " + fmt_num(cc));
    if (dt() * cc / m > 1)
        throw SceneError("/c", "c = " + fmt_num(cc) + " kg/s is too strong for dt = " + fmt_num(dt()) + " s: dt c/m = " +
                                   fmt_num(dt() * cc / m) + " > 1");
    release();
    drag_ = DragState{std::string(id), target, kk, cc};
    attach_drag(model_);
    const double u = drag_energy(model_, state_.x.data());
    energy_reference_ += u;
    user_work_ += u;
    drag_changed();
}

void Simulation::drag_to(const Vec3& target) {
    if (!drag_) throw SceneError("/type", "nothing is grabbed: send \"grab\" first");
    for (int i = 0; i < 3; ++i)
        if (!std::isfinite(target[i])) throw SceneError("/target/" + std::to_string(i), "must be a finite number, got " + fmt_num(target[i]));
    const double before = drag_energy(model_, state_.x.data());
    drag_->target = target;
    model_.drag.target = target;
    const double w = drag_energy(model_, state_.x.data()) - before;
    energy_reference_ += w;
    user_work_ += w;
    drag_changed();
}

void Simulation::release() {
    if (!drag_) return;
    const double u = drag_energy(model_, state_.x.data());
    energy_reference_ -= u;
    user_work_ -= u;
    drag_.reset();
    attach_drag(model_);
    drag_changed();
}

}  // namespace hooke
