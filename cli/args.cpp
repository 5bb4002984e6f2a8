#include "args.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hooke/compute.hpp"

namespace hooke::cli {

Args::Args(int argc, char** argv, int first, std::vector<std::string> options, std::vector<std::string> flags,
           std::vector<std::string> repeatable) {
    CLI::App app;
    app.set_help_flag();
    app.allow_extras();  // unknown options are reported below, by name
    bool help = false;
    app.add_flag("-h,--help", help);
    app.add_option("positional", positional_);
    std::optional<std::string> threads, force_path;
    std::map<std::string, std::string> single;
    std::map<std::string, CLI::Option*> registered;
    for (const auto& key : options) registered[key] = app.add_option("--" + key, single[key]);
    for (const auto& key : repeatable)
        registered[key] = app.add_option("--" + key, values_[key])->expected(1)->take_all();
    std::map<std::string, bool> flag_set;
    for (const auto& key : flags) app.add_flag("--" + key, flag_set[key]);
    app.add_option("--threads", threads);
    app.add_option("--force-path", force_path);
    std::vector<std::string> args(argv + first, argv + argc);
    std::reverse(args.begin(), args.end());  // CLI11 takes its arguments from the back
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        // CLI11's texts: "--dt: 1 required TEXT missing", "--dt: At Most 1 required but received 2"
        const std::string what = e.what();
        if (what.find("missing") != std::string::npos) throw UsageError(what.substr(0, what.find(':')) + ": missing value");
        if (what.find("At Most") != std::string::npos || what.find("At most") != std::string::npos)
            throw UsageError(what.substr(0, what.find(':')) + " given twice");
        throw UsageError(what);
    }
    if (help) throw HelpRequested{};
    for (const auto& extra : app.remaining()) {
        if (extra.size() > 1 && extra[0] == '-') {
            const std::string name = extra.substr(0, extra.find('='));
            throw UsageError("unknown option " + name);
        }
        throw UsageError("unexpected argument '" + extra + "'");
    }
    for (const auto& key : options)
        if (registered[key]->count() > 0) {
            values_[key] = {single[key]};
            option_order_.push_back(key);
        }
    for (const auto& [key, set] : flag_set)
        if (set) flags_set_.push_back(key);
    apply_compute_options(threads, force_path);
}

std::string Args::positional(std::size_t i, const char* what) const {
    if (i >= positional_.size()) throw UsageError(std::string("missing ") + what);
    return positional_[i];
}

bool Args::flag(const std::string& key) const { return std::find(flags_set_.begin(), flags_set_.end(), key) != flags_set_.end(); }

std::optional<std::string> Args::value(const std::string& key) const {
    const auto it = values_.find(key);
    if (it == values_.end() || it->second.empty()) return std::nullopt;
    return it->second.front();
}

std::vector<std::string> Args::values(const std::string& key) const {
    const auto it = values_.find(key);
    return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::vector<std::pair<std::string, std::string>> Args::pairs() const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& key : option_order_) out.emplace_back(key, *value(key));
    return out;
}

std::optional<double> Args::number(const std::string& key, bool positive) const {
    auto v = value(key);
    if (!v) return std::nullopt;
    std::size_t used = 0;
    double x = 0;
    try {
        x = std::stod(*v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != v->size() || !std::isfinite(x) || (positive && !(x > 0)))
        throw UsageError("--" + key + " expects a " + (positive ? "number > 0" : "finite number") + ", got '" + *v + "'");
    return x;
}

std::optional<long long> Args::integer(const std::string& key, long long min_value) const {
    auto v = value(key);
    if (!v) return std::nullopt;
    std::size_t used = 0;
    long long x = 0;
    try {
        x = std::stoll(*v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != v->size() || x < min_value)
        throw UsageError("--" + key + " expects an integer >= " + std::to_string(min_value) + ", got '" + *v + "'");
    return x;
}

void apply_compute_options(const std::optional<std::string>& threads, const std::optional<std::string>& force_path) {
    if (threads) {
        const std::string& v = *threads;
        if (v == "auto") {
            set_threads(0);
        } else {
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end != '\0' || n < 1 || n > 256)
                throw UsageError("--threads: expected a thread count from 1 to 256 or 'auto', got '" + v + "'");
            set_threads(unsigned(n));
        }
    }
    if (force_path && !set_force_path(*force_path)) {
        std::string known = "auto";
        for (const auto& p : force_paths()) known += ", " + p;
        throw UsageError("--force-path: '" + *force_path + "' is not available here (available: " + known + ")");
    }
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw std::runtime_error("cannot read " + path);
    return s.str();
}

}  // namespace hooke::cli
