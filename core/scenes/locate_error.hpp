#pragma once
/// Where in a JSON text the parser gave up, as a JSON pointer ("/particles/1/x/0"), so that
/// syntax errors and overflowing numbers (1e400) are reported like every other scene error.
#include <string>
#include <string_view>

namespace hooke::detail {

/// Pointer to the value being read when parsing `text` failed, and the parser's message.
/// Returns false when the text parses.
bool locate_json_error(std::string_view text, std::string& pointer, std::string& message);

}  // namespace hooke::detail
