#pragma once
/// The CSV of `hooke run`, shared by the CLI and the server's POST /api/runs:
/// header `t,kinetic,spring,gravity,contact,dissipated,total,px,py,pz,Lx,Ly,Lz,comx,comy,comz,max_strain`
/// then `x_ID,y_ID,z_ID` per tracked particle; numbers printed with %.17g (round-trip exact).
#include <cstdint>
#include <string>
#include <vector>

#include "hooke/simulation.hpp"

namespace hooke {

struct RunCsvOptions {
    double duration = 1.0;            ///< simulate until t >= duration [s] (last step not shortened)
    double every = 0.0;               ///< sample interval [s]; <= 0: a row after every step
    std::vector<std::string> track;   ///< particle ids whose positions get x_ID,y_ID,z_ID columns
    std::uint64_t max_steps = 0;      ///< stop (status "limit") after this many steps; 0: no cap
};

struct RunCsvResult {
    std::string csv;                  ///< header and rows, '\n' line ends
    std::string status = "ok";        ///< "ok", "unstable" (blow-up) or "limit" (max_steps reached)
    std::string message;              ///< the blow-up report when unstable
    std::uint64_t steps = 0;          ///< steps taken
    std::size_t rows = 0;             ///< data rows written
};

/// The header line (without newline) for these tracked ids.
std::string run_csv_header(const std::vector<std::string>& track);
/// Append one data row (with newline). `tracked` holds model indices of the tracked particles.
void append_run_csv_row(std::string& out, const Diagnostics& d, const State& s, const std::vector<long>& tracked);
/// Run the simulation from its current state and return the CSV. A row at the start, one per
/// sample, and one for the final state. On a blow-up, rows after the last good state are dropped.
/// Throws std::invalid_argument for an unknown tracked id or a non-finite duration.
RunCsvResult run_csv(Simulation& sim, const RunCsvOptions& options);

}  // namespace hooke
