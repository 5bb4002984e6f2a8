#include "origin.hpp"

#include <algorithm>
#include <cctype>

namespace hooke::server {

namespace {
std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
    return out;
}
}  // namespace

std::string host_name_of(std::string_view s) {
    if (auto p = s.find("://"); p != std::string_view::npos) s = s.substr(p + 3);
    if (auto p = s.find('/'); p != std::string_view::npos) s = s.substr(0, p);
    if (!s.empty() && s.front() == '[') {
        auto close = s.find(']');
        return lower(close == std::string_view::npos ? s : s.substr(0, close + 1));
    }
    if (auto p = s.rfind(':'); p != std::string_view::npos) s = s.substr(0, p);
    return lower(s);
}

bool origin_allowed(std::string_view origin, std::string_view host_header, const std::vector<std::string>& allow) {
    if (origin.empty()) return true;
    const std::string o = lower(origin);
    for (const std::string& a : allow)
        if (a == "*" || lower(a) == o) return true;
    if (o == "null") return false;
    if (o.rfind("http://", 0) != 0 && o.rfind("https://", 0) != 0) return false;
    const std::string name = host_name_of(o);
    return !name.empty() && name == host_name_of(host_header);
}

}  // namespace hooke::server

namespace hooke::server {

namespace {
bool is_ipv4_literal(const std::string& s) {
    int parts = 0;
    std::size_t digits = 0;
    for (char ch : s) {
        if (ch == '.') {
            if (digits == 0) return false;
            ++parts;
            digits = 0;
        } else if (std::isdigit(static_cast<unsigned char>(ch)) && digits < 3) {
            ++digits;
        } else {
            return false;
        }
    }
    return parts == 3 && digits > 0;
}
}  // namespace

bool host_allowed(std::string_view host_header, const std::vector<std::string>& server_names,
                  const std::vector<std::string>& allow_origins) {
    const std::string name = host_name_of(host_header);
    if (name.empty()) return false;
    // An address literal cannot be re-pointed by DNS, and localhost never leaves the machine.
    if (name == "localhost" || is_ipv4_literal(name) || (name.front() == '[' && name.back() == ']')) return true;
    for (const std::string& n : server_names)
        if (host_name_of(n) == name) return true;
    for (const std::string& o : allow_origins)
        if (o != "*" && host_name_of(o) == name) return true;
    return false;
}

}  // namespace hooke::server
