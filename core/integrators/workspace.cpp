#include "hooke/integrator.hpp"
#include "forces/forces.hpp"

namespace hooke {

void Workspace::reserve(const Model& model, std::size_t count) {
    const std::size_t len = 3 * model.n;
    if (len != sized_for) {
        vec.clear();
        sized_for = len;
        cache_valid = false;
    }
    while (vec.size() < count) vec.emplace_back(len, 0.0);
}

StepStats advance(const Model& model, State& state, Workspace& ws, Integrator& integrator, double h) {
    StepStats st = integrator.step(model, state, ws, h);
    if (model.terms.planes) {
        const double removed = apply_barrier(model, state.x.data(), state.v.data());
        state.dissipated += removed;
        // The barrier changed x and v outside the integrator: its cached forces are stale.
        if (removed != 0) ws.cache_valid = false;
    }
    return st;
}

}  // namespace hooke
