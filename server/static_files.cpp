#include "static_files.hpp"

#include <algorithm>
#include <cctype>
#include <map>

namespace hooke::server {

namespace fs = std::filesystem;

std::string mime_type(std::string_view path) {
    static const std::map<std::string, std::string> types = {
        {".html", "text/html; charset=utf-8"}, {".htm", "text/html; charset=utf-8"},
        {".js", "text/javascript; charset=utf-8"}, {".mjs", "text/javascript; charset=utf-8"},
        {".css", "text/css; charset=utf-8"}, {".json", "application/json"}, {".map", "application/json"},
        {".wasm", "application/wasm"}, {".svg", "image/svg+xml"}, {".png", "image/png"},
        {".jpg", "image/jpeg"}, {".jpeg", "image/jpeg"}, {".gif", "image/gif"}, {".ico", "image/x-icon"},
        {".webp", "image/webp"}, {".txt", "text/plain; charset=utf-8"}, {".md", "text/markdown; charset=utf-8"},
        {".csv", "text/csv; charset=utf-8"}, {".woff", "font/woff"}, {".woff2", "font/woff2"},
        {".ttf", "font/ttf"}, {".webmanifest", "application/manifest+json"}};
    const std::size_t dot = path.rfind('.');
    const std::size_t slash = path.rfind('/');
    if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash))
        return "application/octet-stream";
    std::string ext(path.substr(dot));
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    auto it = types.find(ext);
    return it == types.end() ? "application/octet-stream" : it->second;
}

bool suspicious_target(std::string_view t) {
    std::string lower(t.substr(0, t.find('?')));
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    for (const char* bad : {"%2e", "%2f", "%5c", "%00", "%25", "\\", "%c0%ae", "%c0%af"})
        if (lower.find(bad) != std::string::npos) return true;
    return false;
}

StaticResult resolve_static(const fs::path& root, std::string_view request_path, fs::path& out) {
    if (request_path.empty() || request_path.front() != '/') return StaticResult::refused;
    if (request_path.find('\0') != std::string_view::npos || request_path.find('\\') != std::string_view::npos)
        return StaticResult::refused;
    fs::path rel;
    std::size_t pos = 1;
    while (pos <= request_path.size()) {
        std::size_t end = request_path.find('/', pos);
        if (end == std::string_view::npos) end = request_path.size();
        const std::string_view seg = request_path.substr(pos, end - pos);
        if (seg == "." || seg == "..") return StaticResult::refused;
        if (!seg.empty()) rel /= std::string(seg);
        pos = end + 1;
    }
    std::error_code ec;
    const fs::path real_root = fs::canonical(root, ec);
    if (ec) return StaticResult::not_found;
    fs::path candidate = real_root / rel;
    if (fs::is_directory(candidate, ec)) candidate /= "index.html";
    const fs::path real = fs::canonical(candidate, ec);
    if (ec) return StaticResult::not_found;
    // The real path must lie inside the real root (a symlink out of the root is refused).
    auto r = real_root.begin();
    auto c = real.begin();
    for (; r != real_root.end(); ++r, ++c)
        if (c == real.end() || *r != *c) return StaticResult::refused;
    if (!fs::is_regular_file(real, ec)) return StaticResult::not_found;
    out = real;
    return StaticResult::ok;
}

}  // namespace hooke::server
