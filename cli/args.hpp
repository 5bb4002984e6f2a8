#pragma once
/// Command-line parsing for `hooke`: positional arguments and --key value options, with errors
/// that name the option ("--dt expects a number > 0, got 'abc'").
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hooke::cli {

/// A usage error: printed as one line, exit code 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Args {
public:
    /// `flags` take no value; `repeatable` may appear several times; every other --key takes one value.
    Args(int argc, char** argv, int first, std::vector<std::string> known, std::vector<std::string> flags = {},
         std::vector<std::string> repeatable = {});
    const std::vector<std::string>& positional() const { return positional_; }
    std::string positional(std::size_t i, const char* what) const;
    bool flag(const std::string& key) const;
    std::optional<std::string> value(const std::string& key) const;
    std::vector<std::string> values(const std::string& key) const;
    /// A number option: finite, and > 0 when `positive`.
    std::optional<double> number(const std::string& key, bool positive = true) const;
    std::optional<long long> integer(const std::string& key, long long min_value) const;
    /// Every --key value pair in order (for `generate`).
    const std::vector<std::pair<std::string, std::string>>& pairs() const { return pairs_; }

private:
    std::vector<std::string> positional_;
    std::vector<std::pair<std::string, std::string>> pairs_;
    std::vector<std::string> flags_set_;
};

/// Read a whole file; throws std::runtime_error("cannot read FILE: reason").
std::string read_file(const std::string& path);

}  // namespace hooke::cli
