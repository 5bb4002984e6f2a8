#include "forces/parallel_rows.hpp"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "forces/parallel.hpp"

#if !(defined(__EMSCRIPTEN__) && !defined(__EMSCRIPTEN_PTHREADS__))

namespace hooke::detail {

namespace {

struct alignas(32) Row {
    double c[4];
};

/// What a segment does with the dashpot power of its springs.
enum class Pw : std::uint8_t {
    kScratch,  ///< another thread owns the springs' end a: written to this thread's scratch
    kStore,    ///< written per spring to Plan::pw (its block is summed at the end)
    kSum,      ///< the segment is a whole power block: summed by the kernel into Plan::block_sum
};

struct Segment {
    std::uint32_t s0, s1;  ///< springs [s0, s1), within one power block
    Pw pw;
};

struct ThreadPlan {
    std::vector<Segment> segments;  ///< in spring order
    std::size_t p0 = 0, p1 = 0;     ///< owned particles [p0, p1)
    std::size_t lo = 0, hi = 0;     ///< rows the segments touch (zeroed after each evaluation)
    std::vector<Row> rows;          ///< one per particle of the model
    std::vector<double> scratch;    ///< the power of kScratch segments (discarded)
};

struct Plan {
    std::weak_ptr<const SpringIncidence> key;  ///< the topology it was built for
    unsigned threads = 0;
    std::vector<ThreadPlan> th;
    std::vector<double> pw;                  ///< per-spring power of kStore segments
    std::vector<double> block_sum;           ///< per power block
    std::vector<std::uint32_t> open_blocks;  ///< blocks not summed by one kSum segment
    RowBuffer x4, v4;                        ///< position and velocity rows of the evaluation
};

Plan& plan_state() {
    static Plan plan;  // used under the caller's hold of the pool
    return plan;
}

bool same_topology(const Plan& P, const Model& m) {
    return !P.key.owner_before(m.incidence) && !m.incidence.owner_before(P.key) && !P.key.expired();
}

void build(Plan& P, const Model& m, unsigned T) {
    const SpringIncidence& inc = *m.incidence;
    const std::size_t n = m.n, ns = m.n_springs();
    // Cut the particles so that each thread has about as many incidences (springs' ends).
    std::vector<std::size_t> cut(T + 1, n);
    const std::size_t total = inc.entries.size();
    for (unsigned k = 0; k < T; ++k) {
        const std::uint32_t target = std::uint32_t(total * k / T);
        cut[k] = std::size_t(std::lower_bound(inc.offsets.begin(), inc.offsets.end() - 1, target) - inc.offsets.begin());
    }
    std::vector<std::uint16_t> owner(n);
    for (unsigned t = 0; t < T; ++t)
        for (std::size_t p = cut[t]; p < cut[t + 1]; ++p) owner[p] = std::uint16_t(t);
    const std::uint32_t* sa = m.spring_a.data();
    const std::uint32_t* sb = m.spring_b.data();
    const std::size_t blocks = (ns + kPowerBlock - 1) / kPowerBlock;
    std::vector<char> summed(blocks, 0);
    P.th.assign(T, ThreadPlan{});
    for (unsigned t = 0; t < T; ++t) {
        ThreadPlan& R = P.th[t];
        R.p0 = cut[t];
        R.p1 = cut[t + 1];
        std::size_t lo = n, hi = 0, scratch = 0;
        const auto mine = [&](std::size_t s) { return owner[sa[s]] == t || owner[sb[s]] == t; };
        for (std::size_t s = 0; s < ns;) {
            if (!mine(s)) {
                ++s;
                continue;
            }
            const bool own = owner[sa[s]] == t;
            const std::size_t block_end = std::min(ns, (s / kPowerBlock + 1) * kPowerBlock);
            std::size_t e = s + 1;
            while (e < block_end && mine(e) && (owner[sa[e]] == t) == own) ++e;
            for (std::size_t k = s; k < e; ++k) {
                lo = std::min<std::size_t>(lo, std::min(sa[k], sb[k]));
                hi = std::max<std::size_t>(hi, std::max(sa[k], sb[k]) + 1);
            }
            Segment g{std::uint32_t(s), std::uint32_t(e), own ? Pw::kStore : Pw::kScratch};
            if (own && s % kPowerBlock == 0 && e == block_end) {
                g.pw = Pw::kSum;
                summed[s / kPowerBlock] = 1;
            }
            if (!own) scratch = std::max(scratch, e - s);
            R.segments.push_back(g);
            s = e;
        }
        R.lo = lo < hi ? lo : 0;
        R.hi = lo < hi ? hi : 0;
        R.rows.assign(n, Row{});
        R.scratch.assign(scratch, 0.0);
    }
    P.pw.assign(ns, 0.0);
    P.block_sum.assign(blocks, 0.0);
    P.open_blocks.clear();
    for (std::size_t j = 0; j < blocks; ++j)
        if (!summed[j]) P.open_blocks.push_back(std::uint32_t(j));
    P.key = m.incidence;
    P.threads = T;
}

struct Job {
    Plan* plan;
    SpringArrays S;
    RowsKernel rows;
    RowsPwKernel rows_pw;
    bool damping;
    const double* x;   ///< positions (3 n)
    const double* v;   ///< velocities (3 n)
    double* x4;        ///< position rows (RowBuffer), filled by copy_thread
    double* v4;        ///< velocity rows (damped), else nullptr
    double* f;
};

/// The rows of thread t's own particles from x and v: every thread fills its part before any
/// thread's springs read them (the pool's run returns when every thread is done).
void copy_thread(void* ctx, unsigned t, unsigned) {
    const Job& J = *static_cast<const Job*>(ctx);
    const ThreadPlan& R = J.plan->th[t];
    RowBuffer::copy_rows(J.x4, J.x, R.p0, R.p1);
    if (J.v4) RowBuffer::copy_rows(J.v4, J.v, R.p0, R.p1);
}

void run_thread(void* ctx, unsigned t, unsigned) {
    const Job& J = *static_cast<const Job*>(ctx);
    Plan& P = *J.plan;
    ThreadPlan& R = P.th[t];
    double* f4 = R.rows.data()->c;
    for (const Segment& g : R.segments) {
        const SpringArrays S{J.S.a + g.s0, J.S.b + g.s0, J.S.k + g.s0, J.S.c + g.s0, J.S.rest + g.s0};
        const std::size_t cnt = g.s1 - g.s0;
        if (!J.damping) J.rows(S, cnt, J.x4, J.v4, f4);
        else if (g.pw == Pw::kSum) P.block_sum[g.s0 / kPowerBlock] = J.rows(S, cnt, J.x4, J.v4, f4);
        else J.rows_pw(S, cnt, J.x4, J.v4, f4, g.pw == Pw::kStore ? P.pw.data() + g.s0 : R.scratch.data());
    }
    double* f = J.f;
    for (std::size_t p = R.p0; p < R.p1; ++p) {
        f[3 * p] = f4[4 * p];
        f[3 * p + 1] = f4[4 * p + 1];
        f[3 * p + 2] = f4[4 * p + 2];
    }
    std::fill(f4 + 4 * R.lo, f4 + 4 * R.hi, 0.0);  // every row is zero again for the next evaluation
}

}  // namespace

double rows_parallel(WorkerPool& pool, const Model& m, unsigned threads, RowsKernel rows, RowsPwKernel rows_pw,
                     bool damping, const double* x, const double* v, double* f) {
    Plan& P = plan_state();
    if (P.threads != threads || !same_topology(P, m)) build(P, m, threads);
    Job J{&P,   {m.spring_a.data(), m.spring_b.data(), m.spring_k.data(), m.spring_c.data(), m.spring_rest.data()},
          rows, rows_pw, damping, x, v, P.x4.get(m.n), damping ? P.v4.get(m.n) : nullptr, f};
    pool.run(threads, &copy_thread, &J);
    pool.run(threads, &run_thread, &J);
    if (!damping) return 0;
    const std::size_t ns = m.n_springs();
    for (const std::uint32_t j : P.open_blocks) {
        const std::size_t b0 = std::size_t(j) * kPowerBlock, b1 = std::min(ns, b0 + kPowerBlock);
        double block = 0;
        for (std::size_t s = b0; s < b1; ++s) block += P.pw[s];
        P.block_sum[j] = block;
    }
    double power = 0;
    for (const double b : P.block_sum) power += b;
    return power;
}

}  // namespace hooke::detail

#endif
