// parse_json_guarded: a first pass with nlohmann's SAX parser (iterative, builds nothing) checks the
// syntax and refuses to open a container beyond the depth limit; only a text that passed is then
// parsed into a document, so no document is built past the limit. Both passes take linear time.
// (nlohmann's parser with a callback, the obvious way to watch the depth, is quadratic in the
// length of an array of objects: every closing brace scans its parent for a discarded element.)
#include "hooke/json_guard.hpp"

#include <vector>

#include <nlohmann/json.hpp>

namespace hooke {

using nlohmann::json;

namespace {

/// The syntax and depth check: every SAX event is accepted except a container opened past
/// `max_depth`, and the first syntax error is kept with the byte where it was found.
class DepthCheck {
public:
    explicit DepthCheck(std::size_t max_depth) : max_depth_(max_depth) {}
    bool null() { return true; }
    bool boolean(bool) { return true; }
    bool number_integer(json::number_integer_t) { return true; }
    bool number_unsigned(json::number_unsigned_t) { return true; }
    bool number_float(json::number_float_t, const json::string_t&) { return true; }
    bool string(json::string_t&) { return true; }
    bool binary(json::binary_t&) { return true; }
    bool key(json::string_t&) { return true; }
    bool start_object(std::size_t) { return open(); }
    bool start_array(std::size_t) { return open(); }
    bool end_object() { return close(); }
    bool end_array() { return close(); }
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) {
        // The message as the DOM parser's exception gives it; the byte of a syntax error (an
        // out-of-range number such as 1e400 is not one: offset 0, as before).
        error = e.what();
        const auto* pe = dynamic_cast<const json::parse_error*>(&e);
        error_byte = pe ? pe->byte : 0;
        return false;
    }

    bool too_deep = false;
    std::string error;           ///< what() of the syntax error, empty when there was none
    std::size_t error_byte = 0;  ///< where it was found [bytes]

private:
    bool open() {
        if (++open_ > max_depth_) {
            too_deep = true;
            return false;
        }
        return true;
    }
    bool close() {
        --open_;
        return true;
    }
    std::size_t max_depth_;
    std::size_t open_ = 0;  ///< containers currently open
};

}  // namespace

json parse_json_guarded(std::string_view text, std::size_t max_bytes, std::size_t max_depth) {
    if (max_bytes != json_no_size_limit && text.size() > max_bytes)
        throw JsonInputError("too_large",
                             "JSON text of " + std::to_string(text.size()) + " bytes exceeds the limit of " +
                                 std::to_string(max_bytes) + " bytes",
                             0);
    DepthCheck check(max_depth);
    if (!json::sax_parse(text.begin(), text.end(), &check)) {
        if (check.too_deep)
            throw JsonInputError("too_deep",
                                 "JSON nested deeper than " + std::to_string(max_depth) + " levels of arrays and objects",
                                 0);
        std::string m = check.error;
        if (auto close = m.find("] "); m.rfind("[json.exception.", 0) == 0 && close != std::string::npos)
            m = m.substr(close + 2);
        throw JsonInputError("bad_json", "not valid JSON: " + m, check.error_byte);
    }
    return json::parse(text.begin(), text.end());
}

std::size_t json_depth(const json& doc) {
    // Iterative: the document may come from code that did not use the guard.
    std::size_t deepest = 0;
    std::vector<std::pair<const json*, std::size_t>> stack{{&doc, 0}};
    while (!stack.empty()) {
        auto [v, d] = stack.back();
        stack.pop_back();
        if (!v->is_structured()) {
            deepest = std::max(deepest, d);
            continue;
        }
        deepest = std::max(deepest, d + 1);
        for (const json& child : *v) stack.emplace_back(&child, d + 1);
    }
    return deepest;
}

}  // namespace hooke
