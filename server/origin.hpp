#pragma once
/// WebSocket Origin policy: a browser page may open a session only from the same host name as
/// the one it connected to (any port: HTTP and WebSocket listen on different ports), or from an
/// origin the operator allowed (--allow-origin). Clients that send no Origin (not browsers) pass.
#include <string>
#include <string_view>
#include <vector>

namespace hooke::server {

/// Host name of "http://name:port" or of a Host header "name:port" (brackets kept for IPv6).
std::string host_name_of(std::string_view origin_or_host);
bool origin_allowed(std::string_view origin, std::string_view host_header,
                    const std::vector<std::string>& allow_list);

}  // namespace hooke::server
