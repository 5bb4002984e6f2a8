#pragma once
/// Analytic Jacobians of f(x, v) over the free particles: K = df/dx, C = df/dv (3 n_free square),
/// for the implicit integrators (PHYSICS.md section 4) and the finite-difference tests.
/// Stored as 3x3 blocks: one per free particle (diagonal) and one per spring (coupling its ends),
/// so the system matrix A = M - alpha C - beta K can be applied matrix-free (conjugate gradients on
/// large models) or assembled once into a fixed sparse pattern (sparse LDLT on small ones).
///
/// Spring (i, j): u = x_j - x_i, L = |u|, n = u/L, w = v_j - v_i, P = I - n n^T,
///   F_i = [k (L - L0) + c w.n] n = -F_j,
///   G = dF_i/du = k [n n^T + (1 - L0/L) P] + (c/L) [n w^T P + (w.n) P],   D = dF_i/dw = c n n^T,
///   K_ij = K_ji = G, K_ii = K_jj = -G;   C_ij = C_ji = D, C_ii = C_jj = -D.
/// The damping part of G is not symmetric (n w^T P); the linear systems use the symmetric part
/// (G + G^T)/2 (as Baraff & Witkin do), the exact blocks are kept for the tests.
/// Plane (normal nu, d = nu.(x - point) < Delta): repulsion K_s (1/d^2 - 1/Delta^2) nu gives
/// -2 K_s / d^3 nu nu^T (0 below the force's clamp d_min = Delta 1e-3); damping -c_n nu nu^T in C;
/// friction -mu |F_n| t (t = v_t/|v_t|) gives C = -mu |F_n| / |v_t| (P_nu - t t^T) and
/// K = -mu sign(F_n) dF_n/dd t nu^T; when capped at m |v_t| / (2h): C = -m / (2h) P_nu.
#include <vector>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "hooke/model.hpp"

namespace hooke {

class ForceJacobian {
public:
    /// Pattern of `model` (sizes only; values come from assemble()).
    explicit ForceJacobian(const Model& model);
    /// True when this pattern was built for a model with the same particles and springs.
    bool matches(const Model& model) const;

    /// Evaluate every block at (x, v) (3n arrays, model order); h is the step (friction cap).
    void assemble(const Model& model, const double* x, const double* v, double h);

    /// y = a_m M p + a_c C p + a_k K p over the free entries (3 n_free), using the symmetric
    /// parts of the blocks (exact K and C are symmetric without dampers and friction).
    void apply(double a_m, double a_c, double a_k, const double* p, double* y) const;
    /// Diagonal of a_m M + a_c C + a_k K (3 n_free), e.g. the Jacobi preconditioner.
    void diagonal(double a_m, double a_c, double a_k, double* d) const;

    /// Assemble a_m M + a_c C + a_k K (symmetric parts) into `a`, whose pattern is built on the
    /// first call and then reused (values overwritten in place).
    void fill_sparse(double a_m, double a_c, double a_k, Eigen::SparseMatrix<double>& a);

    /// Dense exact K and C (3 n_free square, row-major), for the finite-difference tests.
    void dense(std::vector<double>& k, std::vector<double>& c) const;

    std::size_t dofs() const { return 3 * n_free_; }

private:
    std::size_t n_free_ = 0;
    std::vector<std::uint32_t> sa_, sb_;   // spring ends (copied to detect a changed model)
    std::vector<double> mass_;             // (n_free) [kg]
    std::vector<double> g_, d_;            // per spring: G and D (9 each, row-major)
    std::vector<double> kd_, cd_;          // per free particle: diagonal blocks of K and C (9 each)
    // Sparse pattern: for each diagonal block and each spring's two off-diagonal blocks, the
    // positions of its 9 entries in the matrix's value array (-1: spring end pinned).
    std::vector<long> idx_diag_, idx_off_;
    long pattern_nnz_ = -1;
};

/// Solves (a_m M + a_c C + a_k K) z = b for the implicit integrators: sparse LDLT (Eigen, natural
/// ordering, analysed once) up to `direct_max_dofs` unknowns, else Jacobi-preconditioned
/// conjugate gradients matrix-free on the blocks (buffers reused: no allocation per solve).
class JacobianSolver {
public:
    enum class Kind { automatic, ldlt, cg };
    struct Options {
        Kind kind = Kind::automatic;
        std::size_t direct_max_dofs = 1000;  ///< automatic: LDLT up to this many unknowns (natural ordering fills in beyond)
        double cg_tol = 1e-12;               ///< relative residual |r| / |b|
        int cg_max_iter = 2000;              ///< per solve
    };
    JacobianSolver() = default;
    explicit JacobianSolver(Options o) : opt_(o) {}
    Options& options() { return opt_; }

    /// z = A^-1 b, A = a_m M + a_c C + a_k K of `jac` (already assembled). Returns the iterations
    /// (1 for a direct solve). Throws std::runtime_error when the matrix is singular or CG fails.
    int solve(ForceJacobian& jac, double a_m, double a_c, double a_k, const double* b, double* z);
    bool last_was_direct() const { return direct_; }
    /// Forget the analysed pattern (the Jacobian was rebuilt for another model).
    void reset() { analysed_ = false; }

private:
    Options opt_;
    bool direct_ = false;
    bool analysed_ = false;
    Eigen::SparseMatrix<double> a_;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> ldlt_;
    std::vector<double> r_, p_, q_, zs_, diag_;
};

}  // namespace hooke
