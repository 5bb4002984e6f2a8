// hooke: the command-line front end of the core.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "accuracy_commands.hpp"
#include "hooke/compute.hpp"
#include "hooke/generators.hpp"
#include "hooke/scene.hpp"

namespace {

struct Command {
    const char* name;
    int (*run)(int, char**);
    const char* usage;
    const char* rigid_usage = nullptr;  ///< `run ... --rigid` has its own options
};

const Command kCommands[] = {
    {"info", hooke::cli::cmd_info, "info SCENE [--json] [--accuracy TARGET [--measure position|observable] [--horizon T]]"},
    {"run", hooke::cli::cmd_run_or_rigid,
     "run SCENE [--integrator NAME | --accuracy TARGET [--measure position|observable] [--horizon T]] [--dt H] [--duration T] [--every S] [--track ID]... [--csv FILE]",
     "run SCENE --rigid [--duration T] [--every S] [--track ID]... [--csv FILE]   (rigid-body reference)"},
    {"compare", hooke::cli::cmd_compare, "compare SCENE [--duration T] [--every S] [--integrator NAME] [--dt H] [--csv FILE]"},
    {"study", hooke::cli::cmd_study,
     "study SCENE [--integrators LIST] [--dts LIST | --tols LIST] [--duration T] [--out DIR] [--samples N] [--repeats N] [--ks LIST] [--resolution top|cube] [--no-plots]"},
    {"validate", hooke::cli::cmd_validate, "validate SCENE"},
    {"generate", hooke::cli::cmd_generate, "generate cube|top|irregular|rope|spring|pendulum|oscillator|chain|racket|incline [--key value ...] [--name N] [--description D] | generate --lesson DIR"},
    {"hash", hooke::cli::cmd_hash, "hash SCENE --steps N [--integrator NAME] [--dt H]"},
    {"lessons", hooke::cli::cmd_lessons, "lessons [--dir DIR] [--only ID]   (every lesson headless: observables vs theory)"},
    {"expected", hooke::cli::cmd_expected, "expected LESSON_DIR... [--write]   (check or regenerate golden expected.json)"},
};

void print_compute_options(std::FILE* out) {
    std::fprintf(out,
                 "options of every command (speed only: results are bit-identical whatever they are):\n"
                 "  --threads N|auto     threads for models of at least %zu springs (default auto: the cores;\n"
                 "                       smaller models always use 1)\n"
                 "  --force-path NAME    spring kernel: auto (default) or one of",
                 hooke::parallel_threshold());
    for (const auto& p : hooke::force_paths()) std::fprintf(out, " %s", p.c_str());
    std::fprintf(out, "\n");
}

void usage(std::FILE* out) {
    std::fprintf(out, "hooke %s: mass-spring rigid bodies\nusage:\n", HOOKE_VERSION);
    for (const auto& c : kCommands) {
        std::fprintf(out, "  hooke %s\n", c.usage);
        if (c.rigid_usage) std::fprintf(out, "  hooke %s\n", c.rigid_usage);
    }
    print_compute_options(out);
}

/// The usage line of `c` as invoked: `run` with --rigid has the rigid reference's options.
const char* usage_of(const Command& c, int argc, char** argv) {
    if (c.rigid_usage)
        for (int i = 2; i < argc; ++i)
            if (!std::strcmp(argv[i], "--rigid")) return c.rigid_usage;
    return c.usage;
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
    // --threads and --force-path may also come before the command: move them after it, where
    // every command's parser reads them.
    std::vector<char*> args(argv, argv + argc);
    std::size_t lead = 1;
    while (lead < args.size() && (!std::strncmp(args[lead], "--threads", 9) || !std::strncmp(args[lead], "--force-path", 12)))
        lead += std::strchr(args[lead], '=') || lead + 1 == args.size() ? 1 : 2;
    std::rotate(args.begin() + 1, args.begin() + std::ptrdiff_t(lead), args.end());
    args.push_back(nullptr);
    argc = int(args.size()) - 1;
    argv = args.data();
    for (const auto& c : kCommands) {
        if (argc < 2 || std::strcmp(argv[1], c.name) != 0) continue;
        try {
            return c.run(argc, argv);
        } catch (const hooke::cli::HelpRequested&) {
            std::printf("usage: hooke %s\n", usage_of(c, argc, argv));
            if (c.name == std::string("generate")) std::fputs(hooke::generate_help().c_str(), stdout);
            print_compute_options(stdout);
            return hooke::cli::kExitOk;
        } catch (const hooke::SceneError& e) {
            for (const auto& issue : e.issues()) std::fprintf(stderr, "%s\n", issue.to_string().c_str());
            return hooke::cli::kExitBadInput;
        } catch (const hooke::cli::UsageError& e) {
            std::fprintf(stderr, "hooke %s: %s (usage: hooke %s)\n", c.name, e.what(), usage_of(c, argc, argv));
            return hooke::cli::kExitBadInput;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "hooke %s: %s\n", c.name, e.what());
            return hooke::cli::kExitBadInput;
        }
    }
    std::fprintf(stderr, "hooke: unknown command '%s' (try hooke --help)\n", argv[1]);
    return hooke::cli::kExitBadInput;
}
