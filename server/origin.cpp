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
