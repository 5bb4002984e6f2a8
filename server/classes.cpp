#include "classes.hpp"

#include <cctype>

#include "secure_random.hpp"

namespace hooke::server {

ClassRegistry::ClassRegistry(std::size_t max_classes, double lifetime_hours, double idle_minutes)
    : max_(max_classes),
      lifetime_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double, std::ratio<3600>>(lifetime_hours))),
      idle_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double, std::ratio<60>>(idle_minutes))) {}

std::string ClassRegistry::normalise(const std::string& code) {
    std::string s = code;
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

void ClassRegistry::expire_locked() {
    const auto now = std::chrono::steady_clock::now();
    for (auto it = classes_.begin(); it != classes_.end();)
        it = (it->second.expires <= now || it->second.last_active + idle_ <= now) ? classes_.erase(it) : std::next(it);
}

std::optional<ClassRecord> ClassRegistry::create() {
    std::lock_guard<std::mutex> lock(mutex_);
    expire_locked();
    if (classes_.size() >= max_) return std::nullopt;
    ClassRecord r;
    do {
        r.code = random_code(6, "ABCDEFGHJKLMNPQRSTUVWXYZ23456789");
    } while (classes_.count(r.code));
    r.token = random_hex(32);
    r.last_active = std::chrono::steady_clock::now();
    r.expires = r.last_active + lifetime_;
    classes_[r.code] = r;
    return r;
}

ClassRegistry::Check ClassRegistry::check_teacher(const std::string& code, const std::string& token) {
    std::lock_guard<std::mutex> lock(mutex_);
    expire_locked();
    auto it = classes_.find(normalise(code));
    if (it == classes_.end()) return Check::unknown;
    return constant_time_equal(it->second.token, token) ? Check::ok : Check::forbidden;
}

void ClassRegistry::touch(const std::string& code) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = classes_.find(normalise(code));
    if (it != classes_.end()) it->second.last_active = std::chrono::steady_clock::now();
}

ClassRegistry::Check ClassRegistry::end(const std::string& code, const std::string& token) {
    std::lock_guard<std::mutex> lock(mutex_);
    expire_locked();
    auto it = classes_.find(normalise(code));
    if (it == classes_.end()) return Check::unknown;
    if (!constant_time_equal(it->second.token, token)) return Check::forbidden;
    classes_.erase(it);
    return Check::ok;
}

bool ClassRegistry::exists(const std::string& code) {
    std::lock_guard<std::mutex> lock(mutex_);
    expire_locked();
    return classes_.count(normalise(code)) > 0;
}

std::size_t ClassRegistry::size() {
    std::lock_guard<std::mutex> lock(mutex_);
    expire_locked();
    return classes_.size();
}

}  // namespace hooke::server
