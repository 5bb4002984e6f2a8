#pragma once
/// WasmSim: a bare hooke::Simulation for the node benchmark (bench/wasm_bench.cjs), which times
/// steps of models larger than a protocol message may carry. The browser's worker and sweep, and
/// the node tests, go through the protocol's Controller (protocol_bridge.cpp) instead.
#include <memory>
#include <string>

#include "hooke/observables.hpp"
#include "hooke/simulation.hpp"

namespace hooke::web {

class WasmSim {
public:
    /// Parse, validate and compile a scene; on error the previous scene stays. Returns "" or the
    /// problems as text, one "pointer: reason" per line (a C++ exception crossing into JavaScript
    /// would arrive as a bare pointer).
    std::string load(const std::string& json_text);
    /// Advance n steps (stops at a blow-up). Returns 0 (ok) or 1 (unstable).
    int step(int n);

private:
    std::unique_ptr<Simulation> sim_;
};

}  // namespace hooke::web
