// A SAX handler that only tracks the path (object keys and array indices) to the current value;
// the parser reports its error through parse_error() with the path still in place.
#include "scenes/locate_error.hpp"

#include <vector>

#include <nlohmann/json.hpp>

#include "scenes/json_reader.hpp"

namespace hooke::detail {

namespace {

class PathTracker : public nlohmann::json_sax<nlohmann::json> {
public:
    std::string pointer() const {
        std::string p;
        for (const auto& f : stack_) {
            p += '/';
            p += f.is_array ? std::to_string(f.index) : pointer_escape(f.key);
        }
        return p;
    }
    std::string error;

    bool null() override { return value(); }
    bool boolean(bool) override { return value(); }
    bool number_integer(number_integer_t) override { return value(); }
    bool number_unsigned(number_unsigned_t) override { return value(); }
    bool number_float(number_float_t, const string_t&) override { return value(); }
    bool string(string_t&) override { return value(); }
    bool binary(binary_t&) override { return value(); }
    bool start_object(std::size_t) override {
        stack_.push_back({false, 0, {}});
        return true;
    }
    bool key(string_t& k) override {
        stack_.back().key = k;
        return true;
    }
    bool end_object() override { return leave(); }
    bool start_array(std::size_t) override {
        stack_.push_back({true, 0, {}});
        return true;
    }
    bool end_array() override { return leave(); }
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& ex) override {
        error = ex.what();
        return false;
    }

private:
    struct Frame {
        bool is_array;
        std::size_t index;
        std::string key;
    };
    std::vector<Frame> stack_;

    // In an array the index names the element being read; it advances after each element.
    bool value() {
        if (!stack_.empty() && stack_.back().is_array) ++stack_.back().index;
        return true;
    }
    bool leave() {
        stack_.pop_back();
        return value();
    }
};

}  // namespace

bool locate_json_error(std::string_view text, std::string& pointer, std::string& message) {
    PathTracker t;
    const bool ok = nlohmann::json::sax_parse(text.begin(), text.end(), &t, nlohmann::json::input_format_t::json, true);
    if (ok) return false;
    pointer = t.pointer();
    message = t.error;
    return true;
}

}  // namespace hooke::detail
