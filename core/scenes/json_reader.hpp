#pragma once
/// Small helpers that read typed values out of nlohmann::json while collecting Issues with JSON
/// pointers, so one pass over a document reports every problem ("/springs/3/k: must be > 0, got -5").
#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hooke/scene.hpp"

namespace hooke::detail {

/// Formats a number the way errors show it: shortest round-trip-ish form (%.6g).
std::string fmt_num(double x);

class JsonReader {
public:
    std::vector<Issue> issues;

    void fail(const std::string& pointer, const std::string& message) { issues.push_back({pointer, message}); }

    /// Report every member of `obj` not in `allowed`.
    void only(const nlohmann::json& obj, const std::string& ptr, std::initializer_list<const char*> allowed);

    /// A finite number, or nullopt (with an issue) when present but not a finite number.
    bool number(const nlohmann::json& obj, const std::string& ptr, const char* key, double& out);
    bool boolean(const nlohmann::json& obj, const std::string& ptr, const char* key, bool& out);
    bool string(const nlohmann::json& obj, const std::string& ptr, const char* key, std::string& out);
    bool vec3(const nlohmann::json& obj, const std::string& ptr, const char* key, Vec3& out);

    /// Checks on a value already read; each adds an issue naming `pointer` on failure.
    void positive(const std::string& pointer, double x);
    void non_negative(const std::string& pointer, double x);
};

/// Escape a key for use inside a JSON pointer (RFC 6901: ~ -> ~0, / -> ~1).
std::string pointer_escape(const std::string& key);

}  // namespace hooke::detail
