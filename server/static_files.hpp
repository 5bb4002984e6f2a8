#pragma once
/// Static files of the web build: MIME types and a resolver that never leaves the web root.
#include <filesystem>
#include <string>
#include <string_view>

namespace hooke::server {

/// Content type by extension ("application/wasm" for .wasm; octet-stream when unknown).
std::string mime_type(std::string_view path);

enum class StaticResult { ok, not_found, refused };

/// Map a decoded request path ("/assets/app.js") to a regular file under `root`.
/// Refused: a "." or ".." segment, a backslash or NUL, or a file whose real path (symlinks
/// resolved) is outside the root. "/" and folders map to index.html.
StaticResult resolve_static(const std::filesystem::path& root, std::string_view request_path,
                            std::filesystem::path& out);

/// True when a raw request target (before percent-decoding) hides a traversal:
/// %2e%2e, %2f, %5c, %00 in any case, or double encodings such as %252e.
bool suspicious_target(std::string_view raw_target);

}  // namespace hooke::server
