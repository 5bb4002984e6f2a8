#pragma once
/// Command-line parsing for `hooke` on CLI11: positional arguments, --key value (or --key=value)
/// options, flags and repeatable options, with errors that name the option ("--dt expects a
/// number > 0, got 'abc'", "unknown option --bogus"). Every command also takes --threads and
/// --force-path (applied while parsing) and -h/--help.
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

/// -h or --help was given: the caller prints the command's usage and exits 0.
struct HelpRequested {};

class Args {
public:
    /// argv[first..]: `options` take one value each, `flags` none, `repeatable` one value each
    /// and may appear several times. Anything else starting with '-' is an unknown option.
    Args(int argc, char** argv, int first, std::vector<std::string> options, std::vector<std::string> flags = {},
         std::vector<std::string> repeatable = {});
    const std::vector<std::string>& positional() const { return positional_; }
    std::string positional(std::size_t i, const char* what) const;
    bool flag(const std::string& key) const;
    std::optional<std::string> value(const std::string& key) const;
    std::vector<std::string> values(const std::string& key) const;
    /// A number option: finite, and > 0 when `positive`.
    std::optional<double> number(const std::string& key, bool positive = true) const;
    std::optional<long long> integer(const std::string& key, long long min_value) const;
    /// Every option given with its value, in the order of `options` (for `generate`).
    std::vector<std::pair<std::string, std::string>> pairs() const;

private:
    std::vector<std::string> positional_;
    std::vector<std::string> option_order_;
    std::map<std::string, std::vector<std::string>> values_;
    std::vector<std::string> flags_set_;
};

/// The global options every command takes: --threads N|auto and --force-path NAME. Throws
/// UsageError naming the option when a value is not accepted.
void apply_compute_options(const std::optional<std::string>& threads, const std::optional<std::string>& force_path);

/// Read a whole file; throws std::runtime_error("cannot read FILE: reason").
std::string read_file(const std::string& path);

}  // namespace hooke::cli
