// hooke: the command-line front end of the core (issue 2 "CLI").
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "accuracy_commands.hpp"
#include "hooke/compute.hpp"
#include "hooke/scene.hpp"

namespace {

struct Command {
    const char* name;
    int (*run)(int, char**);
    const char* usage;
};

const Command kCommands[] = {
    {"info", hooke::cli::cmd_info, "info SCENE [--json]"},
    {"run", hooke::cli::cmd_run_or_rigid, "run SCENE --rigid [--duration T] [--every S] [--track ID]... [--csv FILE]   (rigid-body reference)"},
    {"compare", hooke::cli::cmd_compare, "compare SCENE [--duration T] [--every S] [--integrator NAME] [--dt H] [--csv FILE]"},
    {"study", hooke::cli::cmd_study,
     "study SCENE [--integrators LIST] [--dts LIST | --tols LIST] [--duration T] [--out DIR] [--samples N] [--repeats N] [--ks LIST] [--resolution top|cube] [--no-plots]"},
    {"run", hooke::cli::cmd_run,
     "run SCENE [--integrator NAME] [--dt H] [--duration T] [--every S] [--track ID]... [--csv FILE]"},
    {"validate", hooke::cli::cmd_validate, "validate SCENE"},
    {"generate", hooke::cli::cmd_generate, "generate cube|top|irregular|rope [--key value ...] [--name N] [--description D]"},
    {"hash", hooke::cli::cmd_hash, "hash SCENE --steps N [--integrator NAME] [--dt H]"},
    {"lessons", hooke::cli::cmd_lessons, "lessons [--dir DIR] [--only ID]   (every lesson headless: observables vs theory)"},
    {"expected", hooke::cli::cmd_expected, "expected LESSON_DIR... [--write]   (check or regenerate golden expected.json)"},
};

void usage(std::FILE* out) {
    std::fprintf(out, "hooke %s: mass-spring rigid bodies\nusage:\n", HOOKE_VERSION);
    for (const auto& c : kCommands) std::fprintf(out, "  hooke %s\n", c.usage);
    std::fprintf(out,
                 "options of every command (speed only: results are bit-identical whatever they are):\n"
                 "  --threads N|auto     threads for models of at least %zu springs (default auto: the cores;\n"
                 "                       smaller models always use 1)\n"
                 "  --force-path NAME    spring kernel: auto (default) or one of",
                 hooke::parallel_threshold());
    for (const auto& p : hooke::force_paths()) std::fprintf(out, " %s", p.c_str());
    std::fprintf(out, "\n");
}

/// Takes the global --threads and --force-path options out of argv (any position after the
/// command). Returns an error message, or "" when they were fine.
std::string take_compute_options(int& argc, char** argv) {
    int out = 1;
    for (int i = 1; i < argc; ++i) {
        const bool threads = !std::strcmp(argv[i], "--threads"), path = !std::strcmp(argv[i], "--force-path");
        if (!threads && !path) {
            argv[out++] = argv[i];
            continue;
        }
        if (i + 1 >= argc) return std::string(argv[i]) + ": missing value";
        const std::string v = argv[++i];
        if (threads) {
            if (v == "auto") {
                hooke::set_threads(0);
                continue;
            }
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end != '\0' || n < 1 || n > 256)
                return "--threads: expected a thread count from 1 to 256 or 'auto', got '" + v + "'";
            hooke::set_threads(unsigned(n));
        } else if (!hooke::set_force_path(v)) {
            std::string known = "auto";
            for (const auto& p : hooke::force_paths()) known += ", " + p;
            return "--force-path: '" + v + "' is not available here (available: " + known + ")";
        }
    }
    argc = out;
    argv[argc] = nullptr;
    return "";
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? hooke::cli::kExitBadInput : 0;
    }
    if (!std::strcmp(argv[1], "--version")) {
        std::printf("hooke %s\n", HOOKE_VERSION);
        return 0;
    }
    if (const std::string err = take_compute_options(argc, argv); !err.empty()) {
        std::fprintf(stderr, "hooke: %s\n", err.c_str());
        return hooke::cli::kExitBadInput;
    }
    for (const auto& c : kCommands) {
        if (std::strcmp(argv[1], c.name) != 0) continue;
        try {
            return c.run(argc, argv);
        } catch (const hooke::SceneError& e) {
            for (const auto& issue : e.issues()) std::fprintf(stderr, "%s\n", issue.to_string().c_str());
            return hooke::cli::kExitBadInput;
        } catch (const hooke::cli::UsageError& e) {
            std::fprintf(stderr, "hooke %s: %s (usage: hooke %s)\n", c.name, e.what(), c.usage);
            return hooke::cli::kExitBadInput;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "hooke %s: %s\n", c.name, e.what());
            return hooke::cli::kExitBadInput;
        }
    }
    std::fprintf(stderr, "hooke: unknown command '%s' (try hooke --help)\n", argv[1]);
    return hooke::cli::kExitBadInput;
}
