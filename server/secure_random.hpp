#pragma once
/// Secrets from the operating system's secure random source (getrandom(2)), and a
/// constant-time comparison so a token check does not leak how many leading characters matched.
#include <string>
#include <string_view>

namespace hooke::server {

/// `n` random bytes as 2n lowercase hex digits. Throws std::runtime_error if the OS source fails.
std::string random_hex(std::size_t n);
/// `length` characters drawn uniformly (rejection sampling) from `alphabet`.
std::string random_code(std::size_t length, std::string_view alphabet);
/// True when a == b; time depends only on the lengths, never on where they differ.
bool constant_time_equal(std::string_view a, std::string_view b);

}  // namespace hooke::server
