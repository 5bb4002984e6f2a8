// f(t, x, v) of PHYSICS.md section 1. Hot path: fixed summation order (bit-identical native and
// wasm, on every kernel path and thread count), no allocation after warm-up, no transcendental
// functions, one sqrt and one division per spring.
//
// Spring forces, three ways that give the same bits:
//  - scalar: the reference loop, each spring computed and scattered in turn;
//  - SIMD (SSE2, AVX2, wasm SIMD128): blocks of springs computed in lanes (forces/kernels.hpp),
//    then scattered in spring order, so every particle's sum has the reference's order; in the
//    acceleration pipeline (eval_accel, forces/accel.hpp) the AVX2 path computes 4 springs and
//    adds them at once as (x, y, z, 0) rows, the SSE2 and SIMD128 paths scatter in runs of end a;
//  - threads (models >= parallel_threshold() springs): on the AVX2 path each thread runs the rows
//    kernel over the springs of the particles it owns, into its own rows (forces/parallel_rows.hpp);
//    on the other paths each thread computes a range of springs into per-spring arrays, then each
//    thread sums its range of particles through the spring incidence (Model::incidence), again in
//    spring order. The dashpot power is summed in blocks of kPowerBlock springs (below) on every
//    path. Nothing depends on the thread count.
#include "forces/forces.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "forces/accel.hpp"
#include "forces/kernels.hpp"
#include "hooke/diagnostics.hpp"
#include "forces/parallel.hpp"
#include "forces/parallel_rows.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__wasm_simd128__)
#include <wasm_simd128.h>
#endif
#include "hooke/compute.hpp"
#include "hooke/vec3.hpp"

#if defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__)
#define HOOKE_NO_THREADS 1
#endif

namespace hooke {

namespace {

enum Path : int { kScalar = 0, kSse2 = 1, kAvx2 = 2, kSimd128 = 3 };

/// The dashpot power is summed in spring order within blocks of kPowerBlock springs (from +0),
/// and the block sums in block order: every path and thread count performs these additions, so a
/// thread can sum its whole blocks itself. A model of at most kPowerBlock springs (every lesson)
/// has one block: the plain sum in spring order. A multiple of every kernel's block (4 and 128).
using detail::kPowerBlock;
constexpr const char* kPathNames[] = {"scalar", "sse2", "avx2", "simd128"};

bool path_available(int p) {
    switch (p) {
        case kScalar: return true;
        case kSse2: return detail::sse2_kernel(false) != nullptr;
        case kAvx2: return detail::avx2_kernel(false) != nullptr && detail::cpu_has_avx2();
        case kSimd128: return detail::simd128_kernel(false) != nullptr;
        default: return false;
    }
}

int best_path() {
    for (int p : {kAvx2, kSse2, kSimd128})
        if (path_available(p)) return p;
    return kScalar;
}

int parse_path(std::string_view name) {
    if (name == "auto") return best_path();
    for (int p = 0; p < 4; ++p)
        if (name == kPathNames[p]) return path_available(p) ? p : -1;
    return -1;
}

std::atomic<int>& path_setting() {
    static std::atomic<int> path{[] {
        const char* env = std::getenv("HOOKE_FORCE_PATH");
        const int p = env ? parse_path(env) : -1;
        return p >= 0 ? p : best_path();
    }()};
    return path;
}

std::atomic<unsigned>& threads_setting_ref() {
    static std::atomic<unsigned> n{[] {
        const char* env = std::getenv("HOOKE_THREADS");
        if (!env || !std::strcmp(env, "auto")) return 0u;
        const long v = std::strtol(env, nullptr, 10);
        return v >= 0 && v <= 256 ? unsigned(v) : 0u;
    }()};
    return n;
}

std::atomic<std::size_t> g_threshold{20000};

std::atomic<bool>& fused_setting() {
    static std::atomic<bool> on{[] {
        const char* env = std::getenv("HOOKE_FUSED");
        return !(env && !std::strcmp(env, "0"));
    }()};
    return on;
}

detail::SpringArrays spring_arrays(const Model& m) {
    return {m.spring_a.data(), m.spring_b.data(), m.spring_k.data(), m.spring_c.data(), m.spring_rest.data()};
}

/// The springs from s0 on, indexed from 0 (what a rows kernel reads).
detail::SpringArrays springs_from(const detail::SpringArrays& S, std::size_t s0) {
    return {S.a + s0, S.b + s0, S.k + s0, S.c + s0, S.rest + s0};
}

detail::SpringKernel kernel_of(int path, bool damping) {
    switch (path) {
        case kSse2: return detail::sse2_kernel(damping);
        case kAvx2: return detail::avx2_kernel(damping);
        case kSimd128: return detail::simd128_kernel(damping);
        default: return damping ? &detail::springs_scalar<true> : &detail::springs_scalar<false>;
    }
}

/// The scalar reference. Spring-dashpot forces accumulated into f (3n, zeroed). u = x_j - x_i,
/// L = |u|, n = u / L, F_i = [k (L - L0) + c (v_j - v_i).n] n, F_j = -F_i. Returns the dashpot
/// power sum c (dv.n)^2.
template <bool Damping>
double spring_forces_scalar(const Model& m, const double* x, const double* v, double* f) {
    const std::size_t ns = m.n_springs();
    const std::uint32_t* sa = m.spring_a.data();
    const std::uint32_t* sb = m.spring_b.data();
    const double* sk = m.spring_k.data();
    const double* sc = m.spring_c.data();
    const double* sl = m.spring_rest.data();
    double power = 0, block = 0;
    for (std::size_t s = 0; s < ns; ++s) {
        const std::size_t i = 3 * std::size_t(sa[s]), j = 3 * std::size_t(sb[s]);
        double u[3];
        sub(u, x + j, x + i);
        const double ux = u[0], uy = u[1], uz = u[2];
        const double len = norm(u);
        const double inv = 1.0 / len;
        double mag = sk[s] * (len - sl[s]);
        if constexpr (Damping) {
            // relative speed along the spring: (v_j - v_i) . n
            const double rv = ((v[j] - v[i]) * ux + (v[j + 1] - v[i + 1]) * uy + (v[j + 2] - v[i + 2]) * uz) * inv;
            mag += sc[s] * rv;
            block += sc[s] * rv * rv;
            if ((s + 1) % kPowerBlock == 0) {
                power += block;
                block = 0;
            }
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
    return power + block;
}

/// Two doubles as one 2-lane value: the (x, y) pair of a particle's force in the scatter.
/// Lane-wise IEEE additions, so the same bits as two scalar ones.
#if defined(__SSE2__)
using Pair = __m128d;
inline Pair zero2() { return _mm_setzero_pd(); }
inline Pair load2(const double* p) { return _mm_loadu_pd(p); }
inline void store2(double* p, Pair v) { _mm_storeu_pd(p, v); }
inline Pair add2(Pair a, Pair b) { return _mm_add_pd(a, b); }
inline Pair sub2(Pair a, Pair b) { return _mm_sub_pd(a, b); }
#elif defined(__wasm_simd128__)
using Pair = v128_t;
inline Pair zero2() { return wasm_f64x2_splat(0.0); }
inline Pair load2(const double* p) { return wasm_v128_load(p); }
inline void store2(double* p, Pair v) { wasm_v128_store(p, v); }
inline Pair add2(Pair a, Pair b) { return wasm_f64x2_add(a, b); }
inline Pair sub2(Pair a, Pair b) { return wasm_f64x2_sub(a, b); }
#else
struct Pair {
    double x, y;
};
inline Pair zero2() { return {0.0, 0.0}; }
inline Pair load2(const double* p) { return {p[0], p[1]}; }
inline void store2(double* p, Pair v) { p[0] = v.x, p[1] = v.y; }
inline Pair add2(Pair a, Pair b) { return {a.x + b.x, a.y + b.y}; }
inline Pair sub2(Pair a, Pair b) { return {a.x - b.x, a.y - b.y}; }
#endif

/// SIMD kernels: blocks of springs computed in lanes, then scattered in spring order into f (zeroed).
template <bool Damping>
double spring_forces_blocked(const Model& m, detail::SpringKernel kernel, const double* x, const double* v, double* f) {
    constexpr std::size_t B = 128;  // 4 KiB of per-spring results: stays in L1
    alignas(64) double fxy[2 * B], fz[B], pw[B];
    const detail::SpringArrays S = spring_arrays(m);
    const detail::SpringOut out{nullptr, nullptr, fz, pw, fxy};
    const std::size_t ns = m.n_springs();
    double power = 0, block = 0;
    for (std::size_t s0 = 0; s0 < ns; s0 += B) {
        if (Damping && s0 && s0 % kPowerBlock == 0) {
            power += block;
            block = 0;
        }
        const std::size_t cnt = std::min(B, ns - s0);
        kernel(S, x, v, s0, s0 + cnt, out);
        const std::uint32_t* sa = S.a + s0;
        const std::uint32_t* sb = S.b + s0;
        // Scatter in spring order. Consecutive springs usually share end a (a compiled lattice
        // lists a particle's springs together): that particle's sum is kept in registers for
        // the run, so its additions do not wait on a store and a reload. Every particle still
        // receives the same additions in the same order as the reference loop; x and y travel
        // together in 2 lanes.
        std::size_t cur = std::size_t(-1);
        Pair axy = zero2();
        double az = 0;
        for (std::size_t k = 0; k < cnt; ++k) {
            const std::size_t i = 3 * std::size_t(sa[k]), j = 3 * std::size_t(sb[k]);
            if (i != cur) {
                if (cur != std::size_t(-1)) {
                    store2(f + cur, axy);
                    f[cur + 2] = az;
                }
                cur = i;
                axy = load2(f + i);
                az = f[i + 2];
            }
            const Pair fk = load2(fxy + 2 * k);
            axy = add2(axy, fk);
            az += fz[k];
            if (j == cur) {
                axy = sub2(axy, fk);
                az -= fz[k];
            } else {
                store2(f + j, sub2(load2(f + j), fk));
                f[j + 2] -= fz[k];
            }
            if constexpr (Damping) block += pw[k];
        }
        if (cur != std::size_t(-1)) {
            store2(f + cur, axy);
            f[cur + 2] = az;
        }
    }
    return power + block;
}

/// The blocked evaluation with its scatter written as runs: the springs that share end a one
/// after another (a compiled body lists a particle's springs together) form a run, during which
/// that particle's sum stays in registers. Every particle receives the additions of
/// spring_forces_blocked (and of the scalar reference) in the same order; the loop only tests
/// where a run ends instead of testing, for every spring, whether one began.
template <bool Damping>
double spring_forces_runs(const Model& m, detail::SpringKernel kernel, const double* x, const double* v, double* f) {
    constexpr std::size_t B = 128;
    alignas(64) double fxy[2 * B], fz[B], pw[B];
    const detail::SpringArrays S = spring_arrays(m);
    const detail::SpringOut out{nullptr, nullptr, fz, pw, fxy};
    const std::size_t ns = m.n_springs();
    double power = 0, block = 0;
    for (std::size_t s0 = 0; s0 < ns; s0 += B) {
        if (Damping && s0 && s0 % kPowerBlock == 0) {
            power += block;
            block = 0;
        }
        const std::size_t cnt = std::min(B, ns - s0);
        kernel(S, x, v, s0, s0 + cnt, out);
        const std::uint32_t* sa = S.a + s0;
        const std::uint32_t* sb = S.b + s0;
        std::size_t k = 0;
        while (k < cnt) {
            const std::uint32_t a = sa[k];
            const std::size_t i = 3 * std::size_t(a);
            Pair axy = load2(f + i);
            double az = f[i + 2];
            do {
                const std::size_t j = 3 * std::size_t(sb[k]);
                const Pair fk = load2(fxy + 2 * k);
                const double fzk = fz[k];
                axy = add2(axy, fk);
                az += fzk;
                if (j == i) {  // not in a compiled scene (a spring joins two particles); kept exact anyway
                    axy = sub2(axy, fk);
                    az -= fzk;
                } else {
                    store2(f + j, sub2(load2(f + j), fk));
                    f[j + 2] -= fzk;
                }
                if constexpr (Damping) block += pw[k];
                ++k;
            } while (k < cnt && sa[k] == a);
            store2(f + i, axy);
            f[i + 2] = az;
        }
    }
    return power + block;
}

#ifndef HOOKE_NO_THREADS
/// Process-wide state of the threaded evaluation: the pool and the per-spring arrays. One
/// evaluation uses it at a time; another one arriving meanwhile runs single-threaded (same bits).
struct Parallel {
    std::atomic<bool> busy{false};  ///< held by the evaluation that uses the pool and the arrays
    detail::WorkerPool pool;
    std::vector<double> fx, fy, fz, pw;
};

Parallel& parallel() {
    static Parallel p;
    return p;
}

struct ParallelJob {
    const Model* m;
    detail::SpringKernel kernel;
    detail::SpringArrays S;
    const double* x;
    const double* v;
    double* f;
    double* fx;
    double* fy;
    double* fz;
    double* pw;
    bool damping;
    double power;
};

void parallel_springs(void* ctx, unsigned t, unsigned T) {
    auto& J = *static_cast<ParallelJob*>(ctx);
    const std::size_t ns = J.m->n_springs();
    const std::size_t s0 = ns * t / T, s1 = ns * (t + 1) / T;
    J.kernel(J.S, J.x, J.v, s0, s1, {J.fx + s0, J.fy + s0, J.fz + s0, J.pw ? J.pw + s0 : nullptr});  // undamped: no power
}

void parallel_particles(void* ctx, unsigned t, unsigned T) {
    auto& J = *static_cast<ParallelJob*>(ctx);
    const Model& m = *J.m;
    const SpringIncidence& inc = *m.incidence;
    // Balance by incidence entries (the work), cut at particle boundaries.
    const std::size_t total = inc.entries.size();
    const auto cut = [&](unsigned k) {
        if (k == T) return m.n;
        const std::uint32_t target = std::uint32_t(total * k / T);
        return std::size_t(std::lower_bound(inc.offsets.begin(), inc.offsets.end() - 1, target) - inc.offsets.begin());
    };
    const std::size_t p0 = cut(t), p1 = cut(t + 1);
    const std::uint32_t* off = inc.offsets.data();
    const std::uint32_t* ent = inc.entries.data();
    for (std::size_t p = p0; p < p1; ++p) {
        // The same sums as the serial scatter: start at +0, add the force of end a, subtract
        // it at end b, in spring order.
        double ax = 0, ay = 0, az = 0;
        for (std::uint32_t e = off[p]; e < off[p + 1]; ++e) {
            const std::uint32_t s = ent[e] >> 1;
            if (ent[e] & 1u) {
                ax -= J.fx[s];
                ay -= J.fy[s];
                az -= J.fz[s];
            } else {
                ax += J.fx[s];
                ay += J.fy[s];
                az += J.fz[s];
            }
        }
        J.f[3 * p] = ax;
        J.f[3 * p + 1] = ay;
        J.f[3 * p + 2] = az;
    }
    if (J.damping && t + 1 == T) {  // the last thread has the fewest particles at the tail; it also sums the power
        double power = 0;
        for (std::size_t b0 = 0; b0 < m.n_springs(); b0 += kPowerBlock) {
            const std::size_t b1 = std::min(m.n_springs(), b0 + kPowerBlock);
            double block = 0;
            for (std::size_t s = b0; s < b1; ++s) block += J.pw[s];
            power += block;
        }
        J.power = power;
    }
}

#endif  // HOOKE_NO_THREADS

/// Threaded spring forces into f (every entry written). False if the pool is busy.
bool spring_forces_parallel(const Model& m, unsigned threads, int path, const double* x, const double* v, double* f,
                            double& power) {
#ifdef HOOKE_NO_THREADS
    (void)m, (void)threads, (void)path, (void)x, (void)v, (void)f, (void)power;
    return false;
#else
    Parallel& P = parallel();
    if (P.busy.exchange(true, std::memory_order_acquire)) return false;
    const std::size_t ns = m.n_springs();
    const bool damping = m.terms.spring_damping;
    if (P.fx.size() < ns) {  // grown once per model size, kept for the next evaluations
        P.fx.resize(ns);
        P.fy.resize(ns);
        P.fz.resize(ns);
    }
    if (damping && P.pw.size() < ns) P.pw.resize(ns);
    ParallelJob J{&m, kernel_of(path, damping), spring_arrays(m), x, v, f, P.fx.data(), P.fy.data(), P.fz.data(),
                  damping ? P.pw.data() : nullptr, damping, 0.0};
    P.pool.run(threads, &parallel_springs, &J);
    P.pool.run(threads, &parallel_particles, &J);
    power = J.power;
    P.busy.store(false, std::memory_order_release);
    return true;
#endif
}

/// The threaded rows evaluation (forces/parallel_rows.hpp) into f (every entry written). False
/// if the pool is busy.
bool spring_forces_parallel_rows(const detail::ForcePlan& plan, const double* x, const double* v, double* f,
                                 double& power) {
#ifdef HOOKE_NO_THREADS
    (void)plan, (void)x, (void)v, (void)f, (void)power;
    return false;
#else
    Parallel& P = parallel();
    if (P.busy.exchange(true, std::memory_order_acquire)) return false;
    power = detail::rows_parallel(P.pool, *plan.model, plan.threads, plan.rows,
                                  plan.path == kAvx2 ? detail::avx2_rows_pw_kernel() : detail::simd128_rows_pw_kernel(),
                                  plan.damping, x, v, f);
    P.busy.store(false, std::memory_order_release);
    return true;
#endif
}

template <bool Damping>
double spring_forces(const Model& m, const double* x, const double* v, double* f) {
    const int path = path_setting().load(std::memory_order_relaxed);
    const unsigned threads = threads_for(m);
    double power = 0;
    if (threads > 1 && spring_forces_parallel(m, threads, path, x, v, f, power)) return power;
    std::fill(f, f + 3 * m.n, 0.0);
    if (path == kScalar) return spring_forces_scalar<Damping>(m, x, v, f);
    return spring_forces_blocked<Damping>(m, kernel_of(path, Damping), x, v, f);
}

/// Signed distance (x - point) . normal of a particle at xi from the plane [m].
double distance(const Plane& pl, const double* xi) {
    double r[3];
    sub(r, xi, pl.point.data());
    return dot(r, pl.normal.data());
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
            const double d = distance(pl, x + i);
            if (d >= pl.reach) continue;
            const double dc = std::max(d, d_min);
            const double fn = pl.strength * (1.0 / (dc * dc) - inv_reach2);
            double fnorm = fn;
            const double vn = dot(v + i, pl.normal.data());
            if (pl.damping > 0) {
                fnorm -= pl.damping * vn;
                power += pl.damping * vn * vn;
            }
            f[i] += fnorm * nx;
            f[i + 1] += fnorm * ny;
            f[i + 2] += fnorm * nz;
            if (pl.friction > 0) {
                double vt3[3];  // v - (v.nu) nu
                mul_add(vt3, v + i, -vn, pl.normal.data());
                const double tx = vt3[0], ty = vt3[1], tz = vt3[2];
                const double vt = norm(vt3);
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

/// The user's drag spring on its particle: -k (x_p - target) - c v_p. Returns its dashpot power.
double drag_force(const Model& m, const double* x, const double* v, double* f) {
    const DragSpring& d = m.drag;
    const std::size_t i = 3 * std::size_t(d.particle);
    double power = 0;
    for (int c = 0; c < 3; ++c) {
        f[i + c] -= d.k * (x[i + c] - d.target[c]) + d.c * v[i + c];
        power += d.c * v[i + c] * v[i + c];
    }
    return power;
}

template <bool Damping>
double forces_impl(const Model& m, const double* x, const double* v, double h, double* f) {
    double power = spring_forces<Damping>(m, x, v, f);  // writes every entry of f
    if (m.terms.planes) power += plane_forces(m, x, v, h, f);
    if (m.terms.drag) power += drag_force(m, x, v, f);
    return power;
}

/// Spring forces through a rows kernel (forces/kernels.hpp): positions (and velocities where damped)
/// copied into rows, force rows zeroed, summed, then copied into f (3 n). The rows live in
/// per-thread buffers, 32-byte aligned, grown once per model size.
double spring_forces_rows(const Model& m, detail::RowsKernel rows, bool damping, const double* x, const double* v,
                          double* f) {
    if (m.n == 0) return 0;
    thread_local detail::RowBuffer fb, xb, vb;
    double* f4 = fb.zeroed(m.n);
    const double* x4 = xb.copy(m.n, x);
    const double* v4 = damping ? vb.copy(m.n, v) : nullptr;
    const detail::SpringArrays S = spring_arrays(m);
    double power = 0;
    for (std::size_t b0 = 0; b0 < m.n_springs(); b0 += kPowerBlock)
        power += rows(springs_from(S, b0), std::min(kPowerBlock, m.n_springs() - b0), x4, v4, f4);
    for (std::size_t p = 0; p < m.n; ++p) {
        f[3 * p] = f4[4 * p];
        f[3 * p + 1] = f4[4 * p + 1];
        f[3 * p + 2] = f4[4 * p + 2];
    }
    return power;
}

template <bool Damping>
double accel_forces_impl(const detail::ForcePlan& P, const double* x, const double* v, double h, double* f) {
    const Model& m = *P.model;
    double power = 0;
    const bool threaded = P.threads > 1 && (P.rows ? spring_forces_parallel_rows(P, x, v, f, power)
                                                    : spring_forces_parallel(m, P.threads, P.path, x, v, f, power));
    if (!threaded) {
        if (P.rows) {
            power = spring_forces_rows(m, P.rows, Damping, x, v, f);
        } else {
            std::fill(f, f + 3 * m.n, 0.0);
            power = P.kernel ? spring_forces_runs<Damping>(m, P.kernel, x, v, f)
                             : spring_forces_scalar<Damping>(m, x, v, f);
        }
    }
    if (m.terms.planes) power += plane_forces(m, x, v, h, f);
    if (m.terms.drag) power += drag_force(m, x, v, f);
    return power;
}

}  // namespace

std::vector<std::string> force_paths() {
    std::vector<std::string> out;
    for (int p = 0; p < 4; ++p)
        if (path_available(p)) out.emplace_back(kPathNames[p]);
    return out;
}
std::string best_force_path() { return kPathNames[best_path()]; }
bool set_force_path(std::string_view name) {
    const int p = parse_path(name);
    if (p < 0) return false;
    path_setting().store(p);
    return true;
}
std::string force_path() { return kPathNames[path_setting().load()]; }

void set_threads(unsigned n) { threads_setting_ref().store(n); }
unsigned threads_setting() { return threads_setting_ref().load(); }
void set_parallel_threshold(std::size_t springs) { g_threshold.store(springs); }
std::size_t parallel_threshold() { return g_threshold.load(); }
bool threads_available() {
#ifdef HOOKE_NO_THREADS
    return false;
#else
    return true;
#endif
}
unsigned threads_for(const Model& m) {
    if (!threads_available() || !m.incidence || m.incidence->offsets.size() != m.n + 1 ||
        m.incidence->entries.size() != 2 * m.n_springs() || m.n_springs() < g_threshold.load(std::memory_order_relaxed))
        return 1;
    unsigned n = threads_setting_ref().load(std::memory_order_relaxed);
    static const unsigned cores = std::clamp(std::thread::hardware_concurrency(), 1u, 8u);  // read once
    if (n == 0) n = cores;
    return n;
}

void set_fused_updates(bool on) { fused_setting().store(on); }
bool fused_updates() { return fused_setting().load(std::memory_order_relaxed); }

namespace detail {

ForcePlan force_plan(const Model& m) {
    ForcePlan P;
    P.model = &m;
    P.path = path_setting().load(std::memory_order_relaxed);
    P.damping = m.terms.spring_damping;
    P.kernel = P.path == kScalar ? nullptr : kernel_of(P.path, P.damping);
    if (P.path == kAvx2) P.rows = detail::avx2_rows_kernel(P.damping);
    if (P.path == kSimd128) P.rows = detail::simd128_rows_kernel(P.damping);
    P.threads = threads_for(m);
    return P;
}

double accel_forces(const ForcePlan& P, const double* x, const double* v, double h, double* f) {
    return P.damping ? accel_forces_impl<true>(P, x, v, h, f) : accel_forces_impl<false>(P, x, v, h, f);
}

}  // namespace detail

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
    if (fused_updates()) {
        const double power = detail::accel_forces(detail::force_plan(m), x, v, h, a);
        detail::accel_pass(m, a, [a](std::size_t i, double ai) { a[i] = ai; });
        return power;
    }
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
        double u[3];
        sub(u, x + j, x + i);
        const double length = norm(u);
        const double stretch = length - m.spring_rest[s];
        e += 0.5 * m.spring_k[s] * stretch * stretch;
        strain = std::max(strain, std::fabs(strain_of(length, m.spring_rest[s])));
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
}  // namespace

double contact_energy(const Model& m, const double* x) {
    double e = 0;
    for (const Plane& pl : m.planes)
        for (std::size_t p = 0; p < m.n_free; ++p) e += contact_potential(pl, distance(pl, x + 3 * p));
    return e;
}

double drag_energy(const Model& m, const double* x) {
    if (!m.terms.drag) return 0;
    const double* xi = x + 3 * std::size_t(m.drag.particle);
    const double dx = xi[0] - m.drag.target[0], dy = xi[1] - m.drag.target[1], dz = xi[2] - m.drag.target[2];
    return 0.5 * m.drag.k * (dx * dx + dy * dy + dz * dz);
}

double mechanical_energy(const Model& m, const double* x, const double* v, double* scale) {
    const double spring = spring_energy(m, x, nullptr), contact = contact_energy(m, x);
    double e = spring + contact, kin = 0, grav = 0;
    if (m.terms.drag) e += drag_energy(m, x);
    for (std::size_t p = 0; p < m.n; ++p) {
        const double* xi = x + 3 * p;
        const double* vi = v + 3 * p;
        const double k = 0.5 * m.mass[p] * (vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
        const double g = m.mass[p] * (m.gravity[0] * xi[0] + m.gravity[1] * xi[1] + m.gravity[2] * xi[2]);
        e += k;
        e -= g;
        if (scale) {
            kin += k;
            grav -= g;
        }
    }
    if (scale) *scale = std::fabs(kin) + std::fabs(spring) + std::fabs(grav) + std::fabs(contact);
    return e;
}

double spring_strain(const Model& m, const double* x, std::size_t s) {
    const std::size_t i = 3 * std::size_t(m.spring_a[s]), j = 3 * std::size_t(m.spring_b[s]);
    const double ux = x[j] - x[i], uy = x[j + 1] - x[i + 1], uz = x[j + 2] - x[i + 2];
    return strain_of(std::sqrt(ux * ux + uy * uy + uz * uz), m.spring_rest[s]);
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
            mul_add(xi, xi, push, pl.normal.data());
            const double vn = dot(vi, pl.normal.data());
            if (vn < 0) mul_add(vi, vi, -vn, pl.normal.data());
        }
    }
    return before - mechanical_energy(m, x, v);
}

}  // namespace hooke
