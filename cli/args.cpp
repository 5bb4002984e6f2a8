#include "args.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hooke::cli {

namespace {
bool contains(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }
}  // namespace

Args::Args(int argc, char** argv, int first, std::vector<std::string> known, std::vector<std::string> flags,
           std::vector<std::string> repeatable) {
    for (int i = first; i < argc; ++i) {
        std::string a = argv[i];
        if (a.size() > 2 && a.rfind("--", 0) == 0) {
            std::string key = a.substr(2), val;
            const auto eq = key.find('=');
            const bool inline_value = eq != std::string::npos;
            if (inline_value) {
                val = key.substr(eq + 1);
                key = key.substr(0, eq);
            }
            if (!known.empty() && !contains(known, key) && !contains(flags, key) && !contains(repeatable, key))
                throw UsageError("unknown option --" + key);
            if (contains(flags, key)) {
                if (inline_value) throw UsageError("--" + key + " takes no value");
                flags_set_.push_back(key);
                continue;
            }
            if (!inline_value) {
                if (i + 1 >= argc) throw UsageError("--" + key + " needs a value");
                val = argv[++i];
            }
            if (!contains(repeatable, key))
                for (const auto& p : pairs_)
                    if (p.first == key) throw UsageError("--" + key + " given twice");
            pairs_.emplace_back(key, val);
        } else {
            positional_.push_back(a);
        }
    }
}

std::string Args::positional(std::size_t i, const char* what) const {
    if (i >= positional_.size()) throw UsageError(std::string("missing ") + what);
    return positional_[i];
}

bool Args::flag(const std::string& key) const { return contains(flags_set_, key); }

std::optional<std::string> Args::value(const std::string& key) const {
    for (const auto& p : pairs_)
        if (p.first == key) return p.second;
    return std::nullopt;
}

std::vector<std::string> Args::values(const std::string& key) const {
    std::vector<std::string> out;
    for (const auto& p : pairs_)
        if (p.first == key) out.push_back(p.second);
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

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path + ": " + std::strerror(errno));
    std::ostringstream s;
    s << in.rdbuf();
    if (in.bad()) throw std::runtime_error("cannot read " + path);
    return s.str();
}

}  // namespace hooke::cli
