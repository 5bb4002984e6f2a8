#pragma once
/// The threads that step the playing sessions at each clock tick (--sim-threads, default the
/// number of cores). The io thread hands the tick's sessions to run(): every session is taken by
/// exactly one thread (an atomic counter hands out the indices), so a session's controller is
/// owned by one thread at a time and the core needs no locks; run() returns when all are done,
/// and the io thread then sends the events and frames, in order, itself.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hooke::server {

class SimPool {
public:
    /// `threads` stepping threads in all: the caller of run() and threads - 1 helpers.
    explicit SimPool(std::size_t threads);
    ~SimPool();
    SimPool(const SimPool&) = delete;
    SimPool& operator=(const SimPool&) = delete;
    /// Call fn(i) for every i in [0, n), spread over the threads; returns when every call returned.
    void run(std::size_t n, const std::function<void(std::size_t)>& fn);
    std::size_t threads() const { return helpers_.size() + 1; }

private:
    void work();
    std::vector<std::thread> helpers_;
    std::mutex mutex_;
    std::condition_variable start_, done_;
    const std::function<void(std::size_t)>* fn_ = nullptr;
    std::size_t n_ = 0;
    std::atomic<std::size_t> next_{0};
    std::size_t running_ = 0;      ///< helpers still inside the current batch
    std::uint64_t generation_ = 0; ///< +1 per batch
    bool stopping_ = false;
};

}  // namespace hooke::server
