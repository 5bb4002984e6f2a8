/// embind bindings of the hooke core for the browser workers (ES module) and node tests (CommonJS).
/// JavaScript sees class `Controller` (protocol_bridge.cpp: the protocol, for the page's worker, the
/// sweep and the tests), class `Sim` (WasmSim: bare stepping for the benchmark) and a few free
/// functions.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <nlohmann/json.hpp>

#include "hooke/compute.hpp"
#include "hooke/generators.hpp"
#include "hooke/json_guard.hpp"
#include "hooke/scene.hpp"
#include "protocol_bridge.hpp"
#include "wasm_sim.hpp"

using hooke::web::WasmSim;

namespace {

/// `hooke generate KIND --key value` as a function: params is a JSON object {key: value}.
/// Returns the scene JSON text, or "error: ..." naming the bad parameter.
std::string generate_scene(const std::string& kind, const std::string& params_json) {
    try {
        std::vector<std::pair<std::string, std::string>> params;
        for (const auto& [k, v] : hooke::parse_json_guarded(params_json, hooke::json_no_size_limit).items())
            params.emplace_back(k, v.is_string() ? v.get<std::string>() : v.dump());
        return hooke::scene_to_json_text(hooke::generate(kind, params), -1);
    } catch (const std::exception& e) {
        return std::string("error: ") + e.what();
    }
}

}  // namespace

EMSCRIPTEN_BINDINGS(hooke_module) {
    emscripten::class_<WasmSim>("Sim").constructor<>().function("load", &WasmSim::load).function("step", &WasmSim::step);
    emscripten::function("generateScene", &generate_scene);
    // Spring-kernel path ("scalar" reference or "simd128"; results are bit-identical, only speed
    // differs): forcePaths() is a JSON array, setForcePath(name) returns false for an unknown one.
    emscripten::function("forcePaths", +[]() { return nlohmann::json(hooke::force_paths()).dump(); });
    emscripten::function("forcePath", &hooke::force_path);
    emscripten::function("setForcePath", +[](std::string name) { return hooke::set_force_path(name); });
    // Fused integrator updates (default) or the reference sequence of passes: the same bits.
    emscripten::function("setFusedUpdates", &hooke::set_fused_updates);
    emscripten::function("fusedUpdates", &hooke::fused_updates);
    hooke::web::register_protocol_bindings();
}
