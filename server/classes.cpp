#include "classes.hpp"

#include <algorithm>
#include <cctype>

#include "class_code.hpp"
#include "digest.hpp"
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
    for (auto it = classes_.begin(); it != classes_.end();) {
        if (it->second.expires > now && it->second.last_active + idle_ > now) {
            ++it;
            continue;
        }
        if (on_end_) on_end_(it->first);
        it = classes_.erase(it);
    }
}

std::optional<ClassRecord> ClassRegistry::create() {
    std::lock_guard<std::mutex> lock(mutex_);
    expire_locked();
    if (classes_.size() >= max_) return std::nullopt;
    ClassRecord r;
    do {
        r.code = random_code(6, kClassCodeAlphabet);
    } while (classes_.count(r.code));
    r.token = random_hex(32);
    r.token_hash = sha256_hex(r.token);
    r.last_active = std::chrono::steady_clock::now();
    r.expires = r.last_active + lifetime_;
    r.created_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                       std::chrono::system_clock::now().time_since_epoch()).count();
    if (on_create_) on_create_(r);  // durable before the token is handed out (throws on failure)
    ClassRecord kept = r;
    kept.token.clear();
    classes_[r.code] = kept;
    return r;
}

ClassRegistry::Check ClassRegistry::check_teacher(const std::string& code, const std::string& token) {
    std::lock_guard<std::mutex> lock(mutex_);
    expire_locked();
    auto it = classes_.find(normalise(code));
    if (it == classes_.end()) return Check::unknown;
    return constant_time_equal(it->second.token_hash, sha256_hex(token)) ? Check::ok : Check::forbidden;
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
    if (!constant_time_equal(it->second.token_hash, sha256_hex(token))) return Check::forbidden;
    if (on_end_) on_end_(it->first);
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

bool ClassRegistry::restore(const std::string& code, const std::string& token_hash, long long created_ms,
                            long long last_active_ms) {
    std::lock_guard<std::mutex> lock(mutex_);
    using namespace std::chrono;
    const long long now_ms = duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
    const auto now = steady_clock::now();
    // System-clock times mapped onto the steady clock; a time in the future counts as now.
    auto ago = [&](long long ms) { return now - duration_cast<steady_clock::duration>(milliseconds(std::max(0LL, now_ms - ms))); };
    ClassRecord r;
    r.code = code;
    r.token_hash = token_hash;
    r.created_ms = created_ms;
    r.expires = ago(created_ms) + lifetime_;
    r.last_active = ago(std::max(last_active_ms, created_ms));
    if (r.expires <= now || r.last_active + idle_ <= now || classes_.count(code) || classes_.size() >= max_) return false;
    classes_[code] = r;
    return true;
}

void ClassRegistry::set_hooks(std::function<void(const ClassRecord&)> on_create,
                              std::function<void(const std::string&)> on_end) {
    std::lock_guard<std::mutex> lock(mutex_);
    on_create_ = std::move(on_create);
    on_end_ = std::move(on_end);
}

}  // namespace hooke::server
