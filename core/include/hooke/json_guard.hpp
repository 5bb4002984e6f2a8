#pragma once
/// The one way untrusted JSON text enters hooke (WebSocket and wasm messages, HTTP bodies, scene
/// files, share links): a size limit checked before parsing and a nesting-depth limit enforced
/// while parsing, so no input can build a document deep enough to exhaust the stack of any later
/// recursive walk (dump, comparison, the scene reader).
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

namespace hooke {

/// Deepest nesting of arrays and objects accepted from outside (docs/server.md "Security").
inline constexpr std::size_t json_max_depth = 64;
/// No size limit (scene files read by the CLI).
inline constexpr std::size_t json_no_size_limit = static_cast<std::size_t>(-1);

/// Why a text was refused: `code` is "too_large", "too_deep" or "bad_json"; `offset` is the byte
/// where parsing stopped (0 for too_large).
class JsonInputError : public std::runtime_error {
public:
    JsonInputError(std::string code, std::string message, std::size_t offset)
        : std::runtime_error(std::move(message)), code(std::move(code)), offset(offset) {}
    std::string code;
    std::size_t offset;
};

/// Parse `text` with at most `max_bytes` bytes and `max_depth` levels of nesting (a scalar is
/// depth 0, `[]` depth 1). Throws JsonInputError; never builds a document beyond the limits.
nlohmann::json parse_json_guarded(std::string_view text, std::size_t max_bytes,
                                  std::size_t max_depth = json_max_depth);

/// The nesting depth of an already-built document, for values that arrive from other code.
std::size_t json_depth(const nlohmann::json& doc);

}  // namespace hooke
