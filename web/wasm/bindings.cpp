/// embind bindings of the hooke core for the browser worker (ES module) and node tests (CommonJS).
/// JavaScript sees class `Sim` (WasmSim) plus a few free functions. Array getters return typed
/// views into wasm memory (no copy): copy them (e.g. into a Float32Array frame) before the next
/// call that may reallocate.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <nlohmann/json.hpp>

#include "hooke/compute.hpp"
#include "hooke/diagnostics.hpp"
#include "hooke/generators.hpp"
#include "hooke/integrator.hpp"
#include "hooke/json_guard.hpp"
#include "hooke/scene.hpp"
#include "protocol_bridge.hpp"
#include "wasm_sim.hpp"

using emscripten::val;
using hooke::web::WasmSim;

namespace {

val positions_view(const WasmSim& s) {
    return val(emscripten::typed_memory_view(s.position_count(), s.positions()));
}
val strains_view(WasmSim& s) {
    const double* p = s.strains();
    return val(emscripten::typed_memory_view(s.spring_count(), p));
}
val diag_view(WasmSim& s) {
    return val(emscripten::typed_memory_view(static_cast<std::size_t>(hooke::web::D_COUNT), s.diag_buffer()));
}
double max_diff(const WasmSim& a, const WasmSim& b) { return a.max_position_difference(b); }

/// Validation without loading: the problems as JSON [{pointer, message}], [] when valid.
std::string validate(const std::string& text) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& issue : hooke::validate_scene(text)) out.push_back({{"pointer", issue.pointer}, {"message", issue.message}});
    return out.dump();
}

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

std::string integrators() { return nlohmann::json(hooke::integrator_names()).dump(); }

/// Stability limit on h * omega of a named integrator for damping ratio zeta; -1 = unconditional.
double limit_of(const std::string& name, double zeta) {
    const double v = hooke::stability_limit(name, zeta);
    return std::isfinite(v) ? v : -1.0;
}

std::string diag_slots() {
    return nlohmann::json{{"t", hooke::web::D_T}, {"kinetic", hooke::web::D_KINETIC}, {"spring", hooke::web::D_SPRING},
                          {"gravity", hooke::web::D_GRAVITY}, {"contact", hooke::web::D_CONTACT},
                          {"dissipated", hooke::web::D_DISSIPATED}, {"total", hooke::web::D_TOTAL},
                          {"drift", hooke::web::D_DRIFT}, {"lx", hooke::web::D_LX}, {"ly", hooke::web::D_LY},
                          {"lz", hooke::web::D_LZ}, {"comx", hooke::web::D_COMX}, {"comy", hooke::web::D_COMY},
                          {"comz", hooke::web::D_COMZ}, {"max_strain", hooke::web::D_MAX_STRAIN},
                          {"tilt", hooke::web::D_TILT}, {"precession", hooke::web::D_PRECESSION},
                          {"steps", hooke::web::D_STEPS}, {"force_evals", hooke::web::D_FORCE_EVALS},
                          {"status", hooke::web::D_STATUS}, {"count", hooke::web::D_COUNT}}
        .dump();
}

}  // namespace

EMSCRIPTEN_BINDINGS(hooke_module) {
    emscripten::class_<WasmSim>("Sim")
        .constructor<>()
        .function("load", &WasmSim::load)
        .function("loaded", &WasmSim::loaded)
        .function("step", &WasmSim::step)
        .function("runUntil", &WasmSim::run_until)
        .function("reset", &WasmSim::reset)
        .function("applyEdit", &WasmSim::apply_edit)
        .function("setIntegrator", &WasmSim::set_integrator)
        .function("setDt", &WasmSim::set_dt)
        .function("clearBlowup", &WasmSim::clear_blowup)
        .function("positions", &positions_view)
        .function("strains", &strains_view)
        .function("diag", &diag_view)
        .function("info", &WasmSim::info)
        .function("diagnostics", &WasmSim::diagnostics_json)
        .function("advisor", &WasmSim::advisor_json)
        .function("blowup", &WasmSim::blowup_json)
        .function("sceneJson", &WasmSim::scene_json)
        .function("hash", &WasmSim::hash_hex)
        .function("time", &WasmSim::time)
        .function("snapshot", &WasmSim::snapshot)
        .function("restore", &WasmSim::restore)
        .function("dropSnapshot", &WasmSim::drop_snapshot)
        .function("maxPositionDifference", &max_diff);
    emscripten::function("validateScene", &validate);
    emscripten::function("integratorNames", &integrators);
    emscripten::function("generateScene", &generate_scene);
    emscripten::function("stabilityLimit", &limit_of);
    emscripten::function("diagSlots", &diag_slots);
    // Spring-kernel path ("scalar" reference or "simd128"; results are bit-identical, only speed
    // differs): forcePaths() is a JSON array, setForcePath(name) returns false for an unknown one.
    emscripten::function("forcePaths", +[]() { return nlohmann::json(hooke::force_paths()).dump(); });
    emscripten::function("forcePath", &hooke::force_path);
    emscripten::function("setForcePath", +[](std::string name) { return hooke::set_force_path(name); });
    hooke::web::register_protocol_bindings();
}
