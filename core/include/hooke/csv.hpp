#pragma once
/// CSV rows written field by field: fields joined by commas, each row ended by a newline.
/// Numbers are printf %.{digits}g (17 digits round-trip a double); NaN is written "nan".
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

namespace hooke {

class CsvRow {
public:
    /// Starts a row at the end of `out`; end() closes it.
    explicit CsvRow(std::string& out) : out_(out) {}
    CsvRow& text(std::string_view s) {
        sep();
        out_ += s;
        return *this;
    }
    CsvRow& number(double x, int digits = 6) {
        sep();
        if (std::isnan(x)) {
            out_ += "nan";
            return *this;
        }
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.*g", digits, x);
        out_ += buf;
        return *this;
    }
    template <class Int>
    CsvRow& integer(Int n) {
        return text(std::to_string(n));
    }
    CsvRow& flag(bool b) { return text(b ? "1" : "0"); }
    void end() { out_ += '\n'; }

private:
    void sep() {
        if (!first_) out_ += ',';
        first_ = false;
    }
    std::string& out_;
    bool first_ = true;
};

}  // namespace hooke
