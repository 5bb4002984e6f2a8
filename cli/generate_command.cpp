// hooke generate KIND [--key value ...]: a preset scene as JSON on stdout.
// hooke generate --lesson DIR: the scene of DIR/lesson.json's "generator", named by its title.
#include <cstdio>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "hooke/generators.hpp"
#include "hooke/lesson.hpp"
#include "hooke/model.hpp"

namespace hooke::cli {

int cmd_generate(int argc, char** argv) {
    if (argc > 2 && std::string(argv[2]).rfind("--lesson", 0) == 0) {
        Args args(argc, argv, 2, {"lesson"});
        if (!args.positional().empty())
            throw UsageError("--lesson DIR takes no preset and no other parameters (they are in its lesson.json)");
        const std::string dir = *args.value("lesson");
        const LessonMeta meta = load_lesson(dir);
        SceneSpec spec = generate(meta.preset, generator_params(meta));
        spec.name = meta.title;
        compile(spec);
        std::printf("%s\n", scene_to_json_text(spec).c_str());
        return kExitOk;
    }
    // The options are the kind's parameters (argv[2] names the kind) plus the scene's texts.
    const std::string kind = argc > 2 && argv[2][0] != '-' ? argv[2] : "";
    const std::vector<std::string> params_of_kind = generate_parameters(kind);
    if (!kind.empty() && kind != "help" && params_of_kind.empty()) generate(kind, {});  // throws: unknown kind
    std::vector<std::string> keys = params_of_kind;
    for (const char* k : {"name", "description", "integrator"}) keys.emplace_back(k);
    Args args = [&] {
        try {
            return Args(argc, argv, 2, keys);
        } catch (const UsageError& e) {
            if (kind.empty() || std::string(e.what()).rfind("unknown option", 0) != 0) throw;
            std::string known;
            for (const auto& k : params_of_kind) known += (known.empty() ? "--" : ", --") + k;
            throw UsageError(std::string(e.what()) + " (" + kind + " takes " + known + ")");
        }
    }();
    if (args.positional().empty() || args.positional()[0] == "help") {
        std::fputs(generate_help().c_str(), args.positional().empty() ? stderr : stdout);
        return args.positional().empty() ? kExitBadInput : kExitOk;
    }
    if (args.positional().size() > 1) throw UsageError("unexpected argument '" + args.positional()[1] + "'");
    std::vector<std::pair<std::string, std::string>> params;
    for (const auto& [k, v] : args.pairs())
        if (k != "name" && k != "description" && k != "integrator") params.emplace_back(k, v);
    SceneSpec spec = generate(args.positional()[0], params);
    if (auto n = args.value("name")) spec.name = *n;
    if (auto d = args.value("description")) spec.description = *d;
    if (auto i = args.value("integrator")) spec.integrator.name = *i;
    compile(spec);  // a generated scene is always valid; this throws with pointers if not
    std::printf("%s\n", scene_to_json_text(spec).c_str());
    return kExitOk;
}

}  // namespace hooke::cli
