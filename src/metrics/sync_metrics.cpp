#include "legsync/metrics/sync_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <span>

namespace legsync {

std::optional<double> settling_time(std::span<const double> time, std::span<const double> error,
                                    double tolerance) {
  std::size_t i = error.size();
  while (i > 0 && !(std::abs(error[i - 1]) >= tolerance)) --i;
  if (i == 0) return 0.0;                      // no row at or above the tolerance
  if (i == error.size()) return std::nullopt;  // the last row is
  return time[i];                              // the row after the last one at or above it
}

double amplitude_tolerance(std::span<const double> signal, double fraction) {
  if (signal.empty()) return 0.0;
  const auto [low, high] = std::minmax_element(signal.begin(), signal.end());
  return fraction * 0.5 * (*high - *low);
}

RunMetrics compute_metrics(std::span<const OutputRow> rows, double sync_tolerance) {
  RunMetrics m;
  const std::size_t n = rows.size();
  std::vector<double> time(n), reference(n), error(n);
  for (std::size_t i = 0; i < n; ++i) time[i] = rows[i].t;
  for (int joint = 0; joint < 2; ++joint) {
    for (std::size_t i = 0; i < n; ++i) {
      reference[i] = rows[i].qrs[joint];
      error[i] = rows[i].es[joint];
    }
    m.sync_tolerance[joint] = amplitude_tolerance(reference, sync_tolerance);
    m.sync_time[joint] = settling_time(time, error, m.sync_tolerance[joint]);
    for (std::size_t i = 0; i < n; ++i) {
      reference[i] = rows[i].qd[joint];
      error[i] = rows[i].em[joint];
    }
    m.tracking_tolerance[joint] = amplitude_tolerance(reference, sync_tolerance);
    m.tracking_time[joint] = settling_time(time, error, m.tracking_tolerance[joint]);
  }
  m.rms_es.setZero();
  m.rms_em.setZero();
  m.max_abs_tau_m.setZero();
  m.max_abs_tau_s.setZero();
  for (const OutputRow& r : rows) {
    m.rms_es += r.es.cwiseAbs2();
    m.rms_em += r.em.cwiseAbs2();
    m.max_abs_tau_m = m.max_abs_tau_m.cwiseMax(r.tau_m.cwiseAbs());
    m.max_abs_tau_s = m.max_abs_tau_s.cwiseMax(r.tau_s.cwiseAbs());
  }
  if (n > 0) {
    m.rms_es = (m.rms_es / static_cast<double>(n)).cwiseSqrt();
    m.rms_em = (m.rms_em / static_cast<double>(n)).cwiseSqrt();
  }
  return m;
}

}  // namespace legsync
