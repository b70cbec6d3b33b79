// A whole run of a scenario: the checked scenario in, the output rows and statistics out.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "legsync/control/gain_design.hpp"
#include "legsync/scenario/scenario.hpp"
#include "legsync/sim/dense_step.hpp"
#include "legsync/sim/output_row.hpp"
#include "legsync/sim/stiffness_report.hpp"

namespace legsync {

/// What a gait run has besides the contract's columns, one per output row (gait.csv).
struct GaitRow {
  /// The person's other leg at this instant (trajectory.compare), rad; NaN-free: zero and
  /// `has_other_leg` false when the scenario has none.
  Vector2 other_leg_q = Vector2::Zero();
  /// The period the slave's delay was made from at this instant, s: the live estimate, or
  /// the fixed sync.period.
  double period = 0.0;
  /// The estimator's phase in the gait cycle, [0, 1): since the last detected cycle start.
  double cycle_phase = 0.0;
  bool period_trusted = false;  ///< past the estimator's warm-up (always true for a fixed period)
  bool safe_state = false;      ///< the watchdog had put the slave in its safe state
};

/// Something that happened during a run, with its time (events.csv, summary.json).
struct RunEvent {
  double time = 0.0;  ///< s
  std::string kind;   ///< e.g. "stale", "recovered", "joint_limit", "period_trusted", "torque_limited"
  int joint = -1;     ///< 0 hip, 1 knee, -1 the leg
  double value =
      0.0;  ///< what the kind measures (an age in s, an angle in rad, a period in s, a torque in N m)
  std::string message;  ///< for people
};

struct SimulationResult {
  OutputRows rows;                  ///< one per output time (output_times)
  IntegratorStatistics statistics;  ///< accepted steps, rejections, rhs evaluations
  double wall_time_s = 0.0;         ///< the simulation itself (SCENARIO.md's wall_time_s)
  /// The calling thread's CPU time over the same span, s (CLOCK_THREAD_CPUTIME_ID): on a
  /// machine shared with other work, a steadier measure of the run's cost than wall time.
  double cpu_time_s = 0.0;
  double delay = 0.0;  ///< the slave reference's delay, s
  /// |Y|, |w| of the master along the run's rows (zero unless SimulationOptions::regressor_bounds)
  RegressorBound master_regressor_bound;
  RegressorBound slave_regressor_bound;  ///< the same for the slave
  std::vector<std::string> warnings;     ///< from validate()
  /// The stiffness along the run, when SimulationOptions::stiffness_points > 0.
  std::optional<StiffnessReport> stiffness;
  /// One per row for a recorded trajectory or a sampled controller; empty otherwise.
  std::vector<GaitRow> gait;
  bool has_other_leg = false;  ///< gait[].other_leg_q holds trajectory.compare
  /// A sampled controller's events, in time order.
  std::vector<RunEvent> events;
};

struct SimulationOptions {
  /// Called after every accepted step with the time reached, s (for progress reports).
  std::function<void(double time)> progress;
  /// When > 0, analyse the closed loop's stiffness at this many rows after the run.
  int stiffness_points = 0;
  /// Widen SimulationResult's regressor bounds along the run's rows (for eq. 28's gains
  /// along a run: `legsync check --along-run` and summary.json). false leaves them zero and
  /// saves a regressor per leg and row.
  bool regressor_bounds = true;
};

// The leg's workspace, kMaxJointSpeed and kMaxJointError, is scenario.hpp's.
/// Throws DivergenceError when a joint speed of x = [q_m, dq_m, q_s, dq_s] at t is beyond
/// kMaxJointSpeed (checked by the runs at the end of every step).
void check_joint_speeds(double t, const StateVector<8>& x);
/// Throws DivergenceError when a joint of the row is more than kMaxJointError from its
/// reference (|em_j| or |es_j|; checked by the runs at every output row).
void check_joint_errors(const OutputRow& row);

/// The most accepted steps an adaptive run may take before it is stopped as a failure.
inline constexpr long kMaxStepsPerRun = 50'000'000;

/// The output times: 0, output_dt, 2 output_dt, ... and duration exactly as the last (when
/// duration is not a whole multiple of output_dt, the last interval is shorter), computed when
/// asked rather than stored (a paper run's are 15001 doubles of fresh memory).
class OutputTimeGrid {
 public:
  OutputTimeGrid(double duration, double output_dt) noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return intervals_ + 1; }
  /// The k-th output time, s (k < size()).
  [[nodiscard]] double operator[](std::size_t k) const noexcept {
    return k < intervals_ ? static_cast<double>(k) * output_dt_ : duration_;
  }

 private:
  std::size_t intervals_;
  double duration_, output_dt_;
};

/// OutputTimeGrid's times, stored.
[[nodiscard]] std::vector<double> output_times(double duration, double output_dt);

/// Validates the scenario (ScenarioError), checks the path, and integrates the closed loop
/// from 0 to duration. In anti-phase the run is split at every multiple of the delay so the
/// delayed reference's jump at t = delay, and its echoes, fall on step boundaries (the
/// method of steps). Throws IntegrationError when the run fails mid-way (a non-finite state
/// or derivative, a step size underflow, the step budget), DivergenceError (one) when a leg
/// leaves its workspace.
[[nodiscard]] SimulationResult simulate(const Scenario& scenario, const SimulationOptions& options = {});

/// Fills result.gait for a recorded scenario: the other leg (trajectory.compare) at each
/// row, and, when result.gait is still empty, the fixed period and its phase.
void add_other_leg(const Scenario& scenario, SimulationResult& result);

}  // namespace legsync
