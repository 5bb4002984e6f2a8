#pragma once
// A small persistent thread pool for the force evaluation: run(job) executes job(ctx, t, T) for
// t = 0 .. T-1, thread 0 being the caller, and returns when all are done. Workers sleep on a
// condition variable between jobs, after a short spin (a few microseconds: the force evaluation
// dispatches two jobs back to back, several times per step).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace hooke::detail {

class WorkerPool {
public:
    using Job = void (*)(void* ctx, unsigned thread, unsigned threads);
    WorkerPool() = default;
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;
    ~WorkerPool();
    void run(unsigned threads, Job job, void* ctx);

private:
    void loop(unsigned id);
    std::vector<std::thread> workers_;
    std::mutex m_;
    std::condition_variable wake_, done_;
    Job job_ = nullptr;
    void* ctx_ = nullptr;
    unsigned threads_ = 0;
    std::atomic<unsigned> pending_{0};
    std::atomic<std::uint64_t> generation_{0};
    bool stop_ = false;
};

}  // namespace hooke::detail
