#pragma once
/// Classes: a short join code for students and a secret teacher token (issue 4 "POST /api/classes").
/// Shared by the HTTP threads (create) and the WebSocket thread (check), so it is locked.
#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace hooke::server {

struct ClassRecord {
    std::string code;    ///< 6 characters, e.g. "K7QF2M" (no 0/O/1/I)
    std::string token;   ///< 64 hex digits from getrandom; never logged
    std::chrono::steady_clock::time_point expires;
};

class ClassRegistry {
public:
    ClassRegistry(std::size_t max_classes, double lifetime_hours);
    /// A new class, or nullopt when `max_classes` are alive.
    std::optional<ClassRecord> create();
    enum class Check { ok, unknown, forbidden };
    /// Is this the teacher token of that class? (constant-time comparison)
    Check check_teacher(const std::string& code, const std::string& token);
    bool exists(const std::string& code);
    std::size_t size();
    /// Join codes are case-insensitive: "k7qf2m" -> "K7QF2M".
    static std::string normalise(const std::string& code);

private:
    void expire_locked();
    std::mutex mutex_;
    std::map<std::string, ClassRecord> classes_;
    std::size_t max_;
    std::chrono::steady_clock::duration lifetime_;
};

}  // namespace hooke::server
