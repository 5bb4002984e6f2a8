// Display names and the class roster.
#include "roster.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>

namespace hooke::server {

namespace {
/// Decode one UTF-8 code point at s[i]; advances i. Returns -1 for an invalid sequence
/// (overlong, surrogate, above U+10FFFF, truncated).
long next_code_point(const std::string& s, std::size_t& i) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = b(i);
    std::size_t len = 0;
    long cp = 0, min = 0;
    if (c < 0x80) { ++i; return c; }
    if ((c & 0xE0) == 0xC0) { len = 2; cp = c & 0x1F; min = 0x80; }
    else if ((c & 0xF0) == 0xE0) { len = 3; cp = c & 0x0F; min = 0x800; }
    else if ((c & 0xF8) == 0xF0) { len = 4; cp = c & 0x07; min = 0x10000; }
    else return -1;
    if (i + len > s.size()) return -1;
    for (std::size_t k = 1; k < len; ++k) {
        if ((b(i + k) & 0xC0) != 0x80) return -1;
        cp = (cp << 6) | (b(i + k) & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return -1;
    i += len;
    return cp;
}

/// Code points a name may not hold beyond ASCII: C1 controls, no-break and zero-width spaces,
/// bidirectional marks and overrides, the line/paragraph separators, BOM, specials, private use.
bool refused_non_ascii(long cp) {
    return (cp >= 0x80 && cp <= 0xA0) || cp == 0xAD || (cp >= 0x2000 && cp <= 0x200F) ||
           (cp >= 0x2028 && cp <= 0x202F) || (cp >= 0x205F && cp <= 0x206F) || cp == 0x3000 || cp == 0xFEFF ||
           (cp >= 0xFFF0 && cp <= 0xFFFF) || (cp >= 0xE000 && cp <= 0xF8FF) || cp >= 0xF0000 || cp == 0x034F ||
           (cp >= 0x180B && cp <= 0x180E) || (cp >= 0xFE00 && cp <= 0xFE0F);
}
}  // namespace

std::optional<std::string> validate_display_name(std::string& name) {
    if (name.size() > 4 * max_name_chars + 64) return "/name: longer than " + std::to_string(max_name_chars) + " characters";
    const auto first = name.find_first_not_of(' ');
    if (first == std::string::npos) return std::string("/name: required, 1 to ") + std::to_string(max_name_chars) + " characters";
    name = name.substr(first, name.find_last_not_of(' ') - first + 1);
    std::size_t i = 0, chars = 0;
    bool last_space = false;
    while (i < name.size()) {
        const std::size_t at = i;
        const long cp = next_code_point(name, i);
        if (cp < 0) return "/name: not valid UTF-8 at byte " + std::to_string(at);
        ++chars;
        if (cp < 0x80) {
            const char c = static_cast<char>(cp);
            const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == ' ' || c == '-' || c == '\'' || c == '.' || c == '_';
            if (!ok)
                return "/name: character " + std::to_string(chars) + (cp < 0x20 || cp == 0x7F ? std::string(" (a control character)") : " '" + std::string(1, c) + "'") +
                       " is not allowed; use letters, digits, spaces and - ' . _";
            if (c == ' ' && last_space) return "/name: two spaces in a row at character " + std::to_string(chars);
            last_space = c == ' ';
        } else {
            if (refused_non_ascii(cp)) return "/name: character " + std::to_string(chars) + " (U+" + [&] {
                char buf[16];
                std::snprintf(buf, sizeof buf, "%04lX", cp);
                return std::string(buf);
            }() + ") is not allowed (invisible, control or formatting character)";
            last_space = false;
        }
    }
    if (chars > max_name_chars) return "/name: " + std::to_string(chars) + " characters, at most " + std::to_string(max_name_chars);
    return std::nullopt;
}

RosterEntry* ClassRoster::find(const std::string& name) {
    for (auto& s : students)
        if (s.name == name) return &s;
    return nullptr;
}

RosterEntry& ClassRoster::connect(const std::string& name, std::int64_t now_ms, std::size_t max_entries) {
    if (RosterEntry* e = find(name)) {
        e->connected = true;
        e->last_seen_ms = now_ms;
        return *e;
    }
    while (!students.empty() && students.size() >= std::max<std::size_t>(1, max_entries)) {
        // Forget the longest-disconnected student (the activity log keeps their history).
        auto oldest = students.end();
        for (auto it = students.begin(); it != students.end(); ++it)
            if (!it->connected && (oldest == students.end() || it->last_seen_ms < oldest->last_seen_ms)) oldest = it;
        if (oldest == students.end()) break;
        students.erase(oldest);
    }
    students.push_back(RosterEntry{name, true, now_ms, now_ms});
    return students.back();
}

void ClassRoster::disconnect(const std::string& name, std::int64_t now_ms) {
    if (RosterEntry* e = find(name)) {
        e->connected = false;
        e->last_seen_ms = now_ms;
    }
}

std::size_t ClassRoster::connected_count() const {
    return static_cast<std::size_t>(std::count_if(students.begin(), students.end(), [](const RosterEntry& e) { return e.connected; }));
}

nlohmann::json roster_event(const std::string& code, const std::string& mode, const ClassRoster& roster,
                            const std::function<bool(const std::string&)>& exploring) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& s : roster.students)
        list.push_back({{"name", s.name}, {"connected", s.connected}, {"joined_ms", s.joined_ms},
                        {"last_seen_ms", s.last_seen_ms}, {"exploring", exploring(s.name)}});
    return {{"type", "roster"}, {"code", code}, {"mode", mode}, {"students", std::move(list)}};
}

}  // namespace hooke::server
