// XPBD: every spring a compliant distance constraint C = |x_b - x_a| - L0 with compliance
// alpha = 1/k and the spring's dashpot as constraint damping, solved by Gauss-Seidel over the
// springs in a fixed order (grouped by a colouring of the spring graph, order_springs()), in
// small substeps (Macklin, Mueller, Chentanez 2016, "XPBD"; Macklin et
// al. 2019, "Small steps in physics simulation"). Planes are inequality constraints d >= Delta
// with Coulomb friction (static in the position solve, dynamic in the velocity update).
//
// One substep of h_s = h / substeps:
//   v += h_s g;  x_prev = x;  x += h_s v;                          (predict)
//   lambda_j = 0;  repeat `iterations` times, springs in that order, then planes:
//     a~ = alpha / h_s^2, gamma = a~ c h_s,
//     dlambda = (-C - a~ lambda - gamma grad C . (x - x_prev)) / ((1 + gamma) (w_a + w_b) + a~),
//     x_a -= w_a dlambda n, x_b += w_b dlambda n;  lambda += dlambda
//     plane: d < Delta -> x += (Delta - d) nu (the push accumulates per particle)
//   static friction: a particle in contact whose tangential displacement in the substep is within
//     mu times its normal push is put back tangentially (it sticks);
//   v = (x - x_prev) / h_s;  contacts: inward normal velocity removed (no restitution), dynamic
//     friction removes min(mu push / h_s, |v_t|) of the tangential velocity.
// With one iteration a substep is a linearised implicit Euler step of the springs, so the method
// is first order in h_s and damps the spring vibrations numerically (unconditionally stable: no
// omega_max limit). W accumulates the dashpots' c (dC/dt)^2 h_s and the kinetic energy that the
// contact velocity update removes (the stopped approach, dynamic friction); the numerical damping
// and the energy of an impact absorbed by the position projection are not in W, so a falling
// E + W is integration error.
// Only + - * / and sqrt in the step (bit-identical native and wasm).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "hooke/scene.hpp"
#include "integrators/xpbd.hpp"
#include "integrators/xpbd_sweep.hpp"

namespace hooke {

namespace {

std::string known_options() { return "substeps, iterations, tolerance"; }

bool whole(double v) { return v == std::floor(v) && v < 1e9; }

class Xpbd final : public Integrator {
public:
    explicit Xpbd(const IntegratorSpec& spec) {
        for (const auto& [key, value] : spec.options) {
            if (key == "substeps") {
                if (!(value >= 1) || !whole(value))
                    throw std::invalid_argument("xpbd: option 'substeps' must be a whole number >= 1, got " + fmt(value));
                substeps_ = int(value);
            } else if (key == "iterations") {
                if (!(value >= 1) || !whole(value))
                    throw std::invalid_argument("xpbd: option 'iterations' must be a whole number >= 1, got " + fmt(value));
                iterations_ = int(value);
            } else if (key == "tolerance") {
                if (!(value >= 0) || !std::isfinite(value))
                    throw std::invalid_argument("xpbd: option 'tolerance' must be >= 0 [m], got " + fmt(value));
                tolerance_ = value;
            } else {
                throw std::invalid_argument("xpbd: unknown option '" + key + "' (known: " + known_options() + ")");
            }
        }
    }

    std::string_view name() const override { return "xpbd"; }
    std::string_view label() const override { return "XPBD"; }
    int evals_per_step() const override { return tolerance_ > 0 ? 0 : substeps_ * iterations_; }

    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        const std::size_t nf = m.n_free, ns = m.n_springs();
        x_prev_.resize(3 * m.n);
        lambda_.resize(ns);
        push_.resize(m.n);
        plane_of_.resize(m.n);
        const double hs = h / substeps_;
        // Per-spring constants of this substep length: a~ = 1/(k h_s^2), gamma = a~ c h_s and the
        // denominator (1 + gamma)(w_a + w_b) + a~. The workspace flag drops them after an edit.
        if (!ws.cache_valid || cached_model_ != &m || cached_hs_ != hs || alpha_.size() != ns) {
            alpha_.resize(ns);
            gamma_.resize(ns);
            denom_.resize(ns);
            const double inv_hs2 = 1.0 / (hs * hs);
            order_springs(m);
            // Everything the sweep reads per spring, in sweep order q, so that it streams through
            // contiguous arrays (and the lane paths load 2 or 4 springs at once).
            qa_.resize(ns);
            qb_.resize(ns);
            wa_.resize(ns);
            wb_.resize(ns);
            rest_.resize(ns);
            for (std::size_t q = 0; q < ns; ++q) {
                const std::size_t j = order_[q];
                qa_[q] = m.spring_a[j];
                qb_[q] = m.spring_b[j];
                wa_[q] = m.inv_mass[m.spring_a[j]];
                wb_[q] = m.inv_mass[m.spring_b[j]];
                rest_[q] = m.spring_rest[j];
                alpha_[q] = inv_hs2 / m.spring_k[j];
                gamma_[q] = alpha_[q] * m.spring_c[j] * hs;
                const double w = m.inv_mass[m.spring_a[j]] + m.inv_mass[m.spring_b[j]];
                denom_[q] = (1 + gamma_[q]) * w + alpha_[q];
            }
            cached_model_ = &m;
            cached_hs_ = hs;
            ws.cache_valid = true;
        }
        double* x = s.x.data();
        double* v = s.v.data();
        const detail::XpbdSweep sweep = detail::xpbd_sweep_for_path();
        const detail::XpbdDampingWork damping_work = detail::xpbd_damping_work_for_path();
        const double g[3] = {m.gravity[0], m.gravity[1], m.gravity[2]};
        int sweeps = 0;
        for (int sub = 0; sub < substeps_; ++sub) {
            std::copy(s.x.begin(), s.x.end(), x_prev_.begin());
            for (std::size_t i = 0; i < nf; ++i)
                for (int d = 0; d < 3; ++d) {
                    v[3 * i + d] += hs * g[d];
                    x[3 * i + d] += hs * v[3 * i + d];
                }
            std::fill(lambda_.begin(), lambda_.end(), 0.0);
            std::fill(push_.begin(), push_.end(), 0.0);
            for (int it = 0; it < iterations_; ++it) {
                ++sweeps;
                double worst = 0;
                const detail::XpbdSprings S{qa_.data(),    qb_.data(),    wa_.data(),    wb_.data(),     rest_.data(),
                                            alpha_.data(), gamma_.data(), denom_.data(), lambda_.data()};
                for (std::size_t c = 0; c + 1 < groups_.size(); ++c)
                    worst = sweep(S, groups_[c], groups_[c + 1], x, x_prev_.data(), worst);
                for (std::size_t p = 0; p < m.planes.size(); ++p) {
                    const Plane& pl = m.planes[p];
                    for (std::size_t i = 0; i < nf; ++i) {
                        const double d = pl.normal[0] * (x[3 * i] - pl.point[0]) + pl.normal[1] * (x[3 * i + 1] - pl.point[1]) +
                                         pl.normal[2] * (x[3 * i + 2] - pl.point[2]);
                        if (d >= pl.reach) continue;
                        const double pen = pl.reach - d;
                        for (int k = 0; k < 3; ++k) x[3 * i + k] += pen * pl.normal[k];
                        push_[i] += pen;
                        plane_of_[i] = std::uint32_t(p);
                        worst = std::max(worst, pen);
                    }
                }
                if (tolerance_ > 0 && worst <= tolerance_) break;
            }
            // Contacts: static friction on the substep's displacement, then the velocities.
            const double hs_inv = 1.0 / hs;
            for (std::size_t i = 0; i < nf; ++i) {
                if (push_[i] == 0) continue;
                const Plane& pl = m.planes[plane_of_[i]];
                double dx[3];
                for (int k = 0; k < 3; ++k) dx[k] = x[3 * i + k] - x_prev_[3 * i + k];
                const double dn = dx[0] * pl.normal[0] + dx[1] * pl.normal[1] + dx[2] * pl.normal[2];
                double t[3];
                for (int k = 0; k < 3; ++k) t[k] = dx[k] - dn * pl.normal[k];
                const double tt = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
                const double cap = pl.friction * push_[i];
                if (tt <= cap * cap)
                    for (int k = 0; k < 3; ++k) x[3 * i + k] -= t[k];
            }
            for (std::size_t e = 0; e < 3 * nf; ++e) v[e] = (x[e] - x_prev_[e]) * hs_inv;
            double removed = 0;
            for (std::size_t i = 0; i < nf; ++i) {
                if (push_[i] == 0) continue;
                const Plane& pl = m.planes[plane_of_[i]];
                double* vi = v + 3 * i;
                const double ke0 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
                double vn = vi[0] * pl.normal[0] + vi[1] * pl.normal[1] + vi[2] * pl.normal[2];
                if (vn < 0) {
                    for (int k = 0; k < 3; ++k) vi[k] -= vn * pl.normal[k];
                    vn = 0;
                }
                double vt[3];
                for (int k = 0; k < 3; ++k) vt[k] = vi[k] - vn * pl.normal[k];
                const double vt_len = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
                if (vt_len > 0 && pl.friction > 0) {
                    const double cut = std::min(pl.friction * push_[i] * hs_inv, vt_len);
                    for (int k = 0; k < 3; ++k) vi[k] -= cut * vt[k] / vt_len;
                }
                const double ke1 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
                removed += 0.5 * m.mass[i] * (ke0 - ke1);  // the stopped approach and friction's share
            }
            if (m.terms.spring_damping)
                removed = damping_work(m.spring_a.data(), m.spring_b.data(), m.spring_c.data(), ns, x, v, hs, removed);
            s.dissipated += removed;
        }
        s.t += h;
        StepStats st;
        st.force_evals = sweeps;
        st.solver_iterations = sweeps;
        st.h = h;
        return st;
    }

    void check_model(const Model& m) const override {
        std::vector<Issue> issues;
        for (std::size_t j = 0; j < m.n_springs(); ++j)
            if (m.inv_mass[m.spring_a[j]] == 0 && m.inv_mass[m.spring_b[j]] == 0)
                issues.push_back({"/springs/" + std::to_string(j),
                                  "xpbd makes every spring a constraint, and this one joins two pinned particles "
                                  "(nothing can move to satisfy it); remove the spring or unpin an end"});
        if (!issues.empty()) throw SceneError(std::move(issues));
    }

private:
    /// The Gauss-Seidel order: springs grouped by a greedy edge colouring in spring order (colour
    /// c = the first colour neither end has used yet), each group in spring order. Springs of one
    /// group share no particle, so consecutive updates do not wait on each other; the order is a
    /// function of the spring list alone (deterministic, the same on every platform).
    void order_springs(const Model& m) {
        const std::size_t ns = m.n_springs();
        constexpr unsigned kColours = 64;  // the last one takes whatever finds the others used
        std::vector<std::uint64_t> used(m.n, 0);
        std::vector<std::uint32_t> colour(ns);
        std::vector<std::size_t> count(kColours + 1, 0);
        for (std::size_t j = 0; j < ns; ++j) {
            const std::uint64_t taken = used[m.spring_a[j]] | used[m.spring_b[j]];
            unsigned c = 0;
            while (c < kColours - 1 && (taken >> c & 1u)) ++c;
            colour[j] = c;
            used[m.spring_a[j]] |= std::uint64_t(1) << c;
            used[m.spring_b[j]] |= std::uint64_t(1) << c;
            ++count[c + 1];
        }
        for (unsigned c = 1; c <= kColours; ++c) count[c] += count[c - 1];
        groups_.assign(count.begin(), count.end());  // group c is [groups_[c], groups_[c + 1])
        order_.resize(ns);
        for (std::size_t j = 0; j < ns; ++j) order_[count[colour[j]]++] = std::uint32_t(j);
    }

    static std::string fmt(double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.6g", v);
        return buf;
    }
    int substeps_ = 1;
    int iterations_ = 1;
    double tolerance_ = 0;
    std::vector<double> x_prev_, push_;
    // Per spring in sweep order q (order_[q] is the spring; integrators/xpbd_sweep.hpp): ends,
    // their 1/m, rest length, a~, gamma, the denominator, and lambda within a substep.
    std::vector<std::uint32_t> qa_, qb_;
    std::vector<double> wa_, wb_, rest_, alpha_, gamma_, denom_, lambda_;
    std::vector<std::size_t> groups_;  ///< colour group boundaries in sweep order (kColours + 1)
    const Model* cached_model_ = nullptr;
    double cached_hs_ = 0;
    std::vector<std::uint32_t> plane_of_, order_;
};

}  // namespace

std::unique_ptr<Integrator> make_xpbd(const IntegratorSpec& spec) { return std::make_unique<Xpbd>(spec); }

}  // namespace hooke
