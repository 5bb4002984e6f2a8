#include "wasm_sim.hpp"

namespace hooke::web {

std::string WasmSim::load(const std::string& json_text) {
    try {
        sim_ = std::make_unique<Simulation>(Simulation::from_json_text(json_text));
        return "";
    } catch (const SceneError& e) {
        std::string out;
        for (const auto& issue : e.issues()) out += (out.empty() ? "" : "\n") + issue.to_string();
        return out.empty() ? std::string(e.what()) : out;
    } catch (const std::exception& e) {
        return e.what();
    }
}

int WasmSim::step(int n) {
    if (!sim_) return 0;
    if (n > 0) sim_->step(static_cast<std::size_t>(n));
    return sim_->status() == RunStatus::ok ? 0 : 1;
}

}  // namespace hooke::web
