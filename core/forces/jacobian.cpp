// Analytic force Jacobians and the linear solver of the implicit integrators (forces/jacobian.hpp).
#include "forces/jacobian.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "hooke/vec3.hpp"

namespace hooke {

namespace {
// b += s * a for 3x3 row-major blocks.
inline void axpy9(double s, const double* a, double* b) {
    for (int e = 0; e < 9; ++e) b[e] += s * a[e];
}
// Symmetric part of a 3x3 block, entry (r, c).
inline double sym(const double* a, int r, int c) { return 0.5 * (a[3 * r + c] + a[3 * c + r]); }
}  // namespace

ForceJacobian::ForceJacobian(const Model& m)
    : n_free_(m.n_free), sa_(m.spring_a), sb_(m.spring_b), mass_(m.mass.begin(), m.mass.begin() + long(m.n_free)),
      g_(9 * m.n_springs(), 0.0), d_(9 * m.n_springs(), 0.0), kd_(9 * m.n_free, 0.0), cd_(9 * m.n_free, 0.0) {}

bool ForceJacobian::matches(const Model& m) const {
    return m.n_free == n_free_ && m.spring_a == sa_ && m.spring_b == sb_ &&
           std::equal(mass_.begin(), mass_.end(), m.mass.begin());
}

void ForceJacobian::assemble(const Model& m, const double* x, const double* v, double h) {
    std::fill(kd_.begin(), kd_.end(), 0.0);
    std::fill(cd_.begin(), cd_.end(), 0.0);
    const std::size_t ns = m.n_springs();
    for (std::size_t s = 0; s < ns; ++s) {
        const std::size_t a = sa_[s], b = sb_[s];
        const double* xi = x + 3 * a;
        const double* xj = x + 3 * b;
        double u[3];
        sub(u, xj, xi);
        const double len = norm(u);
        const double n[3] = {u[0] / len, u[1] / len, u[2] / len};
        const double k = m.spring_k[s], c = m.spring_c[s];
        const double ratio = 1.0 - m.spring_rest[s] / len;  // 1 - L0/L
        double* G = &g_[9 * s];
        double* D = &d_[9 * s];
        // G = k [n n^T + (1 - L0/L) P], P = I - n n^T
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q) {
                const double nn = n[r] * n[q];
                const double P = (r == q ? 1.0 : 0.0) - nn;
                G[3 * r + q] = k * (nn + ratio * P);
                D[3 * r + q] = c * nn;  // D = c n n^T
            }
        if (c > 0) {
            const double* vi = v + 3 * a;
            const double* vj = v + 3 * b;
            const double w[3] = {vj[0] - vi[0], vj[1] - vi[1], vj[2] - vi[2]};
            const double wn = w[0] * n[0] + w[1] * n[1] + w[2] * n[2];
            const double wp[3] = {w[0] - wn * n[0], w[1] - wn * n[1], w[2] - wn * n[2]};  // P w
            // + (c/L) [n (P w)^T + (w.n) P]
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q) {
                    const double P = (r == q ? 1.0 : 0.0) - n[r] * n[q];
                    G[3 * r + q] += c / len * (n[r] * wp[q] + wn * P);
                }
        }
        if (a < n_free_) {
            axpy9(-1.0, G, &kd_[9 * a]);
            axpy9(-1.0, D, &cd_[9 * a]);
        }
        if (b < n_free_) {
            axpy9(-1.0, G, &kd_[9 * b]);
            axpy9(-1.0, D, &cd_[9 * b]);
        }
    }
    if (m.terms.drag && m.drag.particle >= 0 && std::size_t(m.drag.particle) < n_free_) {
        // the drag spring: K_pp -= k I, C_pp -= c I
        double* K = &kd_[9 * std::size_t(m.drag.particle)];
        double* C = &cd_[9 * std::size_t(m.drag.particle)];
        for (int r = 0; r < 3; ++r) {
            K[4 * r] -= m.drag.k;
            C[4 * r] -= m.drag.c;
        }
    }
    if (!m.terms.planes) return;
    for (const Plane& pl : m.planes) {
        const double* nu = pl.normal.data();
        const double d_min = pl.reach * 1e-3;  // the force's clamp (forces.cpp)
        for (std::size_t p = 0; p < n_free_; ++p) {
            const double* xp = x + 3 * p;
            const double* vp = v + 3 * p;
            double r_p[3];
            sub(r_p, xp, pl.point.data());
            const double d = dot(r_p, nu);
            if (d >= pl.reach) continue;
            double* K = &kd_[9 * p];
            double* C = &cd_[9 * p];
            const double dc = std::max(d, d_min);
            const double fn = pl.strength * (1.0 / (dc * dc) - 1.0 / (pl.reach * pl.reach));
            const double dfn = d > d_min ? -2.0 * pl.strength / (d * d * d) : 0.0;  // dF_n/dd
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q) {
                    K[3 * r + q] += dfn * nu[r] * nu[q];
                    C[3 * r + q] -= pl.damping * nu[r] * nu[q];
                }
            if (pl.friction <= 0) continue;
            const double vn = dot(vp, nu);
            double vt3[3];  // v - (v.nu) nu
            mul_add(vt3, vp, -vn, nu);
            const double vt = norm(vt3);
            if (!(vt > 0)) continue;
            const double t[3] = {vt3[0] / vt, vt3[1] / vt, vt3[2] / vt};
            const double coulomb = pl.friction * std::fabs(fn), cap = m.mass[p] * vt / (2.0 * h);
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q) {
                    const double Pn = (r == q ? 1.0 : 0.0) - nu[r] * nu[q];
                    if (coulomb < cap) {
                        C[3 * r + q] -= coulomb / vt * (Pn - t[r] * t[q]);
                        K[3 * r + q] -= pl.friction * (fn >= 0 ? 1.0 : -1.0) * dfn * t[r] * nu[q];
                    } else {
                        C[3 * r + q] -= m.mass[p] / (2.0 * h) * Pn;  // F = -m v_t / (2h)
                    }
                }
        }
    }
}

void ForceJacobian::apply(double a_m, double a_c, double a_k, const double* p, double* y) const {
    for (std::size_t i = 0; i < n_free_; ++i) {
        const double* K = &kd_[9 * i];
        const double* C = &cd_[9 * i];
        const double* pi = p + 3 * i;
        for (int r = 0; r < 3; ++r) {
            double acc = a_m * mass_[i] * pi[r];
            for (int q = 0; q < 3; ++q) acc += (a_c * sym(C, r, q) + a_k * sym(K, r, q)) * pi[q];
            y[3 * i + r] = acc;
        }
    }
    const std::size_t ns = sa_.size();
    for (std::size_t s = 0; s < ns; ++s) {
        const std::size_t a = sa_[s], b = sb_[s];
        if (a >= n_free_ || b >= n_free_) continue;  // a pinned end couples nothing
        const double* G = &g_[9 * s];
        const double* D = &d_[9 * s];
        for (int r = 0; r < 3; ++r) {
            double ya = 0, yb = 0;
            for (int q = 0; q < 3; ++q) {
                const double e = a_c * D[3 * r + q] + a_k * sym(G, r, q);
                ya += e * p[3 * b + q];
                yb += e * p[3 * a + q];
            }
            y[3 * a + r] += ya;
            y[3 * b + r] += yb;
        }
    }
}

void ForceJacobian::diagonal(double a_m, double a_c, double a_k, double* d) const {
    for (std::size_t i = 0; i < n_free_; ++i)
        for (int r = 0; r < 3; ++r)
            d[3 * i + r] = a_m * mass_[i] + a_c * cd_[9 * i + 4 * r] + a_k * kd_[9 * i + 4 * r];
}

void ForceJacobian::fill_sparse(double a_m, double a_c, double a_k, Eigen::SparseMatrix<double>& A) {
    const long N = long(3 * n_free_);
    const std::size_t ns = sa_.size();
    if (pattern_nnz_ < 0 || A.rows() != N || A.nonZeros() != pattern_nnz_) {
        std::vector<Eigen::Triplet<double>> trip;
        auto block = [&](std::size_t bi, std::size_t bj) {
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q) trip.emplace_back(int(3 * bi + r), int(3 * bj + q), 0.0);
        };
        for (std::size_t i = 0; i < n_free_; ++i) block(i, i);
        for (std::size_t s = 0; s < ns; ++s)
            if (sa_[s] < n_free_ && sb_[s] < n_free_) {
                block(sa_[s], sb_[s]);
                block(sb_[s], sa_[s]);
            }
        A.resize(N, N);
        A.setFromTriplets(trip.begin(), trip.end());
        A.makeCompressed();
        pattern_nnz_ = A.nonZeros();
        auto pos = [&](std::size_t row, std::size_t col) -> long {
            const int* inner = A.innerIndexPtr();
            const int* outer = A.outerIndexPtr();
            const int* lo = inner + outer[col];
            const int* hi = inner + outer[col + 1];
            const int* it = std::lower_bound(lo, hi, int(row));
            return long(it - inner);
        };
        idx_diag_.assign(9 * n_free_, -1);
        idx_off_.assign(18 * ns, -1);
        for (std::size_t i = 0; i < n_free_; ++i)
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q) idx_diag_[9 * i + 3 * r + q] = pos(3 * i + r, 3 * i + q);
        for (std::size_t s = 0; s < ns; ++s) {
            if (sa_[s] >= n_free_ || sb_[s] >= n_free_) continue;
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q) {
                    idx_off_[18 * s + 3 * r + q] = pos(3 * sa_[s] + r, 3 * sb_[s] + q);
                    idx_off_[18 * s + 9 + 3 * r + q] = pos(3 * sb_[s] + r, 3 * sa_[s] + q);
                }
        }
    }
    double* val = A.valuePtr();
    std::fill(val, val + pattern_nnz_, 0.0);
    for (std::size_t i = 0; i < n_free_; ++i)
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q)
                val[idx_diag_[9 * i + 3 * r + q]] += (r == q ? a_m * mass_[i] : 0.0) +
                                                     a_c * sym(&cd_[9 * i], r, q) + a_k * sym(&kd_[9 * i], r, q);
    for (std::size_t s = 0; s < ns; ++s) {
        if (idx_off_[18 * s] < 0) continue;
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q) {
                const double e = a_c * d_[9 * s + 3 * r + q] + a_k * sym(&g_[9 * s], r, q);
                val[idx_off_[18 * s + 3 * r + q]] += e;
                val[idx_off_[18 * s + 9 + 3 * q + r]] += e;  // the (b, a) block is the transpose
            }
    }
}

void ForceJacobian::dense(std::vector<double>& k, std::vector<double>& c) const {
    const std::size_t N = 3 * n_free_;
    k.assign(N * N, 0.0);
    c.assign(N * N, 0.0);
    auto add = [&](std::vector<double>& m, std::size_t bi, std::size_t bj, double s, const double* blk) {
        for (int r = 0; r < 3; ++r)
            for (int q = 0; q < 3; ++q) m[(3 * bi + r) * N + 3 * bj + q] += s * blk[3 * r + q];
    };
    for (std::size_t i = 0; i < n_free_; ++i) {
        add(k, i, i, 1, &kd_[9 * i]);
        add(c, i, i, 1, &cd_[9 * i]);
    }
    for (std::size_t s = 0; s < sa_.size(); ++s) {
        if (sa_[s] >= n_free_ || sb_[s] >= n_free_) continue;
        add(k, sa_[s], sb_[s], 1, &g_[9 * s]);
        add(k, sb_[s], sa_[s], 1, &g_[9 * s]);
        add(c, sa_[s], sb_[s], 1, &d_[9 * s]);
        add(c, sb_[s], sa_[s], 1, &d_[9 * s]);
    }
}

int JacobianSolver::solve(ForceJacobian& jac, double a_m, double a_c, double a_k, const double* b, double* z) {
    const std::size_t N = jac.dofs();
    if (N == 0) return 0;
    direct_ = opt_.kind == Kind::ldlt || (opt_.kind == Kind::automatic && N <= opt_.direct_max_dofs);
    if (direct_) {
        jac.fill_sparse(a_m, a_c, a_k, a_);
        if (!analysed_ || a_.rows() != long(N)) {
            ldlt_.analyzePattern(a_);
            analysed_ = true;
        }
        ldlt_.factorize(a_);
        if (ldlt_.info() != Eigen::Success)
            throw std::runtime_error("implicit solver: the system matrix M - h C - h^2 K is singular");
        Eigen::Map<const Eigen::VectorXd> bb(b, long(N));
        Eigen::Map<Eigen::VectorXd> zz(z, long(N));
        zz = ldlt_.solve(bb);
        return 1;
    }
    // Jacobi-preconditioned conjugate gradients (Hestenes-Stiefel), plain loops in a fixed order.
    r_.resize(N);
    p_.resize(N);
    q_.resize(N);
    zs_.resize(N);
    diag_.resize(N);
    jac.diagonal(a_m, a_c, a_k, diag_.data());
    double bnorm2 = 0;
    for (std::size_t i = 0; i < N; ++i) bnorm2 += b[i] * b[i];
    if (bnorm2 == 0) {
        std::fill(z, z + N, 0.0);
        return 0;
    }
    // Start from z = 0 (the caller's z is the unknown): r = b.
    std::fill(z, z + N, 0.0);
    double rz = 0;
    for (std::size_t i = 0; i < N; ++i) {
        r_[i] = b[i];
        zs_[i] = r_[i] / diag_[i];
        p_[i] = zs_[i];
        rz += r_[i] * zs_[i];
    }
    const double tol2 = opt_.cg_tol * opt_.cg_tol * bnorm2;
    for (int it = 1; it <= opt_.cg_max_iter; ++it) {
        jac.apply(a_m, a_c, a_k, p_.data(), q_.data());
        double pq = 0;
        for (std::size_t i = 0; i < N; ++i) pq += p_[i] * q_[i];
        if (!(pq > 0))
            throw std::runtime_error("implicit solver: conjugate gradients met a non-positive curvature "
                                     "(M - h C - h^2 K is not positive definite at this step)");
        const double alpha = rz / pq;
        double rr = 0, rz_new = 0;
        for (std::size_t i = 0; i < N; ++i) {
            z[i] += alpha * p_[i];
            r_[i] -= alpha * q_[i];
            rr += r_[i] * r_[i];
            zs_[i] = r_[i] / diag_[i];
            rz_new += r_[i] * zs_[i];
        }
        if (rr <= tol2) return it;
        const double beta = rz_new / rz;
        rz = rz_new;
        for (std::size_t i = 0; i < N; ++i) p_[i] = zs_[i] + beta * p_[i];
    }
    throw std::runtime_error("implicit solver: conjugate gradients did not converge in " +
                             std::to_string(opt_.cg_max_iter) + " iterations");
}

}  // namespace hooke
