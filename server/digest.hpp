#pragma once
/// SHA-256 (OpenSSL's libcrypto): what the server keeps of a secret token instead of the token.
#include <string>
#include <string_view>

namespace hooke::server {

/// SHA-256 of `data` as 64 lowercase hex digits.
std::string sha256_hex(std::string_view data);
/// True for 64 lowercase hex digits (a stored token hash).
bool is_sha256_hex(std::string_view s);

}  // namespace hooke::server
