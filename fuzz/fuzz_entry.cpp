// libFuzzer harness: the two network entry points. The first byte picks one:
//  'H': an HTTP request head through the front's check_request_head (framing, encodings, ranges);
//       a forwarded head must end in one blank line, carry "Connection: close" and our peer header
//       exactly once, and declare at most the body limit.
//  else: a WebSocket message (or HTTP body) through parse_json_guarded, as the hub does; a parsed
//       document must be within the depth limit, and an over-long text must be too_large.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "hooke/json_guard.hpp"
#include "http_head.hpp"

namespace {
std::size_t count(std::string_view s, std::string_view needle) {
    std::size_t n = 0;
    for (std::size_t p = s.find(needle); p != std::string_view::npos; p = s.find(needle, p + 1)) ++n;
    return n;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::string_view all(reinterpret_cast<const char*>(data) + 1, size - 1);
    if (data[0] == 'H') {
        constexpr std::size_t max_body = 4096;
        const auto h = hooke::server::check_request_head(all, max_body, "10.0.0.7", "X-Hooke-Peer");
        if (h.status == 0) {
            const std::string_view f = h.forwarded;
            if (f.size() < 4 || f.substr(f.size() - 4) != "\r\n\r\n") __builtin_trap();
            if (count(f, "\r\n\r\n") != 1) __builtin_trap();
            if (count(f, "\r\nX-Hooke-Peer: 10.0.0.7\r\n") != 1) __builtin_trap();
            if (count(f, "\r\nConnection: close\r\n") != 1) __builtin_trap();
            if (h.body_length > max_body || (h.chunked && h.body_length != 0)) __builtin_trap();
        } else if (h.status < 400 || h.code.empty() || h.message.empty()) {
            __builtin_trap();
        }
        return 0;
    }
    constexpr std::size_t max_bytes = 2048;
    try {
        const nlohmann::json doc = hooke::parse_json_guarded(all, max_bytes);
        if (all.size() > max_bytes || hooke::json_depth(doc) > hooke::json_max_depth) __builtin_trap();
        (void)doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);  // recursive: must be safe
    } catch (const hooke::JsonInputError& e) {
        if ((all.size() > max_bytes) != (e.code == "too_large")) __builtin_trap();
    }
    return 0;
}
