// rattle: springs chosen as constraints (hooke/constraints.hpp) become holonomic distance
// constraints |x_a - x_b| = d; the other springs, gravity and the planes stay force elements.
// Velocity Verlet with SHAKE position projection and RATTLE velocity projection (Andersen 1983;
// Leimkuhler & Reich, "Simulating Hamiltonian Dynamics", ch. 7):
//   v+ = v + h/2 (a - M^-1 G(x)^T l),   x' = x + h v+,   g(x') = 0              (SHAKE, for l)
//   v' = v+ + h/2 (a' - M^-1 G(x')^T m),                  G(x') v' = 0           (RATTLE, for m)
// with a = M^-1 f(x) of the force elements only. Second order, symplectic, time-reversible;
// conserves linear and angular momentum (the constraint forces are central pair forces).
// rattle4 composes it as Yoshida's triple jump (h w1, h w0, h w1; w1 = 1/(2 - 2^(1/3)),
// w0 = 1 - 2 w1): fourth order, still symmetric and symplectic.
//
// The constraint lengths d are the distances at the first step (the body as it starts: a top
// started stretched by its spin stays at that shape), or the rest lengths L0 with the option
// rest_lengths = 1. The lesson bodies are over-constrained (the cube: 28 constraints for 18
// degrees of freedom), so G M^-1 G^T is singular. Up to kDenseMax constraints both projections
// are Newton iterations on the normal equations, on a largest independent subset of the
// constraints chosen once (column-pivoted QR of G^T at the first state: the cube's 18 of 28): the
// subset spans the same correction directions M^-1 G^T, so where it holds the rigid body's
// redundant constraints hold too; every step checks all of them, and goes back to the whole set
// (below) the first time one does not. On the subset SHAKE is quasi-Newton with the regularised
// Cholesky of the start-of-step matrix (below) while the residual falls at least 4x per
// iteration, then Newton with the Jacobian G(x) M^-1 G0^T factorised by a partial-pivot LU
// (regular on an independent set) and kept while it converges that fast (refactorised at the
// current x otherwise); RATTLE, a linear problem, is one solve with
// (G M^-1 G^T + mu I), mu = 1e-9 of its largest diagonal entry, factorised by Cholesky once per
// step at the end positions, and a check. On the whole set (no independent subset found, or after
// the fallback) SHAKE is a quasi-Newton iteration with that regularised Cholesky of the
// start-of-step matrix (the previous step's RATTLE matrix, reused): the regularisation only slows
// it by mu over the smallest non-zero eigenvalue, and its null-space part of dl does not move the
// particles (G^T dl = 0); when it converges slowly (the residual falls by less than 4x per
// iteration: the body turns far in one step) SHAKE goes on with Newton's exact Jacobian,
// factorised by a rank-revealing LU (Eigen::FullPivLU) at every iteration.
// Above kDenseMax constraints both are Gauss-Seidel sweeps over the constraints (SHAKE and
// RATTLE as first written, no factorisation). Both stop when every constraint holds to the
// relative tolerance `tol` (|d'^2 - d^2| / (2 d^2) for positions, |n . (v_b - v_a)| / v_scale
// for velocities, v_scale the largest particle speed) and fail the step, as a clear stop, after
// `max_iterations` iterations (or sweeps). StepStats::solver_iterations counts them for both
// projections, constraint_residual the largest relative residual left after the step.
//
// Dashpots on constraint springs do no work (the velocity constraint makes (v_b - v_a) . n zero)
// and are left out.
//
// Planes (option planes = "constraint", the default) are inequality constraints d_i >= c on
// every free particle (d = n . (x - point); c = the reach, where xpbd puts the surface too, or the
// lowest particle's d at the first step when that is less: a body started resting in the contact
// layer stays there). The penalty force, its barrier and the normal damping are not used. After SHAKE, the particles below a
// plane by more than the contact tolerance (tol times the largest constraint length) form the
// contact set C; the dense solver moves them out with the constrained body's response:
// Delta x = P M^-1 N^T mu, P = I - M^-1 G^T (G M^-1 G^T + mu I)^-1 G (the start-of-step matrix
// SHAKE factorised), S mu = penetration with S = N P M^-1 N^T (|C| x |C|, a complete orthogonal
// decomposition: four corners of a face on the floor make it singular), pushing only: a linear
// complementarity problem solved by principal pivoting (a multiplier that would pull releases
// its contact, a released contact still inside comes back). v follows by Delta x / h, SHAKE
// restores the distances, and the loop repeats until no particle is below the tolerance (at most
// max_iterations times, then a clear stop). RATTLE then works on the velocities of the particles
// in contact (pushed in this substep, or within the tolerance of the surface): the approaching
// normal velocity is removed (n . v >= 0, restitution 0; the same complementarity problem on the
// totals of this projection, so a contact may give back what an earlier pass gave it), and
// Coulomb friction: the tangential impulses that would stop every contact particle, solved with
// the body's response; a contact whose total stays within mu_plane times its normal impulse of the
// substep (both projections') sticks, the others slide with that cap against their sliding
// velocity (a block decelerates at mu g). RATTLE's distance projection follows each pass, and the
// passes repeat until nothing changes by more than the velocity tolerance (friction for at most
// kFrictionPasses of them). The sparse (Gauss-Seidel) solver pushes each particle alone and
// alternates with its sweeps. A substep with contacts adds its fall of E = T + V (gravity and
// soft springs) to W: the inelastic impacts, the friction and that substep's integration error.
// rattle4 takes a step in which a contact acts (or in which its trial fails) as one rattle step:
// the triple jump's backward middle substep would run an impact and friction backwards in time.
// With planes = "penalty" the planes stay penalty forces with their barrier (the contact layer
// then limits the step as it does for verlet).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>

#include "forces/forces.hpp"
#include "integrators/constraint_methods.hpp"

namespace hooke {

namespace {

class Rattle final : public Integrator {
public:
    Rattle(const IntegratorSpec& spec, bool fourth) : fourth_(fourth) {
        for (const auto& [key, value] : spec.options) {
            if (key == "tol") {
                if (!(value > 0) || !(value < 1e-2))
                    throw std::invalid_argument(std::string(name()) + ": tol must be in (0, 1e-2), got " + fmt(value));
                tol_ = value;
            } else if (key == "max_iterations") {
                if (!(value >= 1) || value != std::floor(value) || value > 1e6)
                    throw std::invalid_argument(std::string(name()) + ": max_iterations must be an integer in [1, 1e6], got " +
                                                fmt(value));
                max_iter_ = int(value);
            } else if (key == "rest_lengths") {
                if (value != 0 && value != 1)
                    throw std::invalid_argument(std::string(name()) + ": rest_lengths must be 0 or 1, got " + fmt(value));
                rest_lengths_ = value == 1;
            } else if (key == "reduce") {
                if (value != 0 && value != 1)
                    throw std::invalid_argument(std::string(name()) + ": reduce must be 0 or 1, got " + fmt(value));
                reduce_ = value == 1;
            }
            // Other keys belong to other methods (a scene keeps its options across set_integrator).
        }
        if (const auto it = spec.text_options.find("planes"); it != spec.text_options.end()) {
            if (it->second != "constraint" && it->second != "penalty")
                throw std::invalid_argument(std::string(name()) +
                                            ": option planes must be \"constraint\" or \"penalty\", got \"" + it->second + "\"");
            plane_constraints_ = it->second == "constraint";
        }
    }
    std::string_view name() const override { return fourth_ ? "rattle4" : "rattle"; }
    std::string_view label() const override { return fourth_ ? "RATTLE 4th order" : "RATTLE"; }
    int evals_per_step() const override { return fourth_ ? 3 : 1; }

    StepStats step(const Model& m, State& s, Workspace& ws, double h) override {
        if (&m != model_ || m.n != n_ || m.n_springs() != n_springs_) setup(m, s);
        ws.reserve(m, 2);
        planes_ = plane_constraints_ && !m.planes.empty() ? &m.planes : nullptr;  // read each step: live edits
        if (planes_ && surface_.size() != planes_->size()) contact_surfaces(s);
        StepStats st;
        st.h = h;
        st.force_evals = 0;
        residual_ = 0;
        if (!fourth_) {
            substep(s, ws, h, st);
        } else {
            // A step in which a plane contact acts is one rattle step: the triple jump's backward
            // middle substep would run the impact and the friction backwards in time, and at an
            // impact the motion is not smooth enough for its order anyway.
            if (planes_) {
                trial_ = s;
                contact_seen_ = false;
            }
            const double w1 = 1.0 / (2.0 - std::cbrt(2.0)), w0 = 1.0 - 2.0 * w1;
            try {
                substep(s, ws, w1 * h, st);
                if (!contact_seen_) substep(s, ws, w0 * h, st);
                if (!contact_seen_) substep(s, ws, w1 * h, st);
            } catch (const std::runtime_error&) {
                if (!planes_) throw;
                contact_seen_ = true;  // a trial that meets a plane may fail where one rattle step does not
            }
            if (contact_seen_) {
                s = trial_;
                ws.cache_valid = false;  // the cached force was the trial's
                residual_ = 0;
                substep(s, ws, h, st);
            }
        }
        st.constraint_residual = residual_;
        return st;
    }

private:
    struct Constraint {
        std::uint32_t a, b;  // model indices
        double wa, wb;       // inverse masses (0 for pinned)
        double d2;           // squared length [m^2]
    };

    static std::string fmt(double x) {
        char b[32];
        std::snprintf(b, sizeof b, "%.6g", x);
        return b;
    }

    void setup(const Model& m, const State& s) {
        model_ = &m;
        n_ = m.n;
        n_springs_ = m.n_springs();
        const auto chosen = select_constraints(m.integrator.constraints, m.spring_k, m.spring_rigid);
        soft_ = m;
        soft_.spring_a.clear();
        soft_.spring_b.clear();
        soft_.spring_k.clear();
        soft_.spring_c.clear();
        soft_.spring_rest.clear();
        soft_.spring_rigid.clear();
        soft_.terms.spring_damping = false;
        if (plane_constraints_) {
            soft_.planes.clear();
            soft_.terms.planes = soft_.terms.plane_friction = soft_.terms.plane_damping = false;
        }
        cons_.clear();
        for (std::size_t k = 0; k < m.n_springs(); ++k) {
            const std::uint32_t a = m.spring_a[k], b = m.spring_b[k];
            if (!chosen[k]) {
                soft_.spring_a.push_back(a);
                soft_.spring_b.push_back(b);
                soft_.spring_k.push_back(m.spring_k[k]);
                soft_.spring_c.push_back(m.spring_c[k]);
                soft_.spring_rest.push_back(m.spring_rest[k]);
                if (m.spring_c[k] > 0) soft_.terms.spring_damping = true;
                continue;
            }
            Constraint c{a, b, m.inv_mass[a], m.inv_mass[b], 0};
            if (c.wa + c.wb == 0) continue;  // both pinned: rejected by the scene check; nothing to move
            if (rest_lengths_) {
                c.d2 = m.spring_rest[k] * m.spring_rest[k];
            } else {
                const double* xa = &s.x[3 * std::size_t(a)];
                const double* xb = &s.x[3 * std::size_t(b)];
                const double dx = xb[0] - xa[0], dy = xb[1] - xa[1], dz = xb[2] - xa[2];
                c.d2 = dx * dx + dy * dy + dz * dz;
            }
            cons_.push_back(c);
        }
        soft_.incidence = std::make_shared<const SpringIncidence>(spring_incidence(soft_));
        dense_ = cons_.size() <= kDenseMax;
        all_.resize(cons_.size());
        for (std::size_t k = 0; k < cons_.size(); ++k) all_[k] = std::uint32_t(k);
        act_ = all_;
        independent_ = false;
        if (dense_ && reduce_ && !cons_.empty()) choose_independent(s);
        build_touch();
        factored_ = false;
        v_dependent_ = soft_.terms.spring_damping || soft_.terms.plane_friction || soft_.terms.plane_damping;
        len_scale_ = 0;
        for (const auto& c : cons_) len_scale_ = std::max(len_scale_, std::sqrt(c.d2));
        if (!(len_scale_ > 0)) len_scale_ = 1.0;
        cjn_.assign(m.n, 0.0);
        cjt_.assign(3 * m.n, 0.0);
        cjv_.assign(m.n, 0.0);
        cplane_.assign(m.n, -1);
        surface_.clear();
        x0_.assign(3 * m.n, 0.0);
        cache_ok_ = false;
    }

    /// The constraints the dense solver works on: a largest independent subset of the rows of G
    /// at the first state (column-pivoted QR of G^T, rank at 1e-10 of the largest pivot). A rigid
    /// body's redundant constraints (the cube: 28 springs, 18 degrees of freedom) then hold with
    /// the others: the correction space M^-1 G^T is the same, and every step checks all of them
    /// (solve_all() goes back to the whole set if one does not).
    void choose_independent(const State& s) {
        const std::size_t nc = cons_.size();
        Eigen::MatrixXd gt = Eigen::MatrixXd::Zero(Eigen::Index(3 * n_), Eigen::Index(nc));
        for (std::size_t k = 0; k < nc; ++k) {
            const auto& c = cons_[k];
            for (int q = 0; q < 3; ++q) {
                const double r = s.x[3 * std::size_t(c.b) + q] - s.x[3 * std::size_t(c.a) + q];
                // Rows of pinned particles stay zero: they do not move.
                if (c.wb > 0) gt(Eigen::Index(3 * c.b + q), Eigen::Index(k)) = r * std::sqrt(c.wb);
                if (c.wa > 0) gt(Eigen::Index(3 * c.a + q), Eigen::Index(k)) = -r * std::sqrt(c.wa);
            }
        }
        Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(gt);
        qr.setThreshold(1e-10);  // rank() reads it; the pivots do not depend on it
        const Eigen::Index rank = qr.rank();
        if (rank <= 0 || std::size_t(rank) == nc) return;
        std::vector<std::uint32_t> keep;
        for (Eigen::Index i = 0; i < rank; ++i) keep.push_back(std::uint32_t(qr.colsPermutation().indices()(i)));
        std::sort(keep.begin(), keep.end());
        act_ = keep;
        independent_ = true;
    }

    /// Back to every constraint (a redundant one was left unsatisfied by the subset).
    void solve_all() {
        act_ = all_;
        independent_ = false;
        build_touch();
        factored_ = false;
    }

    /// Per particle, the active constraints that move it (as positions in act_) and the sign of
    /// their pull on it; the solver's arrays sized to act_.
    void build_touch() {
        touch_offsets_.assign(n_ + 1, 0);
        for (std::uint32_t k : act_) {
            ++touch_offsets_[cons_[k].a + 1];
            ++touch_offsets_[cons_[k].b + 1];
        }
        for (std::size_t p = 0; p < n_; ++p) touch_offsets_[p + 1] += touch_offsets_[p];
        touch_.assign(2 * act_.size(), {0, 0.0});
        std::vector<std::uint32_t> fill(touch_offsets_.begin(), touch_offsets_.end() - 1);
        for (std::size_t i = 0; i < act_.size(); ++i) {
            const auto& c = cons_[act_[i]];
            touch_[fill[c.a]++] = {std::uint32_t(i), -c.wa};
            touch_[fill[c.b]++] = {std::uint32_t(i), c.wb};
        }
        if (dense_) {
            const auto na = Eigen::Index(act_.size());
            mat_.setZero(na, na);
            rhs_.setZero(na);
            sol_.setZero(na);
            dirs_.assign(3 * act_.size(), 0.0);
        }
    }

    /// The largest relative residual |d'^2 - d^2| / (2 d^2) over every constraint (active or not).
    double position_residual(const double* x) const {
        double worst = 0;
        for (const auto& c : cons_) {
            const double* xa = &x[3 * std::size_t(c.a)];
            const double* xb = &x[3 * std::size_t(c.b)];
            const double r[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
            worst = std::max(worst, std::fabs(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] - c.d2) / (2 * c.d2));
        }
        return worst;
    }

    /// One velocity-Verlet step with SHAKE and RATTLE projections.
    void substep(State& s, Workspace& ws, double h, StepStats& st) {
        const Model& m = soft_;
        double* a = ws[0];
        double* x = s.x.data();
        double* v = s.v.data();
        const std::size_t e = 3 * m.n_free;
        // The cached acceleration is the force at the start of this step unless an edit, a restore
        // or the barrier moved the state (cache_valid) or h changed under friction (its cap is h's).
        const bool h_matters = m.terms.plane_friction && h != cached_h_;
        const bool reuse_ok = ws.cache_valid && cache_ok_;  // x is where the last substep left it
        if (!ws.cache_valid || !cache_ok_ || h_matters) {
            power_ = eval_accel(m, x, v, h, a);
            ++st.force_evals;
            ws.cache_valid = true;
        }
        const double hh = 0.5 * h;
        const double e_before = planes_ ? energy(x, v) : 0.0;
        std::copy(x, x + 3 * m.n, x0_.data());
        for (std::size_t i = 0; i < e; ++i) {
            v[i] += hh * a[i];
            x[i] += h * v[i];
        }
        if (dense_) {
            // The matrix of the start-of-step directions: the last RATTLE's, unless x moved since.
            if (!factored_ || !reuse_ok) factor(x0_.data());
            st.solver_iterations += shake_newton(x, v, h);
        } else {
            st.solver_iterations += shake(x, v, h);
        }
        if (planes_) {
            std::fill(cjn_.begin(), cjn_.end(), 0.0);
            std::fill(cjt_.begin(), cjt_.end(), 0.0);
            std::fill(cplane_.begin(), cplane_.end(), -1);
            st.solver_iterations += shake_contacts(x, v, h);
        }
        const double* v_end = v;
        if (v_dependent_) {
            double* vp = ws[1];
            for (std::size_t i = 0; i < e; ++i) vp[i] = v[i] + hh * a[i];
            for (std::size_t i = e; i < 3 * m.n; ++i) vp[i] = 0.0;
            v_end = vp;
        }
        const double p0 = power_;
        power_ = eval_accel(m, x, v_end, h, a);
        ++st.force_evals;
        for (std::size_t i = 0; i < e; ++i) v[i] += hh * a[i];
        if (dense_) {
            factor(x);
            st.solver_iterations += rattle_newton(x, v);
        } else {
            st.solver_iterations += rattle(x, v);
        }
        bool touched = false;
        if (planes_) {
            st.solver_iterations += rattle_contacts(x, v);
            for (std::size_t i = 0; i < m.n_free && !touched; ++i) touched = cplane_[i] >= 0;
            contact_seen_ = contact_seen_ || touched;
        }
        // A substep with contacts: W takes its fall of T + V (the impacts, friction, and the
        // dashpots' share, which the power term would otherwise count).
        s.dissipated += touched ? e_before - energy(x, v) : hh * (p0 + power_);
        s.t += h;
        cache_ok_ = true;
        cached_h_ = h;
    }

    /// T + V of the motion the contacts act on: kinetic, gravity and the soft springs [J] (the
    /// constraint lengths do not change).
    double energy(const double* x, const double* v) const {
        const Model& m = soft_;
        double e = 0;
        for (std::size_t i = 0; i < m.n_free; ++i) {
            const double* vi = &v[3 * i];
            const double* xi = &x[3 * i];
            e += 0.5 * m.mass[i] * (vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]) -
                 m.mass[i] * (m.gravity[0] * xi[0] + m.gravity[1] * xi[1] + m.gravity[2] * xi[2]);
        }
        for (std::size_t k = 0; k < m.n_springs(); ++k) {
            const double* xa = &x[3 * std::size_t(m.spring_a[k])];
            const double* xb = &x[3 * std::size_t(m.spring_b[k])];
            const double l = std::sqrt((xb[0] - xa[0]) * (xb[0] - xa[0]) + (xb[1] - xa[1]) * (xb[1] - xa[1]) +
                                       (xb[2] - xa[2]) * (xb[2] - xa[2]));
            e += 0.5 * m.spring_k[k] * (l - m.spring_rest[k]) * (l - m.spring_rest[k]);
        }
        return e;
    }

    /// Each plane's contact surface d = c: its reach, or the lowest distance of a free particle
    /// now when that is less (a body that starts resting inside the contact layer, as the penalty
    /// force holds it, stays where it is instead of being thrown out in one step).
    void contact_surfaces(const State& s) {
        surface_.assign(planes_->size(), 0.0);
        for (std::size_t p = 0; p < planes_->size(); ++p) {
            const Plane& pl = (*planes_)[p];
            double c = pl.reach;
            for (std::size_t i = 0; i < soft_.n_free; ++i) {
                const double* xi = &s.x[3 * i];
                c = std::min(c, pl.normal[0] * (xi[0] - pl.point[0]) + pl.normal[1] * (xi[1] - pl.point[1]) +
                                    pl.normal[2] * (xi[2] - pl.point[2]));
            }
            surface_[p] = c;
        }
    }

    /// Free particle i's distance above its nearest plane's contact surface, d - c [m]
    /// (negative: inside), and that plane in `plane`.
    double gap_of(const double* x, std::size_t i, int& plane) const {
        double best = std::numeric_limits<double>::infinity();
        plane = -1;
        const double* xi = &x[3 * i];
        for (std::size_t p = 0; p < planes_->size(); ++p) {
            const Plane& pl = (*planes_)[p];
            const double d = pl.normal[0] * (xi[0] - pl.point[0]) + pl.normal[1] * (xi[1] - pl.point[1]) +
                             pl.normal[2] * (xi[2] - pl.point[2]) - surface_[p];
            if (d < best) best = d, plane = int(p);
        }
        return best;
    }

    /// out (3n) = P M^-1 N^T e: how the constrained body moves for a unit multiplier on particle p
    /// along the normal nu, with the factorised matrix and directions of the dense solver.
    void response(std::size_t p, const double* nu, double* out) {
        std::fill(out, out + 3 * n_, 0.0);
        const double w = soft_.inv_mass[p];
        for (int q = 0; q < 3; ++q) out[3 * p + q] = w * nu[q];
        const std::size_t na = act_.size();
        if (na == 0) return;
        for (std::size_t k = 0; k < na; ++k) {
            const auto& c = cons_[act_[k]];
            const double* r = &dirs_[3 * k];
            double g = 0;
            for (int q = 0; q < 3; ++q) g += r[q] * (out[3 * std::size_t(c.b) + q] - out[3 * std::size_t(c.a) + q]);
            rhs_(Eigen::Index(k)) = g;
        }
        sol_ = -llt_.solve(rhs_);
        apply(sol_, out, 0.0, nullptr);
    }

    /// The multipliers on the rows cidx_ (particle) x cdir_ (direction, 3 per row) that make
    /// N Delta = cneed_ with Delta = sum mu_j P M^-1 N^T e_j. With `push_only`, rows whose mu would
    /// be negative (contacts that would pull) are released one at a time, the most negative first.
    /// Delta in delta_, mu in cmu_.
    void solve_contacts(bool push_only = true, const std::vector<double>* base = nullptr) {
        const std::size_t nc = cidx_.size(), len = 3 * n_;
        resp_.resize(nc * len);
        for (std::size_t j = 0; j < nc; ++j) response(cidx_[j], &cdir_[3 * j], &resp_[j * len]);
        Eigen::MatrixXd full = Eigen::MatrixXd::Zero(Eigen::Index(nc), Eigen::Index(nc));
        for (std::size_t q = 0; q < nc; ++q) {
            const double* nu = &cdir_[3 * q];
            for (std::size_t j = 0; j < nc; ++j) {
                const double* d = &resp_[j * len + 3 * cidx_[q]];
                full(Eigen::Index(q), Eigen::Index(j)) = nu[0] * d[0] + nu[1] * d[1] + nu[2] * d[2];
            }
        }
        // From multipliers already applied (base): the totals z = base + dmu solve the same problem
        // with need + S base, and dmu = z - base is applied (a contact may give back what it took).
        if (base)
            for (std::size_t q = 0; q < nc; ++q)
                for (std::size_t j = 0; j < nc; ++j) cneed_[q] += full(Eigen::Index(q), Eigen::Index(j)) * (*base)[j];
        // Pushing only: a linear complementarity problem (S mu - need >= 0, mu >= 0, complementary),
        // by principal pivoting: solve the equalities on a working set, release its most negative
        // multiplier, or take in the released row that is violated most; a bounded number of pivots.
        std::vector<char> in(nc, 1);
        cmu_.assign(nc, 0.0);
        double need_max = 0;
        for (double c : cneed_) need_max = std::max(need_max, std::fabs(c));
        const double wtol = tol_ * need_max;
        for (std::size_t pass = 0; pass < 4 * nc + 4; ++pass) {
            std::vector<std::size_t> on;
            for (std::size_t j = 0; j < nc; ++j)
                if (in[j]) on.push_back(j);
            std::fill(cmu_.begin(), cmu_.end(), 0.0);
            if (!on.empty()) {
                const auto na = Eigen::Index(on.size());
                Eigen::MatrixXd sa(na, na);
                Eigen::VectorXd ba(na);
                for (Eigen::Index q = 0; q < na; ++q) {
                    ba(q) = cneed_[on[std::size_t(q)]];
                    for (Eigen::Index j = 0; j < na; ++j)
                        sa(q, j) = full(Eigen::Index(on[std::size_t(q)]), Eigen::Index(on[std::size_t(j)]));
                }
                const Eigen::VectorXd mu = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(sa).solve(ba);
                for (Eigen::Index j = 0; j < na; ++j) cmu_[on[std::size_t(j)]] = mu(j);
            }
            if (!push_only) break;
            std::size_t worst = nc;
            for (std::size_t j : on)
                if (cmu_[j] < 0 && (worst == nc || cmu_[j] < cmu_[worst])) worst = j;
            if (worst < nc) {
                in[worst] = 0;
                continue;
            }
            double wmin = -wtol;
            for (std::size_t j = 0; j < nc; ++j) {
                if (in[j]) continue;
                double w = -cneed_[j];
                for (std::size_t q = 0; q < nc; ++q) w += full(Eigen::Index(j), Eigen::Index(q)) * cmu_[q];
                if (w < wmin) wmin = w, worst = j;
            }
            if (worst == nc) break;
            in[worst] = 1;
        }
        delta_.assign(len, 0.0);
        for (std::size_t j = 0; j < nc; ++j) {
            const double dmu = base ? cmu_[j] - (*base)[j] : cmu_[j];
            if (dmu != 0)
                for (std::size_t e = 0; e < len; ++e) delta_[e] += dmu * resp_[j * len + e];
        }
    }

    /// The sparse solver's friction on particle i: j (3) is the impulse that would stop its
    /// tangential velocity; its friction impulse of the substep becomes cjt + j while that is
    /// within mu times its normal impulse (it sticks), else the cap against its sliding velocity.
    /// v changes by what was added / m. True when that is more than `vtol`.
    bool add_friction(std::size_t i, const double* j, double vtol, double* v) {
        const Plane& pl = (*planes_)[std::size_t(cplane_[i])];
        double jt[3], jj = 0;
        for (int q = 0; q < 3; ++q) {
            jt[q] = cjt_[3 * i + q] + j[q];
            jj += jt[q] * jt[q];
        }
        const double cap = pl.friction * cjn_[i], len = std::sqrt(jj);
        // Sliding: the cap against the particle's sliding velocity (-j / m).
        if (len > cap) {
            const double jl = std::sqrt(j[0] * j[0] + j[1] * j[1] + j[2] * j[2]);
            for (int q = 0; q < 3; ++q) jt[q] = jl > 0 ? cap * j[q] / jl : 0.0;
        }
        double dv2 = 0;
        for (int q = 0; q < 3; ++q) {
            const double dv = (jt[q] - cjt_[3 * i + q]) * soft_.inv_mass[i];
            v[3 * i + q] += dv;
            dv2 += dv * dv;
            cjt_[3 * i + q] = jt[q];
        }
        return dv2 > vtol * vtol;
    }

    /// Friction on the dense solver: the tangential impulses that would stop every contact
    /// particle with friction, solved with the body's response (two tangent rows per contact),
    /// each contact's total then clamped to its Coulomb cap. True when some velocity changed by
    /// more than `vtol`.
    bool friction_dense(double* v, double vtol) {
        cidx_.clear();
        cpl_.clear();
        cneed_.clear();
        cdir_.clear();
        for (std::uint32_t i : ckeep_) {
            const Plane& pl = (*planes_)[std::size_t(cplane_[i])];
            if (!(pl.friction > 0) || !(cjn_[i] > 0)) continue;
            const double* nu = pl.normal.data();
            // Two unit tangents: nu x (the axis least along nu), and nu x that.
            double e[3] = {0, 0, 0};
            const int k = std::fabs(nu[0]) <= std::fabs(nu[1]) && std::fabs(nu[0]) <= std::fabs(nu[2]) ? 0
                          : std::fabs(nu[1]) <= std::fabs(nu[2])                                      ? 1
                                                                                                      : 2;
            e[k] = 1;
            double t1[3] = {nu[1] * e[2] - nu[2] * e[1], nu[2] * e[0] - nu[0] * e[2], nu[0] * e[1] - nu[1] * e[0]};
            const double l1 = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
            for (double& c : t1) c /= l1;
            const double t2[3] = {nu[1] * t1[2] - nu[2] * t1[1], nu[2] * t1[0] - nu[0] * t1[2], nu[0] * t1[1] - nu[1] * t1[0]};
            for (const double* t : {static_cast<const double*>(t1), t2}) {
                const double vt = t[0] * v[3 * i] + t[1] * v[3 * i + 1] + t[2] * v[3 * i + 2];
                cidx_.push_back(i);
                cpl_.push_back(cplane_[i]);
                cneed_.push_back(-vt);
                for (int q = 0; q < 3; ++q) cdir_.push_back(t[q]);
            }
        }
        if (cidx_.empty()) return false;
        double vmax = 0;
        for (double c : cneed_) vmax = std::max(vmax, std::fabs(c));
        if (vmax <= vtol) return false;
        solve_contacts(false);
        // Per contact: the solved impulse where the total stays within the Coulomb cap (it
        // sticks); otherwise it slides, and its total is the cap against its sliding velocity.
        const std::size_t len = 3 * n_;
        std::fill(delta_.begin(), delta_.end(), 0.0);
        bool moved = false;
        std::vector<double>& one = fresp_;
        one.resize(len);
        for (std::size_t r = 0; r < cidx_.size(); r += 2) {
            const std::size_t i = cidx_[r];
            const Plane& pl = (*planes_)[std::size_t(cplane_[i])];
            double jt[3], jj = 0;
            for (int q = 0; q < 3; ++q) {
                jt[q] = cjt_[3 * i + q] + cmu_[r] * cdir_[3 * r + q] + cmu_[r + 1] * cdir_[3 * (r + 1) + q];
                jj += jt[q] * jt[q];
            }
            const double cap = pl.friction * cjn_[i];
            if (std::sqrt(jj) <= cap) {
                for (std::size_t rr = r; rr < r + 2; ++rr)
                    for (std::size_t e2 = 0; e2 < len; ++e2) delta_[e2] += cmu_[rr] * resp_[rr * len + e2];
                for (int q = 0; q < 3; ++q) cjt_[3 * i + q] = jt[q];
                continue;
            }
            // Sliding: the tangential velocity is -cneed_ along the two rows.
            double vt[3];
            for (int q = 0; q < 3; ++q) vt[q] = -(cneed_[r] * cdir_[3 * r + q] + cneed_[r + 1] * cdir_[3 * (r + 1) + q]);
            const double vl = std::sqrt(vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2]);
            if (!(vl > 0)) continue;
            double d[3], dl = 0;
            for (int q = 0; q < 3; ++q) {
                const double target = -cap * vt[q] / vl;
                d[q] = target - cjt_[3 * i + q];
                dl += d[q] * d[q];
                cjt_[3 * i + q] = target;
            }
            dl = std::sqrt(dl);
            if (!(dl > 0)) continue;
            const double u[3] = {d[0] / dl, d[1] / dl, d[2] / dl};
            response(i, u, one.data());
            for (std::size_t e2 = 0; e2 < len; ++e2) delta_[e2] += dl * one[e2];
        }
        for (std::size_t e2 = 0; e2 < 3 * soft_.n_free; ++e2) {
            v[e2] += delta_[e2];
            if (std::fabs(delta_[e2]) > vtol) moved = true;
        }
        return moved;
    }

    /// SHAKE's contacts: the particles below a plane's surface by more than the contact tolerance
    /// are moved out (with the body's response on the dense solver, alone on the sparse one), v by
    /// the same displacement / h, then the distances restored, until none is inside. Records
    /// each particle's normal impulse [N s] in cjn_ and its plane in cplane_. Returns iterations.
    int shake_contacts(double* x, double* v, double h) {
        const double ctol = tol_ * len_scale_, inv_h = 1.0 / h;
        int iters = 0;
        for (int it = 1; it <= max_iter_; ++it) {
            cidx_.clear();
            cpl_.clear();
            cneed_.clear();
            cdir_.clear();
            for (std::size_t i = 0; i < soft_.n_free; ++i) {
                int p = -1;
                const double g = gap_of(x, i, p);
                if (!std::isfinite(g)) fail("SHAKE", it, "the state is not finite");
                if (g < -ctol) {
                    cidx_.push_back(std::uint32_t(i));
                    cpl_.push_back(p);
                    cneed_.push_back(-g);
                    for (int q = 0; q < 3; ++q) cdir_.push_back((*planes_)[std::size_t(p)].normal[q]);
                }
            }
            if (cidx_.empty()) return iters;
            ++iters;
            if (dense_) {
                solve_contacts();
                for (std::size_t e = 0; e < 3 * soft_.n_free; ++e) {
                    x[e] += delta_[e];
                    v[e] += delta_[e] * inv_h;
                }
                for (std::size_t j = 0; j < cidx_.size(); ++j) {
                    if (cmu_[j] == 0) continue;
                    cjn_[cidx_[j]] += cmu_[j] * std::fabs(inv_h);
                    cplane_[cidx_[j]] = cpl_[j];
                }
                iters += shake_newton(x, v, h);
            } else {
                for (std::size_t j = 0; j < cidx_.size(); ++j) {
                    const std::size_t i = cidx_[j];
                    const Vec3& nu = (*planes_)[std::size_t(cpl_[j])].normal;
                    for (int q = 0; q < 3; ++q) {
                        x[3 * i + q] += cneed_[j] * nu[q];
                        v[3 * i + q] += cneed_[j] * inv_h * nu[q];
                    }
                    cjn_[i] += soft_.mass[i] * cneed_[j] * std::fabs(inv_h);
                    cplane_[i] = cpl_[j];
                }
                if (!cons_.empty()) iters += shake(x, v, h);
            }
        }
        fail("SHAKE", max_iter_, "the plane contacts did not converge");
    }

    /// RATTLE's contacts: on the particles pushed in this substep or within the contact tolerance
    /// of a surface, the approaching normal velocity is removed (pushing only) and Coulomb friction
    /// takes at most mu times the normal impulse of the substep from the tangential velocity, then
    /// the distance projection shares it with the body; repeated until nothing changes by more than
    /// the velocity tolerance. Returns iterations.
    int rattle_contacts(const double* x, double* v) {
        const double ctol = tol_ * len_scale_;
        ckeep_.clear();
        for (std::size_t i = 0; i < soft_.n_free; ++i) {
            int p = -1;
            const double g = gap_of(x, i, p);
            if (cplane_[i] < 0 && g <= ctol) cplane_[i] = p;
            if (cplane_[i] >= 0) ckeep_.push_back(std::uint32_t(i));
        }
        if (ckeep_.empty()) return 0;
        for (std::uint32_t i : ckeep_) cjv_[i] = 0;
        const double vtol = tol_ * max_speed(v);
        int iters = 0;
        for (int it = 1; it <= max_iter_; ++it) {
            cidx_.clear();
            cpl_.clear();
            cneed_.clear();
            cdir_.clear();
            cbase_.clear();
            bool moved = false;
            for (std::uint32_t i : ckeep_) {
                const Vec3& nu = (*planes_)[std::size_t(cplane_[i])].normal;
                const double vn = nu[0] * v[3 * i] + nu[1] * v[3 * i + 1] + nu[2] * v[3 * i + 2];
                if (!std::isfinite(vn)) fail("RATTLE", it, "the state is not finite");
                // The dense solver takes every contact (a contact may give back its impulse of
                // this projection); the sparse one only the approaching ones.
                if (dense_ || vn < -vtol) {
                    cidx_.push_back(i);
                    cpl_.push_back(cplane_[i]);
                    cneed_.push_back(-vn);
                    cbase_.push_back(cjv_[i]);
                    for (int q = 0; q < 3; ++q) cdir_.push_back(nu[q]);
                    if (vn < -vtol || (vn > vtol && cjv_[i] > 0)) moved = true;
                }
            }
            if (moved) {
                if (dense_) {
                    solve_contacts(true, &cbase_);
                    for (std::size_t e = 0; e < 3 * soft_.n_free; ++e) v[e] += delta_[e];
                    for (std::size_t j = 0; j < cidx_.size(); ++j) {
                        cjn_[cidx_[j]] += cmu_[j] - cjv_[cidx_[j]];
                        cjv_[cidx_[j]] = cmu_[j];
                    }
                } else {
                    for (std::size_t j = 0; j < cidx_.size(); ++j) {
                        const std::size_t i = cidx_[j];
                        const Vec3& nu = (*planes_)[std::size_t(cpl_[j])].normal;
                        for (int q = 0; q < 3; ++q) v[3 * i + q] += cneed_[j] * nu[q];
                        cjn_[i] += soft_.mass[i] * cneed_[j];
                    }
                }
            }
            // A contact that gave back normal impulse keeps no more friction than its new cap.
            if (dense_) {
                for (std::uint32_t i : ckeep_) {
                    const Plane& pl = (*planes_)[std::size_t(cplane_[i])];
                    double* jt = &cjt_[3 * i];
                    const double len = std::sqrt(jt[0] * jt[0] + jt[1] * jt[1] + jt[2] * jt[2]);
                    const double cap = pl.friction * cjn_[i];
                    if (!(len > cap)) continue;
                    const double u[3] = {jt[0] / len, jt[1] / len, jt[2] / len};
                    resp_.resize(3 * n_);
                    response(i, u, resp_.data());
                    for (std::size_t e = 0; e < 3 * soft_.n_free; ++e) v[e] -= (len - cap) * resp_[e];
                    for (int q = 0; q < 3; ++q) jt[q] = u[q] * cap;
                    if ((len - cap) * soft_.inv_mass[i] > vtol) moved = true;
                }
            }
            // Friction for at most kFrictionPasses passes (the sparse solver's sticking contacts
            // converge only geometrically; the impulses stay within their caps whenever it stops).
            if (it > kFrictionPasses) {
                // no more friction: the normal velocities finish converging
            } else if (dense_) {
                if (friction_dense(v, vtol)) moved = true;
            } else {
                for (std::uint32_t i : ckeep_) {
                    const Plane& pl = (*planes_)[std::size_t(cplane_[i])];
                    if (!(pl.friction > 0)) continue;
                    double* vi = &v[3 * i];
                    const double vn = pl.normal[0] * vi[0] + pl.normal[1] * vi[1] + pl.normal[2] * vi[2];
                    double dv[3];
                    for (int q = 0; q < 3; ++q) dv[q] = -soft_.mass[i] * (vi[q] - vn * pl.normal[q]);
                    if (add_friction(i, dv, vtol, v)) moved = true;
                }
            }
            if (!moved) return iters;
            ++iters;
            if (!cons_.empty()) iters += dense_ ? rattle_newton(x, v) : rattle(x, v);
        }
        fail("RATTLE", max_iter_, "the plane contacts did not converge");
    }

    /// SHAKE: move x (and v by the same displacement / h) along the start-of-step directions until
    /// every |x_b - x_a|^2 = d^2 to the tolerance. Returns the sweeps taken.
    int shake(double* x, double* v, double h) {
        const double inv_h = 1.0 / h;
        for (int it = 1; it <= max_iter_; ++it) {
            double worst = 0;
            for (const auto& c : cons_) {
                double* xa = &x[3 * std::size_t(c.a)];
                double* xb = &x[3 * std::size_t(c.b)];
                const double* ra = &x0_[3 * std::size_t(c.a)];
                const double* rb = &x0_[3 * std::size_t(c.b)];
                const double r[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
                const double r0[3] = {rb[0] - ra[0], rb[1] - ra[1], rb[2] - ra[2]};
                const double diff = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] - c.d2;
                worst = std::max(worst, std::fabs(diff) / (2 * c.d2));
                const double rr0 = r[0] * r0[0] + r[1] * r0[1] + r[2] * r0[2];
                if (!(std::fabs(rr0) > 1e-6 * c.d2)) fail("SHAKE", it, "a constraint turned by 90 degrees or more in one step");
                // Newton on |r + g (wa + wb) r0|^2 = d^2 linearised: g = -diff / (2 (wa + wb) r . r0).
                const double g = -diff / (2 * (c.wa + c.wb) * rr0);
                for (int k = 0; k < 3; ++k) {
                    const double da = -g * c.wa * r0[k], db = g * c.wb * r0[k];
                    xa[k] += da;
                    xb[k] += db;
                    v[3 * std::size_t(c.a) + k] += da * inv_h;
                    v[3 * std::size_t(c.b) + k] += db * inv_h;
                }
            }
            if (!std::isfinite(worst)) fail("SHAKE", it, "the state is not finite");
            // `worst` is the residual before this sweep's corrections: a sweep that started within
            // the tolerance leaves it within (its corrections are of that size).
            if (worst <= tol_) {
                residual_ = std::max(residual_, worst);
                return it;
            }
        }
        fail("SHAKE", max_iter_, "no convergence");
    }

    /// The largest particle speed |v_i| [m/s]: the scale of the velocity projections' tolerance.
    double max_speed(const double* v) const {
        double vmax2 = 0;
        for (std::size_t i = 0; i < n_; ++i) {
            const double* vi = &v[3 * i];
            vmax2 = std::max(vmax2, vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
        }
        return std::sqrt(vmax2);
    }

    /// RATTLE: remove each constraint's relative velocity along it, (v_b - v_a) . r = 0, by sweeps.
    int rattle(const double* x, double* v) {
        const double vscale = max_speed(v);
        for (int it = 1; it <= max_iter_; ++it) {
            double worst = 0;
            for (const auto& c : cons_) {
                const double* xa = &x[3 * std::size_t(c.a)];
                const double* xb = &x[3 * std::size_t(c.b)];
                double* va = &v[3 * std::size_t(c.a)];
                double* vb = &v[3 * std::size_t(c.b)];
                const double r[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
                const double rr = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                const double rv = r[0] * (vb[0] - va[0]) + r[1] * (vb[1] - va[1]) + r[2] * (vb[2] - va[2]);
                worst = std::max(worst, std::fabs(rv) / std::sqrt(rr));
                const double k = rv / (rr * (c.wa + c.wb));
                for (int q = 0; q < 3; ++q) {
                    va[q] += k * c.wa * r[q];
                    vb[q] -= k * c.wb * r[q];
                }
            }
            if (!std::isfinite(worst)) fail("RATTLE", it, "the state is not finite");
            if (worst <= tol_ * vscale) {
                residual_ = std::max(residual_, vscale > 0 ? worst / vscale : 0.0);
                return it;
            }
        }
        fail("RATTLE", max_iter_, "no convergence");
    }

    /// mat_ = G M^-1 G^T + mu I at positions x (rows: r_c . r_e summed over shared particles with
    /// their signed inverse masses), factorised; dirs_ = the constraint vectors r_c at x.
    void factor(const double* x) {
        const std::size_t na = act_.size();
        for (std::size_t k = 0; k < na; ++k) {
            const double* xa = &x[3 * std::size_t(cons_[act_[k]].a)];
            const double* xb = &x[3 * std::size_t(cons_[act_[k]].b)];
            for (int q = 0; q < 3; ++q) dirs_[3 * k + q] = xb[q] - xa[q];
        }
        mat_.setZero();
        for (std::size_t p = 0; p + 1 < touch_offsets_.size(); ++p) {
            for (std::uint32_t i = touch_offsets_[p]; i < touch_offsets_[p + 1]; ++i) {
                const auto [c, sc] = touch_[i];
                for (std::uint32_t j = touch_offsets_[p]; j < touch_offsets_[p + 1]; ++j) {
                    const auto [e, se] = touch_[j];
                    const double* rc = &dirs_[3 * c];
                    const double* re = &dirs_[3 * e];
                    // s_c s_e w_p from the signed weights s_c w_p and s_e w_p (0 at a pinned particle).
                    const double w = sc == 0 ? 0.0 : (sc > 0 ? se : -se);
                    mat_(c, e) += w * (rc[0] * re[0] + rc[1] * re[1] + rc[2] * re[2]);
                }
            }
        }
        double dmax = 0;
        for (Eigen::Index k = 0; k < mat_.rows(); ++k) dmax = std::max(dmax, mat_(k, k));
        mat_.diagonal().array() += 1e-9 * dmax;
        llt_.compute(mat_);
        if (llt_.info() != Eigen::Success) fail("SHAKE", 0, "the constraint matrix could not be factorised");
        jac_ok_ = false;
        factored_ = true;
    }

    /// SHAKE on the active constraints: x += M^-1 G0^T dl, g_c = (|r_c|^2 - d_c^2) / 2 at x driven
    /// to zero; v follows by the same displacement / h. Quasi-Newton with the regularised
    /// start-of-step matrix (G0 M^-1 G0^T + mu I) first; when that converges slowly (a large
    /// rotation per step), Newton with G(x) M^-1 G0^T: on an independent set by a partial-pivot
    /// LU kept while it converges, on the whole redundant set by the rank-revealing LU
    /// (Eigen::FullPivLU) at every iteration.
    int shake_newton(double* x, double* v, double h) {
        const double inv_h = 1.0 / h;
        double last = std::numeric_limits<double>::infinity(), last_act = last;
        bool exact = false;
        for (int it = 1; it <= max_iter_; ++it) {
            const std::size_t na = act_.size();
            double worst_act = 0;
            for (std::size_t k = 0; k < na; ++k) {
                const auto& c = cons_[act_[k]];
                const double* xa = &x[3 * std::size_t(c.a)];
                const double* xb = &x[3 * std::size_t(c.b)];
                const double r[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
                const double diff = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] - c.d2;
                worst_act = std::max(worst_act, std::fabs(diff) / (2 * c.d2));
                rhs_(Eigen::Index(k)) = -0.5 * diff;
            }
            const double worst = independent_ && worst_act <= tol_ ? position_residual(x) : worst_act;
            if (!std::isfinite(worst)) fail("SHAKE", it, "the state is not finite");
            if (worst <= tol_) {
                residual_ = std::max(residual_, worst);
                return it;
            }
            if (independent_ && worst_act <= tol_ && worst_act > 0.25 * last_act) {
                // The subset holds and no longer improves while a redundant constraint does not
                // hold: the whole set from here on, along this step's start directions.
                solve_all();
                factor(x0_.data());
                last = std::numeric_limits<double>::infinity();
                --it;
                continue;
            }
            last_act = worst_act;
            if (independent_) {
                // Quasi-Newton with the start-of-step Cholesky while it converges at least 4x per
                // iteration; then Newton's Jacobian, by a partial-pivot LU (regular on an
                // independent set), kept while it does and refactorised at the current x otherwise.
                if (!exact && it >= 2 && worst > 0.25 * last) exact = true;
                if (exact) {
                    if (!jac_ok_ || worst > 0.25 * last) {
                        jacobian(x);
                        plu_.compute(jac_);
                        jac_ok_ = true;
                    }
                    sol_ = plu_.solve(rhs_);
                } else {
                    sol_ = llt_.solve(rhs_);
                }
            } else {
                if (!exact && it >= 2 && worst > 0.25 * last) exact = true;
                if (exact) {
                    jacobian(x);
                    sol_ = lu_.compute(jac_).solve(rhs_);
                } else {
                    sol_ = llt_.solve(rhs_);
                }
            }
            last = worst;
            apply(sol_, x, inv_h, v);
        }
        fail("SHAKE", max_iter_, "no convergence");
    }

    /// jac_ = G(x) M^-1 G0^T: rows the constraint vectors r_c at x, columns the directions r0_e the
    /// corrections move along (dirs_).
    void jacobian(const double* x) {
        const std::size_t na = act_.size();
        if (jac_.rows() != Eigen::Index(na)) jac_.setZero(Eigen::Index(na), Eigen::Index(na));
        jac_.setZero();
        for (std::size_t p = 0; p + 1 < touch_offsets_.size(); ++p) {
            for (std::uint32_t i = touch_offsets_[p]; i < touch_offsets_[p + 1]; ++i) {
                const auto [c, sc] = touch_[i];
                const double* xa = &x[3 * std::size_t(cons_[act_[c]].a)];
                const double* xb = &x[3 * std::size_t(cons_[act_[c]].b)];
                const double rc[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
                for (std::uint32_t j = touch_offsets_[p]; j < touch_offsets_[p + 1]; ++j) {
                    const auto [e, se] = touch_[j];
                    const double* re = &dirs_[3 * e];
                    const double w = sc == 0 ? 0.0 : (sc > 0 ? se : -se);
                    jac_(c, e) += w * (rc[0] * re[0] + rc[1] * re[1] + rc[2] * re[2]);
                }
            }
        }
    }

    /// RATTLE by Newton (linear): v += M^-1 G^T dm with (G M^-1 G^T + mu I) dm = -G v on the
    /// active constraints; converged when every constraint (active or not) holds.
    int rattle_newton(const double* x, double* v) {
        const double vscale = max_speed(v);
        double last_act = std::numeric_limits<double>::infinity();
        for (int it = 1; it <= max_iter_; ++it) {
            const std::size_t na = act_.size();
            double worst_act = 0;
            for (std::size_t k = 0; k < na; ++k) {
                const auto& c = cons_[act_[k]];
                const double* va = &v[3 * std::size_t(c.a)];
                const double* vb = &v[3 * std::size_t(c.b)];
                const double* r = &dirs_[3 * k];
                const double rv = r[0] * (vb[0] - va[0]) + r[1] * (vb[1] - va[1]) + r[2] * (vb[2] - va[2]);
                worst_act = std::max(worst_act, std::fabs(rv) / std::sqrt(c.d2));
                rhs_(Eigen::Index(k)) = -rv;
            }
            double worst = worst_act;
            if (independent_ && worst_act <= tol_ * vscale) {
                for (const auto& c : cons_) {
                    const double* xa = &x[3 * std::size_t(c.a)];
                    const double* xb = &x[3 * std::size_t(c.b)];
                    const double* va = &v[3 * std::size_t(c.a)];
                    const double* vb = &v[3 * std::size_t(c.b)];
                    double rv = 0;
                    for (int q = 0; q < 3; ++q) rv += (xb[q] - xa[q]) * (vb[q] - va[q]);
                    worst = std::max(worst, std::fabs(rv) / std::sqrt(c.d2));
                }
            }
            if (!std::isfinite(worst)) fail("RATTLE", it, "the state is not finite");
            if (worst <= tol_ * vscale) {
                residual_ = std::max(residual_, vscale > 0 ? worst / vscale : 0.0);
                return it;
            }
            if (independent_ && worst_act <= tol_ * vscale && worst_act > 0.25 * last_act) {
                solve_all();
                factor(x);
                --it;
                continue;
            }
            last_act = worst_act;
            sol_ = llt_.solve(rhs_);
            apply(sol_, v, 0.0, nullptr);
        }
        fail("RATTLE", max_iter_, "no convergence");
    }

    /// y_p += sum_c l_c s_{c,p} w_p r_c over the constraints c touching p (r_c = dirs_); when `v` is
    /// given it gets the same change times `scale`.
    void apply(const Eigen::VectorXd& l, double* y, double scale, double* v) const {
        for (std::size_t p = 0; p + 1 < touch_offsets_.size(); ++p) {
            double d[3] = {0, 0, 0};
            for (std::uint32_t i = touch_offsets_[p]; i < touch_offsets_[p + 1]; ++i) {
                const auto [c, sw] = touch_[i];
                const double f = l(Eigen::Index(c)) * sw;
                for (int q = 0; q < 3; ++q) d[q] += f * dirs_[3 * c + q];
            }
            for (int q = 0; q < 3; ++q) {
                y[3 * p + q] += d[q];
                if (v) v[3 * p + q] += scale * d[q];
            }
        }
    }

    [[noreturn]] void fail(const char* stage, int it, const char* why) const {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "%s: %s projection stopped after %d sweeps over %zu constraints (%s; tol %.3g); "
                      "take a smaller dt, raise max_iterations, or make fewer springs rigid",
                      std::string(name()).c_str(), stage, it, cons_.size(), why, tol_);
        throw std::runtime_error(buf);
    }

    bool fourth_;
    bool plane_constraints_ = true;  // option planes: "constraint" (true) or "penalty"
    double tol_ = 1e-12;
    int max_iter_ = 1000;
    bool rest_lengths_ = false;
    bool reduce_ = true;  // the dense solver on an independent subset (option reduce = 0: the whole set)

    const Model* model_ = nullptr;
    std::size_t n_ = 0, n_springs_ = 0;
    Model soft_;                    // the model with the constraint springs removed
    std::vector<Constraint> cons_;
    std::vector<std::uint32_t> all_, act_;  // every constraint; the ones the dense solver works on
    bool independent_ = false;              // act_ is an independent subset of all_
    static constexpr std::size_t kDenseMax = 512;  // the dense normal equations up to this many constraints
    static constexpr int kFrictionPasses = 400;    // friction passes per velocity projection, at most
    bool dense_ = false, factored_ = false;
    std::vector<std::uint32_t> touch_offsets_;                // per particle, into touch_ (n + 1)
    std::vector<std::pair<std::uint32_t, double>> touch_;     // (constraint, signed inverse mass)
    std::vector<double> dirs_;                                // r_c of the factorised matrix (3 per constraint)
    Eigen::MatrixXd mat_;
    Eigen::LLT<Eigen::MatrixXd> llt_;
    Eigen::MatrixXd jac_;
    Eigen::FullPivLU<Eigen::MatrixXd> lu_;
    Eigen::PartialPivLU<Eigen::MatrixXd> plu_;  // SHAKE's Jacobian on an independent set
    bool jac_ok_ = false;                        // plu_ is this substep's
    Eigen::VectorXd rhs_, sol_;
    std::vector<double> x0_;        // positions at the start of the substep
    bool v_dependent_ = false;
    bool cache_ok_ = false;
    double power_ = 0, cached_h_ = 0, residual_ = 0;
    // Planes as constraints: the model's planes this step (null: none, or penalty planes).
    const std::vector<Plane>* planes_ = nullptr;
    double len_scale_ = 1;                 // the largest constraint length [m]: the contact tolerance's scale
    std::vector<double> surface_;          // per plane: its contact surface d = c [m] (contact_surfaces())
    std::vector<double> cjn_, cjt_;        // per particle: normal impulse [N s], friction impulse (3) of the substep
    std::vector<int> cplane_;              // per particle: the plane it touches in this substep, or -1
    std::vector<std::uint32_t> cidx_, ckeep_;  // the contacts being solved; the particles in contact
    std::vector<int> cpl_;                 // plane of each of cidx_
    std::vector<double> cdir_;             // the direction of each of cidx_'s rows (3 each)
    std::vector<double> cjv_, cbase_;      // per particle: normal impulse of the velocity projection [N s]; per row
    std::vector<double> cneed_, cmu_;      // what each contact needs (penetration or approach speed); its multiplier
    std::vector<double> resp_, delta_;     // the body's response per contact (3n each); their sum
    State trial_;                          // rattle4: the state before a step that may meet a contact
    bool contact_seen_ = false;            // a substep of this step had a plane contact
    std::vector<double> fresp_;            // one sliding contact's response (3n)
};

}  // namespace

std::unique_ptr<Integrator> make_rattle(const IntegratorSpec& spec) { return std::make_unique<Rattle>(spec, false); }
std::unique_ptr<Integrator> make_rattle4(const IntegratorSpec& spec) { return std::make_unique<Rattle>(spec, true); }

}  // namespace hooke
