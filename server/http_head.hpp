#pragma once
/// The HTTP front's check of a request head (pure: no sockets, so it is unit-tested and fuzzed).
#include <cstddef>
#include <string>
#include <string_view>

namespace hooke::server {

struct HeadCheck {
    int status = 0;            ///< 0: forward; else answer with this status and close
    std::string code;          ///< error code of the JSON answer
    std::string message;       ///< what was wrong
    bool healthz = false;      ///< GET /healthz: the front answers it itself
    bool chunked = false;      ///< body framed by Transfer-Encoding: chunked
    std::size_t body_length = 0;  ///< Content-Length (0 when absent)
    std::string forwarded;     ///< head to send upstream (ends with an empty line)
};

/// `head` is everything before the blank line (request line and header lines, CRLF separated).
/// Refuses (400) malformed lines, HTTP versions other than 1.0/1.1, repeated or non-numeric
/// Content-Length, Content-Length with Transfer-Encoding, any Transfer-Encoding but one
/// "chunked"; 413 for a Content-Length over `max_body`; 415 for a Content-Encoding other than
/// identity; 416 for more than one range. The forwarded head drops Connection, Keep-Alive,
/// Proxy-Connection and any client-sent peer header, and adds "Connection: close" and
/// `peer_header_name: peer`.
HeadCheck check_request_head(std::string_view head, std::size_t max_body, const std::string& peer,
                             const char* peer_header_name);

}  // namespace hooke::server
