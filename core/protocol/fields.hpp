#pragma once
/// Validation helpers for protocol messages: every failure names the JSON pointer of the field.
#include <cmath>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "scenes/json_reader.hpp"

namespace hooke::protocol {

/// A rejected message: error code (docs/protocol.md), pointer into the message and the reason.
struct MessageError : std::runtime_error {
    MessageError(std::string code_, std::string pointer_, const std::string& reason)
        : std::runtime_error(pointer_ + ": " + reason), code(std::move(code_)), pointer(std::move(pointer_)) {}
    std::string code;
    std::string pointer;
    nlohmann::json issues = nlohmann::json::array();  ///< every {pointer, message} the core found
};

/// Escape one key for a JSON pointer (RFC 6901), as the scene parser does.
inline std::string pointer_key(std::string_view key) { return detail::pointer_escape(std::string(key)); }

/// A value as JSON text, cut to 60 characters so an error never echoes a huge message.
inline std::string short_dump(const nlohmann::json& v) {
    std::string s = v.dump();
    if (s.size() > 60) s = s.substr(0, 57) + "...";
    return s;
}

/// Every key of `msg` must be in `allowed` (unknown fields are errors, as in the scene format).
inline void check_fields(const nlohmann::json& msg, std::initializer_list<const char*> allowed) {
    for (auto it = msg.begin(); it != msg.end(); ++it) {
        bool ok = false;
        for (const char* a : allowed) ok = ok || it.key() == a;
        if (!ok) throw MessageError("invalid", "/" + pointer_key(it.key()), "unknown field");
    }
}

/// A finite number in [lo, hi]; `fallback` when absent (absent and no fallback: an error).
inline double get_number(const nlohmann::json& msg, const char* key, double lo, double hi,
                         std::optional<double> fallback = std::nullopt) {
    const std::string ptr = std::string("/") + key;
    auto it = msg.find(key);
    if (it == msg.end()) {
        if (fallback) return *fallback;
        throw MessageError("invalid", ptr, "required");
    }
    if (!it->is_number()) throw MessageError("invalid", ptr, "must be a number, got " + short_dump(*it));
    const double x = it->get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "must be in [%g, %g], got %s", lo, hi, short_dump(*it).c_str());
        throw MessageError("invalid", ptr, buf);
    }
    return x;
}

/// An integer in [lo, hi]; `fallback` when absent.
inline long long get_integer(const nlohmann::json& msg, const char* key, long long lo, long long hi,
                             std::optional<long long> fallback = std::nullopt) {
    const std::string ptr = std::string("/") + key;
    auto it = msg.find(key);
    if (it == msg.end()) {
        if (fallback) return *fallback;
        throw MessageError("invalid", ptr, "required");
    }
    if (!it->is_number_integer())
        throw MessageError("invalid", ptr, "must be an integer, got " + short_dump(*it));
    if (it->is_number_unsigned() && it->get<unsigned long long>() > static_cast<unsigned long long>(hi))
        throw MessageError("invalid", ptr, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                               "], got " + short_dump(*it));
    const long long x = it->get<long long>();
    if (x < lo || x > hi)
        throw MessageError("invalid", ptr, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                               "], got " + short_dump(*it));
    return x;
}

inline bool get_bool(const nlohmann::json& msg, const char* key, bool fallback) {
    auto it = msg.find(key);
    if (it == msg.end()) return fallback;
    if (!it->is_boolean())
        throw MessageError("invalid", std::string("/") + key, "must be true or false, got " + short_dump(*it));
    return it->get<bool>();
}

/// A string of 1..max_len characters; `fallback` when absent.
inline std::string get_string(const nlohmann::json& msg, const char* key, std::size_t max_len,
                              std::optional<std::string> fallback = std::nullopt) {
    const std::string ptr = std::string("/") + key;
    auto it = msg.find(key);
    if (it == msg.end()) {
        if (fallback) return *fallback;
        throw MessageError("invalid", ptr, "required");
    }
    if (!it->is_string()) throw MessageError("invalid", ptr, "must be a string, got " + short_dump(*it));
    std::string s = it->get<std::string>();
    if (s.empty() || s.size() > max_len)
        throw MessageError("invalid", ptr, "must have 1 to " + std::to_string(max_len) + " characters");
    return s;
}

}  // namespace hooke::protocol
