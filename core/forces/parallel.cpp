#include "forces/parallel.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#define HOOKE_PAUSE() _mm_pause()
#else
#define HOOKE_PAUSE() ((void)0)
#endif

namespace hooke::detail {

namespace {
constexpr int kSpin = 4000;  // ~10-40 us of pause instructions before sleeping
}

WorkerPool::~WorkerPool() {
    {
        std::lock_guard<std::mutex> l(m_);
        stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
}

void WorkerPool::loop(unsigned id) {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> l(m_);
    for (;;) {
        if (!stop_ && generation_.load() == seen) {
            l.unlock();
            for (int k = 0; k < kSpin && generation_.load(std::memory_order_acquire) == seen; ++k) HOOKE_PAUSE();
            l.lock();
        }
        wake_.wait(l, [&] { return stop_ || generation_.load() != seen; });
        if (stop_) return;
        seen = generation_;
        if (id >= threads_) continue;  // this job uses fewer threads
        const Job job = job_;
        void* ctx = ctx_;
        const unsigned n = threads_;
        l.unlock();
        job(ctx, id, n);
        l.lock();
        if (--pending_ == 0) done_.notify_one();
    }
}

void WorkerPool::run(unsigned threads, Job job, void* ctx) {
    if (threads <= 1) {
        job(ctx, 0, 1);
        return;
    }
    std::unique_lock<std::mutex> l(m_);
    while (workers_.size() + 1 < threads) {
        const unsigned id = unsigned(workers_.size()) + 1;
        workers_.emplace_back([this, id] { loop(id); });
    }
    job_ = job;
    ctx_ = ctx;
    threads_ = threads;
    pending_ = threads - 1;
    ++generation_;
    l.unlock();
    wake_.notify_all();
    job(ctx, 0, threads);
    for (int k = 0; k < kSpin && pending_.load(std::memory_order_acquire) != 0; ++k) HOOKE_PAUSE();
    l.lock();
    done_.wait(l, [&] { return pending_.load() == 0; });
}

}  // namespace hooke::detail
