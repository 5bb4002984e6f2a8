#pragma once
/// Classes (POST /api/classes): a short join code for students and a secret teacher token.
/// Shared by the HTTP threads (create) and the WebSocket thread (check), so it is locked.
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace hooke::server {

/// One student of a class's roster: a display name (no account) checked by
/// validate_display_name (server/roster.cpp).
struct RosterEntry {
    std::string name;
    bool connected = false;
    std::int64_t joined_ms = 0;     ///< first join [ms since epoch]
    std::int64_t last_seen_ms = 0;  ///< last join or disconnect [ms since epoch]
};

/// The students of one class, in order of first join (server/roster.cpp).
struct ClassRoster {
    std::vector<RosterEntry> students;
    RosterEntry* find(const std::string& name);
    /// Add or reconnect `name`; when the roster holds `max_entries`, the longest-disconnected
    /// student is forgotten first. Returns the entry.
    RosterEntry& connect(const std::string& name, std::int64_t now_ms, std::size_t max_entries);
    void disconnect(const std::string& name, std::int64_t now_ms);
    std::size_t connected_count() const;
};

struct ClassRecord {
    std::string code;    ///< 6 characters, e.g. "K7QF2M" (no 0/O/1/I)
    std::string token;   ///< 64 hex digits from getrandom; never logged; only in create()'s result
    std::string token_hash;  ///< SHA-256 of the token: all the registry (and the class store) keeps
    long long created_ms = 0;  ///< system clock [ms since the epoch], for the class store
    std::chrono::steady_clock::time_point expires;
    std::chrono::steady_clock::time_point last_active;  ///< last time a client was connected
};

class ClassRegistry {
public:
    /// A class ends `lifetime_hours` after creation, or `idle_minutes` after its last client left
    /// (a class nobody ever joined counts from its creation).
    ClassRegistry(std::size_t max_classes, double lifetime_hours, double idle_minutes = 30);
    /// A new class, or nullopt when `max_classes` are alive.
    std::optional<ClassRecord> create();
    enum class Check { ok, unknown, forbidden };
    /// Is this the teacher token of that class? (constant-time comparison)
    Check check_teacher(const std::string& code, const std::string& token);
    bool exists(const std::string& code);
    /// A client is connected to the class now (resets its idle clock).
    void touch(const std::string& code);
    /// End a class with its teacher token (constant-time); Check::ok when it was ended.
    Check end(const std::string& code, const std::string& token);
    std::size_t size();
    /// A class read back from the class store (created_ms, last active at `last_active_ms`, both
    /// system clock): false when it has expired meanwhile (or the code is taken).
    bool restore(const std::string& code, const std::string& token_hash, long long created_ms, long long last_active_ms);
    /// Called (under the registry's lock) for every new class, and for every class that ended or
    /// expired: the class store's hooks.
    void set_hooks(std::function<void(const ClassRecord&)> on_create, std::function<void(const std::string&)> on_end);
    /// Join codes are case-insensitive: "k7qf2m" -> "K7QF2M".
    static std::string normalise(const std::string& code);

private:
    void expire_locked();
    std::mutex mutex_;
    std::map<std::string, ClassRecord> classes_;
    std::size_t max_;
    std::chrono::steady_clock::duration lifetime_;
    std::chrono::steady_clock::duration idle_;
    std::function<void(const ClassRecord&)> on_create_;
    std::function<void(const std::string&)> on_end_;
};

}  // namespace hooke::server
