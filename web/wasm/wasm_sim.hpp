#pragma once
/// WasmSim: the JavaScript-facing wrapper of hooke::Simulation used by the browser worker and the
/// node tests. Every call that can fail returns an error text ("" on success) instead of throwing,
/// because a C++ exception crossing into JavaScript arrives as a bare pointer.
/// Arrays are exposed as views into wasm memory (typed_memory_view): no copy per frame; a view is
/// valid until the next call that may reallocate (load, edit, restore, step after growth).
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hooke/observables.hpp"
#include "hooke/simulation.hpp"

namespace hooke::web {

/// Indices into diag_buffer(): the per-frame diagnostics as one flat array of doubles.
enum DiagSlot : int {
    D_T = 0,          ///< time [s]
    D_KINETIC,        ///< [J]
    D_SPRING,         ///< [J]
    D_GRAVITY,        ///< [J]
    D_CONTACT,        ///< [J]
    D_DISSIPATED,     ///< W [J]
    D_TOTAL,          ///< E + W [J]
    D_DRIFT,          ///< E + W - E_ref [J] (E_ref: initial energy plus work injected by edits)
    D_LX, D_LY, D_LZ, ///< angular momentum [kg m^2/s]
    D_COMX, D_COMY, D_COMZ, ///< centre of mass [m]
    D_MAX_STRAIN,     ///< max |L - L0| / L0 [-]
    D_TILT,           ///< top: angle of the axis (pivot -> axis role) from +z [rad]; NaN when not a top
    D_PRECESSION,     ///< top: azimuth of the axis about z, unwrapped [rad]; NaN when not a top
    D_STEPS,          ///< accepted steps since load/reset
    D_FORCE_EVALS,    ///< force evaluations since load/reset
    D_STATUS,         ///< 0 ok, 1 unstable
    D_COUNT
};

class WasmSim {
public:
    WasmSim();

    /// Parse, validate and compile a scene; on error the previous scene stays. Returns "" or the
    /// problems as text, one "pointer: reason" per line.
    std::string load(const std::string& json_text);
    bool loaded() const { return sim_ != nullptr; }

    /// Advance n steps (stops at a blow-up). Returns 0 (ok) or 1 (unstable).
    int step(int n);
    /// Advance until t >= t_end or a blow-up. Returns 0 or 1.
    int run_until(double t_end);
    void reset();

    /// Live edit, same JSON as Simulation::apply_edit. Returns "" or the error text.
    std::string apply_edit(const std::string& edit_json);
    std::string set_integrator(const std::string& name);
    std::string set_dt(double dt);
    void clear_blowup();

    /// Positions [m] in model order (3n doubles), a view into the simulation's state.
    const double* positions() const;
    std::size_t position_count() const;
    /// Per-spring strain (L - L0) / L0 [-], recomputed by this call, model order of springs.
    const double* strains();
    std::size_t spring_count() const;
    /// Refresh and return the diagnostics array (DiagSlot order).
    const double* diag_buffer();

    /// Everything the page needs to draw and edit the model, as JSON (see bindings.cpp).
    std::string info() const;
    std::string diagnostics_json() const;
    std::string advisor_json() const;
    /// The blow-up report as JSON, or "" when the run is healthy.
    std::string blowup_json() const;
    std::string scene_json() const;
    std::string hash_hex() const;
    double time() const;
    std::uint64_t revision() const;

    /// Snapshots kept in this module, addressed by a small integer.
    int snapshot();
    std::string restore(int slot);
    void drop_snapshot(int slot);

    /// Largest |x_i - y_i| over all coordinates against another simulation of the same model [m];
    /// +inf when the sizes differ. Used by the speed-vs-accuracy sweep.
    double max_position_difference(const WasmSim& other) const;

    /// The top's particles (model indices of the pivot and axis roles) when the scene has them, else -1.
    int top_vertex() const { return top_vertex_; }
    int top_axis() const { return top_axis_; }

private:
    void after_model_change();
    std::unique_ptr<Simulation> sim_;
    std::vector<double> strain_;
    std::array<double, D_COUNT> diag_{};
    std::map<int, Snapshot> snapshots_;
    int next_slot_ = 1;
    int top_vertex_ = -1, top_axis_ = -1;
    TopTrace top_trace_;  // tilt and continuous precession angle
};

}  // namespace hooke::web
