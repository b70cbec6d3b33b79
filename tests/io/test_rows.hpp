// Output rows for the time series writers' tests: t every millisecond, the other columns given.
#pragma once

#include <cstddef>
#include <random>
#include <vector>

#include "legsync/sim/output_row.hpp"

namespace legsync::test {

/// `count` rows at t = 0, 1 ms, 2 ms, ...; each two-value column of row i is `values(i)`,
/// called once per column in the file's order.
template <class Values>
std::vector<OutputRow> rows_from(std::size_t count, Values values) {
  std::vector<OutputRow> rows(count);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    OutputRow& r = rows[i];
    r.t = 0.001 * static_cast<double>(i);
    for (Vector2* v : {&r.qd, &r.qm, &r.dqm, &r.qs, &r.dqs, &r.tau_m, &r.tau_s, &r.em, &r.es, &r.foot_d,
                       &r.foot_m, &r.foot_s, &r.qrs}) {
      *v = values(i);
    }
  }
  return rows;
}

/// `count` rows of values in [-1000, 1000] and in [-1e-6, 1e-6] (tiny numbers, many digits).
inline std::vector<OutputRow> random_rows(std::size_t count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  return rows_from(count, [&](std::size_t /*row*/) { return Vector2{value(rng), value(rng) * 1e-9}; });
}

}  // namespace legsync::test
