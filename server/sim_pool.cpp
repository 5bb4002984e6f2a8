// Stepping threads of the session clock (see sim_pool.hpp).
#include "sim_pool.hpp"

namespace hooke::server {

SimPool::SimPool(std::size_t threads) {
    for (std::size_t i = 1; i < threads; ++i)
        helpers_.emplace_back([this] {
            std::uint64_t seen = 0;
            for (;;) {
                {
                    std::unique_lock<std::mutex> lock(mutex_);
                    start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
                    if (stopping_) return;
                    seen = generation_;
                }
                work();
                {
                    std::lock_guard<std::mutex> lock(mutex_);
                    if (--running_ == 0) done_.notify_one();
                }
            }
        });
}

SimPool::~SimPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
    }
    start_.notify_all();
    for (auto& t : helpers_) t.join();
}

void SimPool::work() {
    for (std::size_t i; (i = next_.fetch_add(1, std::memory_order_relaxed)) < n_;) (*fn_)(i);
}

void SimPool::run(std::size_t n, const std::function<void(std::size_t)>& fn) {
    if (n == 0) return;
    if (helpers_.empty() || n == 1) {
        for (std::size_t i = 0; i < n; ++i) fn(i);
        return;
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        fn_ = &fn;
        n_ = n;
        next_.store(0, std::memory_order_relaxed);
        running_ = helpers_.size();
        ++generation_;
    }
    start_.notify_all();
    work();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return running_ == 0; });
    fn_ = nullptr;
}

}  // namespace hooke::server
