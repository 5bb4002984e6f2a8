// hooke generate KIND [--key value ...]: a preset scene as JSON on stdout.
#include <cstdio>

#include "args.hpp"
#include "commands.hpp"
#include "hooke/generators.hpp"
#include "hooke/model.hpp"

namespace hooke::cli {

int cmd_generate(int argc, char** argv) {
    Args args(argc, argv, 2, {});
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
