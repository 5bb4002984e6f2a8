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
/// DNS-rebinding guard: the Host header must name this server: an IP address literal, localhost,
/// a --server-name, or the host of an --allow-origin entry. A page served from an attacker's
/// name that was re-pointed at this machine carries that name in Host and is refused.
bool host_allowed(std::string_view host_header, const std::vector<std::string>& server_names,
                  const std::vector<std::string>& allow_origins);

}  // namespace hooke::server
