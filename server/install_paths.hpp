#pragma once
/// Where hooke-server finds its web site and lessons when --web-root / --lessons-dir are not given:
/// next to its install prefix (a package puts the binary in /usr/bin and the data in
/// /usr/share/hooke), or in the source tree of the build tree it was built in. Nothing here
/// depends on a path compiled into the binary.
#include <filesystem>
#include <string>
#include <vector>

#include "options.hpp"

namespace hooke::server {

struct DefaultPaths {
    std::string web_root;                  ///< first existing candidate, or empty
    std::string lessons_dir;               ///< first existing candidate, or empty
    std::vector<std::string> web_tried;    ///< every candidate looked at, in order
    std::vector<std::string> lessons_tried;
};

/// The running binary (/proc/self/exe, symbolic links resolved); `argv0` when that is unreadable.
std::filesystem::path self_exe(const char* argv0);

/// Candidates, in order, for a binary at `exe`:
///   1. the install prefix: <exe>/../share/hooke/site and <exe>/../share/hooke/lessons;
///   2. the build tree: the nearest folder above <exe> holding a CMakeCache.txt names its source
///      tree (CMAKE_HOME_DIRECTORY): <source>/build-wasm/site and <source>/lessons.
/// A lessons candidate counts when it is a folder; a site candidate when it has an index.html.
DefaultPaths find_default_paths(const std::filesystem::path& exe);

/// Fill an empty opt.lessons_dir and opt.web_root from find_default_paths(self_exe(argv0)).
/// Throws std::invalid_argument naming --lessons-dir when no lessons folder is found or the given
/// one is not a folder. No site found is not an error (the API still works): the returned line
/// says so and names --web-root; otherwise it is empty.
std::string apply_default_paths(Options& opt, const char* argv0);

}  // namespace hooke::server
