// The stability advisor: omega_max of M^-1 K over the free particles by power iteration, the damping
// ratio of that mode, and the largest stable step of every integrator (PHYSICS.md section 3).
#include <cmath>
#include <cstdio>
#include <limits>

#include "hooke/diagnostics.hpp"
#include "hooke/integrator.hpp"
#include "hooke/vec3.hpp"

namespace hooke {

namespace {

/// y = M^-1/2 (K or C) M^-1/2 z over the free particles, with the spring directions n at the current
/// geometry: each spring contributes the block w n n^T (w = k for K, c for C).
void apply_matrix(const Model& m, const std::vector<double>& n_dir, const std::vector<double>& inv_sqrt_m,
                  const std::vector<double>& w, const std::vector<double>& z, std::vector<double>& y) {
    std::fill(y.begin(), y.end(), 0.0);
    const std::size_t nf = m.n_free;
    for (std::size_t s = 0; s < m.n_springs(); ++s) {
        const std::size_t i = m.spring_a[s], j = m.spring_b[s];
        const double* n = &n_dir[3 * s];
        double ui[3] = {0, 0, 0}, uj[3] = {0, 0, 0};
        if (i < nf)
            for (int c = 0; c < 3; ++c) ui[c] = z[3 * i + c] * inv_sqrt_m[i];
        if (j < nf)
            for (int c = 0; c < 3; ++c) uj[c] = z[3 * j + c] * inv_sqrt_m[j];
        const double stretch = w[s] * (n[0] * (uj[0] - ui[0]) + n[1] * (uj[1] - ui[1]) + n[2] * (uj[2] - ui[2]));
        if (i < nf)
            for (int c = 0; c < 3; ++c) y[3 * i + c] -= stretch * n[c] * inv_sqrt_m[i];
        if (j < nf)
            for (int c = 0; c < 3; ++c) y[3 * j + c] += stretch * n[c] * inv_sqrt_m[j];
    }
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
    return s;
}

}  // namespace

const StabilityReport::Limit* StabilityReport::find(std::string_view integrator) const {
    for (const auto& l : limits)
        if (l.integrator == integrator) return &l;
    return nullptr;
}

StabilityReport advise(const Model& m, const State& s) {
    StabilityReport r;
    const std::size_t nf = m.n_free, ns = m.n_springs();
    if (nf > 0 && ns > 0) {
        std::vector<double> n_dir(3 * ns), inv_sqrt_m(nf);
        for (std::size_t p = 0; p < nf; ++p) inv_sqrt_m[p] = 1.0 / std::sqrt(m.mass[p]);
        for (std::size_t k = 0; k < ns; ++k) {
            const std::size_t i = 3 * std::size_t(m.spring_a[k]), j = 3 * std::size_t(m.spring_b[k]);
            double u[3];
            sub(u, &s.x[j], &s.x[i]);
            const double len = norm(u);
            for (int c = 0; c < 3; ++c) n_dir[3 * k + c] = len > 0 ? u[c] / len : 0.0;
        }
        // Power iteration with a Rayleigh quotient on the symmetric M^-1/2 K M^-1/2 (same spectrum as
        // M^-1 K). Deterministic start vector from a fixed linear congruential sequence.
        std::vector<double> z(3 * nf), y(3 * nf);
        std::uint64_t seed = 0x9e3779b97f4a7c15ull;
        for (double& e : z) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            e = double(seed >> 11) / double(1ull << 53) - 0.5;
        }
        double lambda = 0;
        const double zn0 = std::sqrt(dot(z, z));
        for (double& e : z) e /= zn0;
        for (int it = 0; it < 5000; ++it) {
            apply_matrix(m, n_dir, inv_sqrt_m, m.spring_k, z, y);
            const double next = dot(z, y);
            const double yn = std::sqrt(dot(y, y));
            if (yn == 0) break;
            for (std::size_t i = 0; i < z.size(); ++i) z[i] = y[i] / yn;
            const bool done = it > 10 && std::fabs(next - lambda) <= 1e-10 * std::fabs(next);
            lambda = next;
            if (done) break;
        }
        r.omega_max = std::sqrt(std::max(lambda, 0.0));
        if (m.terms.spring_damping && r.omega_max > 0) {
            apply_matrix(m, n_dir, inv_sqrt_m, m.spring_c, z, y);
            r.zeta = dot(z, y) / (2 * r.omega_max);  // gamma = z^T C~ z (|z| = 1), zeta = gamma / (2 omega)
        }
    }
    for (const auto& name : integrator_names()) {
        StabilityReport::Limit l;
        l.integrator = name;
        l.label = std::string(make_integrator(name)->label());
        l.h_omega = stability_limit(name, r.zeta);
        if (r.omega_max <= 0) l.stable_dt = std::numeric_limits<double>::infinity();
        else l.stable_dt = l.h_omega / r.omega_max;
        r.limits.push_back(l);
    }
    return r;
}

std::string instability_message(double t, double h, const StabilityReport& r, std::string_view integrator) {
    const auto* l = r.find(integrator);
    const double ho = h * r.omega_max;
    char buf[512];
    const std::string label = l ? l->label : std::string(integrator);
    const std::string possessive = label + (label.back() == 's' ? "'" : "'s");
    if (!l) {
        std::snprintf(buf, sizeof buf, "unstable at t = %.6g: h*omega_max = %.3g with %s", t, ho, label.c_str());
    } else if (l->h_omega == 0) {
        std::snprintf(buf, sizeof buf,
                      "unstable at t = %.6g: %s is unstable at every dt on undamped springs (h*omega_max = %.3g); "
                      "use symplectic_euler, verlet or rk4",
                      t, label.c_str(), ho);
    } else if (ho > l->h_omega) {
        std::snprintf(buf, sizeof buf, "unstable at t = %.6g: h*omega_max = %.3g exceeds %s limit %.3g; stable for dt <= %.2e",
                      t, ho, possessive.c_str(), l->h_omega, l->stable_dt);
    } else {
        std::snprintf(buf, sizeof buf,
                      "unstable at t = %.6g: h*omega_max = %.3g is within %s limit %.3g, so the growth comes from "
                      "contact or large deformation; try dt <= %.2e",
                      t, ho, possessive.c_str(), l->h_omega, 0.5 * h);
    }
    return buf;
}

}  // namespace hooke
