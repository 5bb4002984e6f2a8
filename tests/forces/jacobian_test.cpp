// Analytic force Jacobians (forces/jacobian.hpp) against central finite differences of eval_force.
#include <algorithm>
#include <cmath>
#include <doctest/doctest.h>

#include "support/accuracy.hpp"
#include "forces/forces.hpp"
#include "forces/jacobian.hpp"

using namespace hooke;

namespace {
// max |J - J_fd| / max |J| over K = df/dx and C = df/dv (free entries only).
std::pair<double, double> fd_error(const Model& m, const State& s, double h) {
    ForceJacobian jac(m);
    jac.assemble(m, s.x.data(), s.v.data(), h);
    std::vector<double> K, C;
    jac.dense(K, C);
    const std::size_t N = 3 * m.n_free, n3 = 3 * m.n;
    std::vector<double> fp(n3), fm(n3);
    double errk = 0, errc = 0, maxk = 0, maxc = 0;
    for (int which = 0; which < 2; ++which) {
        for (std::size_t col = 0; col < N; ++col) {
            std::vector<double> x = s.x, v = s.v;
            std::vector<double>& z = which == 0 ? x : v;
            const double eps = 1e-6 * std::max(1.0, std::fabs(z[col]));
            const double z0 = z[col];
            z[col] = z0 + eps;
            eval_force(m, x.data(), v.data(), h, fp.data());
            z[col] = z0 - eps;
            eval_force(m, x.data(), v.data(), h, fm.data());
            for (std::size_t row = 0; row < N; ++row) {
                const double fd = (fp[row] - fm[row]) / (2 * eps);
                const double an = (which == 0 ? K : C)[row * N + col];
                (which == 0 ? errk : errc) = std::max(which == 0 ? errk : errc, std::fabs(fd - an));
                (which == 0 ? maxk : maxc) = std::max(which == 0 ? maxk : maxc, std::fabs(an));
            }
        }
    }
    return {maxk > 0 ? errk / maxk : errk, maxc > 0 ? errc / maxc : errc};
}

SceneSpec plane_scene(double friction, double vt) {
    SceneSpec spec;
    spec.particles = {ParticleSpec{"a", {0, 0, 0.02}, {vt, 0.3 * vt, -0.4}, 0.5, false},
                      ParticleSpec{"b", {0.3, 0.1, 0.2}, {0.1, -0.2, 0.3}, 0.7, false}};
    spec.springs = {SpringSpec{0, 1, 2e3, 3.0, 0.3, {}}};
    PlaneSpec pl;
    pl.point = {0, 0, 0};
    pl.normal = {0, 0.2, 1};
    pl.reach = 0.05;
    pl.strength = 1e-3;
    pl.friction = friction;
    pl.damping = 2.0;
    spec.planes = {pl};
    return spec;
}
}  // namespace

TEST_CASE("spring Jacobians (stiffness and damping) match central differences") {
    SUBCASE("damped cube, stretched and moving") {
        auto c = hooke::test::compiled(make_cube({}));
        for (std::size_t i = 0; i < 3 * c.model.n_free; ++i) {
            c.state.x[i] += 0.01 * std::sin(1.7 * double(i) + 0.3);
            c.state.v[i] = 0.5 * std::cos(2.3 * double(i));
        }
        const auto [ek, ec] = fd_error(c.model, c.state, 1e-3);
        CHECK(ek < 1e-6);
        CHECK(ec < 1e-6);
    }
    SUBCASE("undamped top, spinning (rest lengths differ from current lengths)") {
        TopParams p;
        p.k = 1e4;
        auto c = hooke::test::compiled(make_top(p));
        for (std::size_t i = 0; i < 3 * c.model.n_free; ++i) c.state.x[i] *= 1.0 + 0.02 * std::sin(double(i));
        const auto [ek, ec] = fd_error(c.model, c.state, 1e-3);
        CHECK(ek < 1e-6);
        CHECK(ec == 0);  // no dampers, no planes: C = 0 exactly
    }
}

TEST_CASE("plane Jacobians (repulsion, normal damping, friction) match central differences") {
    SUBCASE("Coulomb friction below the cap") {
        auto c = hooke::test::compiled(plane_scene(0.5, 2.0));
        const auto [ek, ec] = fd_error(c.model, c.state, 1e-3);
        CHECK(ek < 1e-6);
        CHECK(ec < 1e-6);
    }
    SUBCASE("friction at its cap m |v_t| / (2h)") {
        auto c = hooke::test::compiled(plane_scene(0.5, 1e-4));
        const auto [ek, ec] = fd_error(c.model, c.state, 1e-3);
        CHECK(ek < 1e-6);
        CHECK(ec < 1e-6);
    }
}

TEST_CASE("matrix-free apply, the assembled sparse matrix and the solvers agree") {
    auto c = hooke::test::compiled(make_cube({}));
    for (std::size_t i = 0; i < 3 * c.model.n_free; ++i) c.state.v[i] = 0.3 * std::cos(double(i));
    ForceJacobian jac(c.model);
    jac.assemble(c.model, c.state.x.data(), c.state.v.data(), 1e-3);
    const std::size_t N = jac.dofs();
    const double h = 1e-3;
    std::vector<double> p(N), y(N);
    for (std::size_t i = 0; i < N; ++i) p[i] = std::sin(0.7 * double(i) + 1);
    jac.apply(1, -h, -h * h, p.data(), y.data());
    Eigen::SparseMatrix<double> A;
    jac.fill_sparse(1, -h, -h * h, A);
    Eigen::Map<Eigen::VectorXd> pv(p.data(), long(N));
    const Eigen::VectorXd ya = A * pv;
    for (std::size_t i = 0; i < N; ++i) CHECK(ya[long(i)] == doctest::Approx(y[i]).epsilon(1e-13));
    // Both solvers return the same z with A z = y.
    std::vector<double> z1(N), z2(N);
    JacobianSolver::Options o;
    o.kind = JacobianSolver::Kind::ldlt;
    JacobianSolver direct(o);
    CHECK(direct.solve(jac, 1, -h, -h * h, y.data(), z1.data()) == 1);
    o.kind = JacobianSolver::Kind::cg;
    JacobianSolver cg(o);
    const int iters = cg.solve(jac, 1, -h, -h * h, y.data(), z2.data());
    CHECK(iters > 1);
    for (std::size_t i = 0; i < N; ++i) {
        CHECK(z1[i] == doctest::Approx(p[i]).epsilon(1e-9));
        CHECK(z2[i] == doctest::Approx(p[i]).epsilon(1e-8));
    }
}
