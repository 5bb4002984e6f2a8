// f(t, x, v) of PHYSICS.md section 1. Hot path: plain loops in a fixed order (bit-identical native
// and wasm), no allocation, no transcendental functions, one sqrt and one division per spring.
#include "forces/forces.hpp"

#include <algorithm>
#include <cmath>

namespace hooke {

namespace {

/// Spring-dashpot forces accumulated into f (3n). u = x_j - x_i, L = |u|, n = u / L,
/// F_i = [k (L - L0) + c (v_j - v_i).n] n, F_j = -F_i. Returns the dashpot power sum c (dv.n)^2.
template <bool Damping>
double spring_forces(const Model& m, const double* x, const double* v, double* f) {
    const std::size_t ns = m.n_springs();
    const std::uint32_t* sa = m.spring_a.data();
    const std::uint32_t* sb = m.spring_b.data();
    const double* sk = m.spring_k.data();
    const double* sc = m.spring_c.data();
    const double* sl = m.spring_rest.data();
    double power = 0;
    for (std::size_t s = 0; s < ns; ++s) {
        const std::size_t i = 3 * std::size_t(sa[s]), j = 3 * std::size_t(sb[s]);
        const double ux = x[j] - x[i], uy = x[j + 1] - x[i + 1], uz = x[j + 2] - x[i + 2];
        const double len = std::sqrt(ux * ux + uy * uy + uz * uz);
        const double inv = 1.0 / len;
        double mag = sk[s] * (len - sl[s]);
        if constexpr (Damping) {
            // relative speed along the spring: (v_j - v_i) . n
            const double rv = ((v[j] - v[i]) * ux + (v[j + 1] - v[i + 1]) * uy + (v[j + 2] - v[i + 2]) * uz) * inv;
            mag += sc[s] * rv;
            power += sc[s] * rv * rv;
        }
        const double s_inv = mag * inv;  // F = mag * n = (mag / L) u
        const double fx = s_inv * ux, fy = s_inv * uy, fz = s_inv * uz;
        f[i] += fx;
        f[i + 1] += fy;
        f[i + 2] += fz;
        f[j] -= fx;
        f[j + 1] -= fy;
        f[j + 2] -= fz;
    }
    (void)v;
    (void)sc;
    return power;
}

/// Plane forces on the free particles: repulsion K (1/d^2 - 1/Delta^2), normal damping -c_n (v.nu) nu,
/// friction -mu |F_n| v_t/|v_t| capped at m |v_t| / (2h). Returns damping + friction power.
double plane_forces(const Model& m, const double* x, const double* v, double h, double* f) {
    double power = 0;
    for (const Plane& pl : m.planes) {
        const double nx = pl.normal[0], ny = pl.normal[1], nz = pl.normal[2];
        const double inv_reach2 = 1.0 / (pl.reach * pl.reach);
        // Inside a stage a trial position may dip below the barrier; keep the force finite.
        const double d_min = pl.reach * 1e-3;
        for (std::size_t p = 0; p < m.n_free; ++p) {
            const std::size_t i = 3 * p;
            const double d = (x[i] - pl.point[0]) * nx + (x[i + 1] - pl.point[1]) * ny + (x[i + 2] - pl.point[2]) * nz;
            if (d >= pl.reach) continue;
            const double dc = std::max(d, d_min);
            const double fn = pl.strength * (1.0 / (dc * dc) - inv_reach2);
            double fnorm = fn;
            const double vn = v[i] * nx + v[i + 1] * ny + v[i + 2] * nz;
            if (pl.damping > 0) {
                fnorm -= pl.damping * vn;
                power += pl.damping * vn * vn;
            }
            f[i] += fnorm * nx;
            f[i + 1] += fnorm * ny;
            f[i + 2] += fnorm * nz;
            if (pl.friction > 0) {
                const double tx = v[i] - vn * nx, ty = v[i + 1] - vn * ny, tz = v[i + 2] - vn * nz;
                const double vt = std::sqrt(tx * tx + ty * ty + tz * tz);
                if (vt > 0) {
                    // cap so that one step never reverses the tangential velocity
                    const double mag = std::min(pl.friction * std::fabs(fn), m.mass[p] * vt / (2.0 * h));
                    const double s = mag / vt;
                    f[i] -= s * tx;
                    f[i + 1] -= s * ty;
                    f[i + 2] -= s * tz;
                    power += mag * vt;
                }
            }
        }
    }
    return power;
}

template <bool Damping>
double forces_impl(const Model& m, const double* x, const double* v, double h, double* f) {
    std::fill(f, f + 3 * m.n, 0.0);
    double power = spring_forces<Damping>(m, x, v, f);
    if (m.terms.planes) power += plane_forces(m, x, v, h, f);
    return power;
}

}  // namespace

double eval_force(const Model& m, const double* x, const double* v, double h, double* f) {
    double power = m.terms.spring_damping ? forces_impl<true>(m, x, v, h, f) : forces_impl<false>(m, x, v, h, f);
    if (m.terms.gravity) {
        const double gx = m.gravity[0], gy = m.gravity[1], gz = m.gravity[2];
        for (std::size_t p = 0; p < m.n_free; ++p) {
            f[3 * p] += m.mass[p] * gx;
            f[3 * p + 1] += m.mass[p] * gy;
            f[3 * p + 2] += m.mass[p] * gz;
        }
    }
    return power;
}

double eval_accel(const Model& m, const double* x, const double* v, double h, double* a) {
    const double power = m.terms.spring_damping ? forces_impl<true>(m, x, v, h, a) : forces_impl<false>(m, x, v, h, a);
    const double* im = m.inv_mass.data();
    if (m.terms.gravity) {
        const double gx = m.gravity[0], gy = m.gravity[1], gz = m.gravity[2];
        for (std::size_t p = 0; p < m.n_free; ++p) {
            a[3 * p] = a[3 * p] * im[p] + gx;
            a[3 * p + 1] = a[3 * p + 1] * im[p] + gy;
            a[3 * p + 2] = a[3 * p + 2] * im[p] + gz;
        }
    } else {
        for (std::size_t p = 0; p < m.n_free; ++p) {
            a[3 * p] *= im[p];
            a[3 * p + 1] *= im[p];
            a[3 * p + 2] *= im[p];
        }
    }
    return power;
}

double spring_energy(const Model& m, const double* x, double* max_strain) {
    double e = 0, strain = 0;
    for (std::size_t s = 0; s < m.n_springs(); ++s) {
        const std::size_t i = 3 * std::size_t(m.spring_a[s]), j = 3 * std::size_t(m.spring_b[s]);
        const double ux = x[j] - x[i], uy = x[j + 1] - x[i + 1], uz = x[j + 2] - x[i + 2];
        const double stretch = std::sqrt(ux * ux + uy * uy + uz * uz) - m.spring_rest[s];
        e += 0.5 * m.spring_k[s] * stretch * stretch;
        strain = std::max(strain, std::fabs(stretch) / m.spring_rest[s]);
    }
    if (max_strain) *max_strain = strain;
    return e;
}

namespace {
/// U = K (1/d + d/Delta^2 - 2/Delta) for d < Delta: the potential of the repulsion (zero at d = Delta).
double contact_potential(const Plane& pl, double d) {
    if (d >= pl.reach) return 0;
    const double dc = std::max(d, pl.reach * 1e-3);
    return pl.strength * (1.0 / dc + dc / (pl.reach * pl.reach) - 2.0 / pl.reach);
}
double distance(const Plane& pl, const double* xi) {
    return (xi[0] - pl.point[0]) * pl.normal[0] + (xi[1] - pl.point[1]) * pl.normal[1] + (xi[2] - pl.point[2]) * pl.normal[2];
}
}  // namespace

double contact_energy(const Model& m, const double* x) {
    double e = 0;
    for (const Plane& pl : m.planes)
        for (std::size_t p = 0; p < m.n_free; ++p) e += contact_potential(pl, distance(pl, x + 3 * p));
    return e;
}

double mechanical_energy(const Model& m, const double* x, const double* v) {
    double e = spring_energy(m, x, nullptr) + contact_energy(m, x);
    for (std::size_t p = 0; p < m.n; ++p) {
        const double* xi = x + 3 * p;
        const double* vi = v + 3 * p;
        e += 0.5 * m.mass[p] * (vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
        e -= m.mass[p] * (m.gravity[0] * xi[0] + m.gravity[1] * xi[1] + m.gravity[2] * xi[2]);
    }
    return e;
}

double apply_barrier(const Model& m, double* x, double* v) {
    if (!m.terms.planes) return 0;
    bool any = false;
    for (const Plane& pl : m.planes)
        for (std::size_t p = 0; p < m.n_free && !any; ++p) any = distance(pl, x + 3 * p) < pl.reach / 10;
    if (!any) return 0;
    // Rare event: account exactly for the energy the barrier removes, so E + W stays meaningful.
    const double before = mechanical_energy(m, x, v);
    for (const Plane& pl : m.planes) {
        for (std::size_t p = 0; p < m.n_free; ++p) {
            double* xi = x + 3 * p;
            double* vi = v + 3 * p;
            const double d = distance(pl, xi);
            if (d >= pl.reach / 10) continue;
            const double push = pl.reach / 10 - d;
            for (int c = 0; c < 3; ++c) xi[c] += push * pl.normal[c];
            const double vn = vi[0] * pl.normal[0] + vi[1] * pl.normal[1] + vi[2] * pl.normal[2];
            if (vn < 0)
                for (int c = 0; c < 3; ++c) vi[c] -= vn * pl.normal[c];
        }
    }
    return before - mechanical_energy(m, x, v);
}

}  // namespace hooke
