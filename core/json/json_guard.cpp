// parse_json_guarded: nlohmann's parser with a callback that refuses to open a container beyond
// the depth limit, so the document is never built past it (the parser itself is iterative).
#include "hooke/json_guard.hpp"

#include <vector>

#include <nlohmann/json.hpp>

namespace hooke {

using nlohmann::json;

namespace {
struct TooDeep {};
}  // namespace

json parse_json_guarded(std::string_view text, std::size_t max_bytes, std::size_t max_depth) {
    if (max_bytes != json_no_size_limit && text.size() > max_bytes)
        throw JsonInputError("too_large",
                             "JSON text of " + std::to_string(text.size()) + " bytes exceeds the limit of " +
                                 std::to_string(max_bytes) + " bytes",
                             0);
    std::size_t open = 0;  // containers currently open
    auto guard = [&](int, json::parse_event_t event, json&) {
        if (event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) {
            if (++open > max_depth) throw TooDeep{};
        } else if (event == json::parse_event_t::object_end || event == json::parse_event_t::array_end) {
            --open;
        }
        return true;
    };
    try {
        return json::parse(text.begin(), text.end(), guard, true);
    } catch (const TooDeep&) {
        throw JsonInputError("too_deep",
                             "JSON nested deeper than " + std::to_string(max_depth) + " levels of arrays and objects",
                             0);
    } catch (const json::exception& e) {  // parse_error, or out_of_range for a number like 1e400
        std::string m = e.what();
        if (auto close = m.find("] "); m.rfind("[json.exception.", 0) == 0 && close != std::string::npos)
            m = m.substr(close + 2);
        const auto* pe = dynamic_cast<const json::parse_error*>(&e);
        throw JsonInputError("bad_json", "not valid JSON: " + m, pe ? pe->byte : 0);
    }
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
