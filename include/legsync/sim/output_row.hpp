// One row of timeseries.csv (SCENARIO.md, "Result files").
#pragma once

#include <array>
#include <string_view>
#include <vector>

#include "legsync/model/dynamics.hpp"
#include "legsync/sim/large_page_allocator.hpp"

namespace legsync {

/// The state of the whole system at one output instant, in SI units and radians.
struct OutputRow {
  double t = 0.0;   ///< s
  Vector2 qd;       ///< master's desired joints, rad
  Vector2 qm, dqm;  ///< master joints (rad) and velocities (rad/s)
  Vector2 qs, dqs;  ///< slave joints (rad) and velocities (rad/s)
  Vector2 tau_m;    ///< master torques, N m
  Vector2 tau_s;    ///< slave torques, N m
  Vector2 em;       ///< qd - qm, rad
  Vector2 es;       ///< qrs - qs, rad
  Vector2 foot_d;   ///< desired foot (xd, yd), m
  Vector2 foot_m;   ///< master foot (xm, ym), m
  Vector2 foot_s;   ///< slave foot (xs, ys), m
  Vector2 qrs;      ///< the slave's reference joints, rad
};

/// A run's rows, one per output time. A paper run's are 3.2 MB, written once in order: in
/// huge pages (LargePageAllocator), so that filling them is not mostly page faults. Functions
/// that read rows take a std::span<const OutputRow>, which any contiguous rows convert to.
using OutputRows = std::vector<OutputRow, LargePageAllocator<OutputRow>>;

/// The columns of timeseries.csv, in the contract's order.
inline constexpr std::array<std::string_view, 27> kTimeseriesColumns = {
    "t",    "qd1",  "qd2",    "qm1",    "qm2",    "dqm1",   "dqm2", "qs1",  "qs2",
    "dqs1", "dqs2", "tau_m1", "tau_m2", "tau_s1", "tau_s2", "em1",  "em2",  "es1",
    "es2",  "xd",   "yd",     "xm",     "ym",     "xs",     "ys",   "qrs1", "qrs2"};

/// The row's values in the order of kTimeseriesColumns.
[[nodiscard]] inline std::array<double, 27> row_values(const OutputRow& r) noexcept {
  return {r.t,         r.qd[0],     r.qd[1],     r.qm[0],     r.qm[1],    r.dqm[0],    r.dqm[1],
          r.qs[0],     r.qs[1],     r.dqs[0],    r.dqs[1],    r.tau_m[0], r.tau_m[1],  r.tau_s[0],
          r.tau_s[1],  r.em[0],     r.em[1],     r.es[0],     r.es[1],    r.foot_d[0], r.foot_d[1],
          r.foot_m[0], r.foot_m[1], r.foot_s[0], r.foot_s[1], r.qrs[0],   r.qrs[1]};
}

}  // namespace legsync
