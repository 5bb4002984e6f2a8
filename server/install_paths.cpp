#include "install_paths.hpp"

#include <fstream>
#include <stdexcept>
#include <system_error>

namespace hooke::server {

namespace fs = std::filesystem;

namespace {

/// The source folder recorded in the nearest CMakeCache.txt at or above `dir` (at most 4 levels).
fs::path build_tree_source(fs::path dir) {
    std::error_code ec;
    for (int level = 0; level < 4 && !dir.empty(); ++level) {
        const fs::path cache = dir / "CMakeCache.txt";
        if (fs::is_regular_file(cache, ec)) {
            std::ifstream in(cache);
            std::string line;
            const std::string key = "CMAKE_HOME_DIRECTORY:INTERNAL=";
            while (std::getline(in, line))
                if (line.rfind(key, 0) == 0) return fs::path(line.substr(key.size()));
            return {};
        }
        if (dir == dir.root_path()) break;
        dir = dir.parent_path();
    }
    return {};
}

}  // namespace

fs::path self_exe(const char* argv0) {
    std::error_code ec;
    fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec || p.empty()) p = fs::weakly_canonical(fs::absolute(argv0 ? argv0 : "", ec), ec);
    return p;
}

DefaultPaths find_default_paths(const fs::path& exe) {
    DefaultPaths d;
    std::error_code ec;
    const fs::path bin = exe.parent_path();
    const fs::path share = (bin.parent_path() / "share" / "hooke").lexically_normal();
    d.web_tried.push_back((share / "site").string());
    d.lessons_tried.push_back((share / "lessons").string());
    const fs::path src = build_tree_source(bin);
    if (!src.empty()) {
        d.web_tried.push_back((src / "build-wasm" / "site").string());
        d.lessons_tried.push_back((src / "lessons").string());
    }
    for (const auto& c : d.web_tried)
        if (fs::is_regular_file(fs::path(c) / "index.html", ec)) {
            d.web_root = c;
            break;
        }
    for (const auto& c : d.lessons_tried)
        if (fs::is_directory(c, ec)) {
            d.lessons_dir = c;
            break;
        }
    return d;
}

std::string apply_default_paths(Options& opt, const char* argv0) {
    auto joined = [](const std::vector<std::string>& list) {
        std::string s;
        for (const auto& p : list) s += (s.empty() ? "" : ", ") + p;
        return s;
    };
    std::string note;
    if (opt.lessons_dir.empty() || opt.web_root.empty()) {
        const DefaultPaths found = find_default_paths(self_exe(argv0));
        if (opt.lessons_dir.empty()) {
            if (found.lessons_dir.empty())
                throw std::invalid_argument("no lessons folder found (looked in " + joined(found.lessons_tried) +
                                            "): set --lessons-dir DIR");
            opt.lessons_dir = found.lessons_dir;
        }
        if (opt.web_root.empty()) {
            opt.web_root = found.web_root;
            if (opt.web_root.empty())
                note = "no web site found (looked in " + joined(found.web_tried) +
                       "): the API is served, pages are not; build it with scripts/build-web.sh or set --web-root DIR";
        }
    }
    std::error_code ec;
    if (!fs::is_directory(opt.lessons_dir, ec))
        throw std::invalid_argument("--lessons-dir: not a folder: " + opt.lessons_dir);
    return note;
}

}  // namespace hooke::server
