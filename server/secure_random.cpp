#include "secure_random.hpp"

#include <sys/random.h>

#include <cerrno>
#include <stdexcept>
#include <vector>

namespace hooke::server {

namespace {
void fill_random(unsigned char* out, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
        const ssize_t r = getrandom(out + got, n - got, 0);
        if (r < 0) {
            if (errno == EINTR) continue;
            throw std::runtime_error("getrandom failed");
        }
        got += static_cast<std::size_t>(r);
    }
}
}  // namespace

std::string random_hex(std::size_t n) {
    std::vector<unsigned char> bytes(n);
    fill_random(bytes.data(), n);
    static const char digits[] = "0123456789abcdef";
    std::string s;
    s.reserve(2 * n);
    for (unsigned char b : bytes) {
        s += digits[b >> 4];
        s += digits[b & 15];
    }
    return s;
}

std::string random_code(std::size_t length, std::string_view alphabet) {
    if (alphabet.empty() || alphabet.size() > 256) throw std::invalid_argument("alphabet of 1..256 characters");
    // Reject bytes >= the largest multiple of the alphabet size, so every character is equally likely.
    const unsigned limit = 256u - (256u % static_cast<unsigned>(alphabet.size()));
    std::string s;
    while (s.size() < length) {
        unsigned char buf[32];
        fill_random(buf, sizeof buf);
        for (unsigned char b : buf)
            if (b < limit && s.size() < length) s += alphabet[b % alphabet.size()];
    }
    return s;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    volatile unsigned char diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) diff = diff | static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

}  // namespace hooke::server
