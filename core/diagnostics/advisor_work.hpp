#pragma once
/// The stability advisor's work accounting (internal header; advisor.cpp, bench/advisor_cost.cpp).
#include "hooke/model.hpp"

namespace hooke::detail {

/// Cost of one linear solve of an implicit pilot step, in spring evaluations (the unit of the
/// advisor's work budget: one spring's force, or one particle's term).
double advisor_solve_work(const Model& m);

}  // namespace hooke::detail
