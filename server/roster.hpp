#pragma once
/// Students' display names and the roster event a teacher receives (docs/protocol.md "Classes").
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "classes.hpp"

namespace hooke::server {

/// Longest display name [characters (code points)].
inline constexpr std::size_t max_name_chars = 32;

/// Check a display name: 1 to 32 characters of valid UTF-8 after trimming spaces; letters and
/// digits of any script, spaces (single, inside), and - ' . _; no markup characters (< > & " `),
/// no control, format or bidirectional-override characters. Returns the error message (naming
/// what is wrong), or nullopt when the name is fine; `name` is trimmed in place.
std::optional<std::string> validate_display_name(std::string& name);

/// {"type":"roster","code","mode","students":[{"name","connected","joined_ms","last_seen_ms","exploring"}]}
nlohmann::json roster_event(const std::string& code, const std::string& mode, const ClassRoster& roster,
                            const std::function<bool(const std::string&)>& exploring);

}  // namespace hooke::server
