#pragma once
// A class code: six characters from an alphabet without look-alikes (no I, O, 0, 1), as the
// server makes them (classes.cpp) and as the stores accept them back from disk.
#include <string>
#include <string_view>

namespace hooke::server {

inline constexpr std::string_view kClassCodeAlphabet = "ABCDEFGHJKLMNPQRSTUVWXYZ23456789";

/// True for a code the server could have made.
inline bool valid_class_code(const std::string& code) {
    if (code.size() != 6) return false;
    for (char c : code)
        if (kClassCodeAlphabet.find(c) == std::string_view::npos) return false;
    return true;
}

/// A code as it may be quoted in a log line: printable ASCII, at most 16 characters.
inline std::string printable_code(const std::string& s) {
    std::string out;
    for (char c : s.substr(0, 16)) out += (c >= 0x20 && c < 0x7f) ? c : '?';
    return out;
}

}  // namespace hooke::server
