#include "http_head.hpp"

#include <cctype>
#include <vector>

namespace hooke::server {

namespace {
std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}
std::string trim(std::string_view s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string_view::npos) return {};
    return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}
HeadCheck refuse(int status, const char* code, std::string message) {
    HeadCheck h;
    h.status = status;
    h.code = code;
    h.message = std::move(message);
    return h;
}
}  // namespace

HeadCheck check_request_head(std::string_view head, std::size_t max_body, const std::string& peer,
                             const char* peer_header_name) {
    std::vector<std::string_view> lines;
    for (std::size_t p = 0; p <= head.size();) {
        auto e = head.find("\r\n", p);
        if (e == std::string_view::npos) e = head.size();
        lines.push_back(head.substr(p, e - p));
        p = e + 2;
    }
    const std::string_view request_line = lines.front();
    const auto sp1 = request_line.find(' '), sp2 = request_line.rfind(' ');
    if (sp1 == std::string_view::npos || sp1 == 0 || sp2 == sp1 || sp2 == sp1 + 1)
        return refuse(400, "bad_request", "malformed request line");
    for (char c : request_line)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return refuse(400, "bad_request", "control character in the request line");
    const std::string_view method = request_line.substr(0, sp1), target = request_line.substr(sp1 + 1, sp2 - sp1 - 1);
    const std::string_view version = request_line.substr(sp2 + 1);
    if (version != "HTTP/1.1" && version != "HTTP/1.0") return refuse(400, "bad_request", "only HTTP/1.0 and HTTP/1.1 are served");
    std::size_t n_cl = 0, n_te = 0;
    std::string cl, te;
    HeadCheck out;
    out.forwarded = std::string(request_line) + "\r\n";
    const std::string peer_lower = lower(peer_header_name);
    for (std::size_t i = 1; i < lines.size(); ++i) {
        const std::string_view line = lines[i];
        const auto colon = line.find(':');
        if (line.empty() || line[0] == ' ' || line[0] == '\t' || colon == std::string_view::npos || colon == 0)
            return refuse(400, "bad_request", "malformed header line " + std::to_string(i));
        const std::string name = lower(line.substr(0, colon)), value = trim(line.substr(colon + 1));
        if (name.find_first_of(" \t") != std::string::npos) return refuse(400, "bad_request", "whitespace in a header name");
        for (char c : line)
            if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || c == 0x7f)
                return refuse(400, "bad_request", "control character in header line " + std::to_string(i));
        if (name == "content-length") ++n_cl, cl = value;
        if (name == "transfer-encoding") ++n_te, te = lower(value);
        if (name == "content-encoding" && lower(value) != "identity")
            return refuse(415, "unsupported",
                          "compressed request bodies are not accepted (Content-Encoding: " + value.substr(0, 40) + ")");
        if (name == "range" && value.find(',') != std::string::npos)
            return refuse(416, "range", "multiple ranges are not served; ask for one range");
        if (name == "connection" || name == "keep-alive" || name == "proxy-connection" || name == peer_lower) continue;
        out.forwarded.append(line);
        out.forwarded += "\r\n";
    }
    if (n_cl > 1) return refuse(400, "bad_request", "more than one Content-Length header");
    if (n_cl == 1 && n_te > 0) return refuse(400, "bad_request", "Content-Length together with Transfer-Encoding");
    if (n_te > 1 || (n_te == 1 && te != "chunked"))
        return refuse(400, "bad_request", "Transfer-Encoding other than a single \"chunked\"");
    out.chunked = n_te == 1;
    if (n_cl == 1) {
        if (cl.empty() || cl.size() > 12 || cl.find_first_not_of("0123456789") != std::string::npos)
            return refuse(400, "bad_request", "Content-Length is not a number");
        out.body_length = std::stoull(cl);
        if (out.body_length > max_body)
            return refuse(413, "too_large",
                          "body of " + cl + " bytes exceeds the limit of " + std::to_string(max_body) + " bytes");
    }
    out.healthz = method == "GET" && (target == "/healthz" || target.rfind("/healthz?", 0) == 0);
    out.forwarded += "Connection: close\r\n";
    out.forwarded += std::string(peer_header_name) + ": " + peer + "\r\n\r\n";
    return out;
}

}  // namespace hooke::server
