// Everything a run needs (SCENARIO.md): one struct with documented defaults and one
// `validate` that names every violated rule by its scenario key.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "legsync/control/sliding_mode.hpp"
#include "legsync/model/leg_model.hpp"
#include "legsync/sensing/actuator.hpp"
#include "legsync/sensing/levant_differentiator.hpp"
#include "legsync/sensing/sensor.hpp"
#include "legsync/sensing/watchdog.hpp"
#include "legsync/sync/period_estimator.hpp"
#include "legsync/trajectory/circle.hpp"
#include "legsync/trajectory/master_trajectory.hpp"
#include "legsync/trajectory/recorded.hpp"

namespace legsync {

/// Bad input: names the scenario key (e.g. "slave.controller.k") and what was expected.
class ScenarioError : public std::invalid_argument {
 public:
  ScenarioError(std::string key, const std::string& message)
      : std::invalid_argument(key.empty() ? message : key + ": " + message), key_(std::move(key)) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

enum class IntegratorKind {
  dopri5,        ///< adaptive Dormand-Prince 5(4), ode45's semantics
  rk4,           ///< classic fixed-step Runge-Kutta 4
  rosenbrock23,  ///< adaptive L-stable Rosenbrock 2(3), ode23s's formula: for stiff loops
  rodas4,        ///< adaptive L-stable Rosenbrock 4(3), Hairer-Wanner's RODAS: stiff and tight
  rodas3,        ///< adaptive L-stable Rosenbrock 3(2), Sandu et al.'s RODAS3: stiff, 3 f a step
};

/// Whether the integrator chooses its own steps (needs rtol and atol).
[[nodiscard]] constexpr bool is_adaptive(IntegratorKind kind) noexcept { return kind != IntegratorKind::rk4; }

/// [simulation]
struct SimulationSettings {
  double duration = 15.0;  ///< s, > 0
  IntegratorKind integrator = IntegratorKind::dopri5;
  std::optional<double> rtol;      ///< relative tolerance; required for dopri5
  std::optional<double> atol;      ///< absolute tolerance (rad, rad/s); required for dopri5
  std::optional<double> max_step;  ///< s; dopri5 only; default a tenth of the run (ode45)
  std::optional<double> step;      ///< s; required for rk4
  double output_dt = 0.001;        ///< s, spacing of timeseries.csv rows
};

enum class SyncMode {
  phase,       ///< slave reference = master now (sit, stand, jump)
  anti_phase,  ///< slave reference = master half a period ago (walking, running)
};

/// [sync]
struct SyncSettings {
  SyncMode mode = SyncMode::phase;
  std::optional<double> period;  ///< s; anti-phase only; default the trajectory's own period
  /// sync.estimator = "zero-crossing": the period is estimated on line, causally, from the
  /// measured master's hip angle (needs a sampled controller; docs/anti-phase.md); the
  /// estimator's settings (sample_interval is the controller's). sync.period is then not used.
  bool estimate_period = false;
  PeriodEstimatorParameters estimator;
};

/// [master] or [slave]: a leg, its controller and its initial state.
struct LegSetup {
  LegModel leg;
  SlidingModeParameters controller;
  /// Whether the scenario gave `pbar` and `xi` (always so for a regressor gain); `check`
  /// otherwise designs eq. 28 gains with default_pbar and kDefaultXi.
  bool bounds_given = false;
  Vector2 initial_q = Vector2::Zero();   ///< rad
  Vector2 initial_dq = Vector2::Zero();  ///< rad/s
};

/// [trajectory] with type = "recorded": the master's desired joints from a recording
/// (docs/scenario-extensions.md, docs/recorded-motion.md).
struct RecordedPath {
  std::filesystem::path file;  ///< as resolved against the scenario file's folder
  /// Columns, signs, offsets, start time, cut-off and units; `duration` is the run's.
  RecordedMotionSpec motion;
  /// trajectory.compare: the person's other leg, recorded at the same time (for scores and
  /// figures: the slave is compared with it), mapped like `motion.joints`.
  std::optional<std::array<JointColumn, 2>> other_leg;
  /// The file's contents, read once by the scenario reader (a scenario is self-contained).
  std::shared_ptr<const Recording> recording;
};

/// The master's desired motion: the paper's circle, or a recorded motion.
using TrajectorySettings = std::variant<CirclePath, RecordedPath>;

/// How the master moves.
enum class MasterMode {
  controlled,  ///< the natural leg under its sliding-mode law, tracking the trajectory
  driven,      ///< the trajectory played back exactly: q_m = q_d, dq_m = dq_d (no master law)
};

/// The slave's controller as it runs on a prosthesis: sampled at its own rate, the torque
/// held between samples (zero-order hold) over the continuous plant
/// (docs/scenario-extensions.md, "Sampled control").
struct SampledControlSettings {
  double rate = 1000.0;  ///< slave.controller.rate, Hz: the integrator stops at every sample instant
  /// [master.sensors], [slave.sensors] (docs/sensing.md): what the controller measures of
  /// each leg. Absent: that leg is measured exactly (q, dq and, for the master, ddq from its
  /// dynamics) at each sample.
  std::optional<SensorParameters> master_sensors, slave_sensors;
  /// [master.differentiator], [slave.differentiator]: Levant's differentiator that turns a
  /// leg's sensor readings into q, dq, ddq (used only with that leg's sensors).
  LevantParameters master_differentiator, slave_differentiator;
  /// [slave.actuator]: torque and torque-rate limits (absent: none).
  ActuatorParameters actuator;
  /// [slave.watchdog]: stale data and joint limits put the slave in its safe state.
  std::optional<WatchdogParameters> watchdog;
};

struct Scenario {
  std::string name = "unnamed";
  SimulationSettings simulation;
  TrajectorySettings trajectory;
  MasterMode master_mode = MasterMode::controlled;
  SyncSettings sync;
  LegSetup master;
  LegSetup slave;
  double sync_tolerance = 0.01;  ///< fraction of each joint signal's amplitude (metrics)
  /// Set when slave.controller.rate is given: the slave's controller is sampled.
  std::optional<SampledControlSettings> sampled;

  /// The delay of the slave's reference behind the master: 0 in phase, period / 2 in
  /// anti-phase, s.
  [[nodiscard]] double delay() const noexcept;
  /// The anti-phase period: sync.period, or the trajectory's own; with a live estimator,
  /// its initial guess (the estimate itself is the run's).
  [[nodiscard]] double period() const noexcept;
};

/// The leg's workspace (docs/scenario-extensions.md, "The integration"): a run whose leg
/// leaves it has diverged and stops with a DivergenceError naming the leg, the joint, the
/// time and the value. No joint of a leg under control turns 16 times away from its
/// reference, nor at 10^4 rad/s (1600 turns a second); a state that does is the numerics
/// or the gains running away, usually on the way to overflow.
/// A joint speed |dq_j| beyond this, rad/s, checked at the end of every step.
inline constexpr double kMaxJointSpeed = 1e4;
/// A joint's distance from its reference beyond this, rad: |q_d - q_m| for the master,
/// |q_rs - q_s| for the slave (the rows' em and es), checked at every output row. Measured
/// from the reference, not from zero, because a foot path around the hip winds q_d up by
/// 2 pi every revolution.
inline constexpr double kMaxJointError = 100.0;

/// Throws ScenarioError at the first violated rule of SCENARIO.md that is not about the
/// file's syntax (those the reader checks): ranges, required keys of the chosen integrator
/// and gain, and a path every point of which the master can reach away from singularities.
/// Returns warnings: settings that are allowed but probably not meant (a key the chosen
/// integrator ignores, a pbar that does not bound the leg's |p|: MODEL.md erratum 6).
std::vector<std::string> validate(const Scenario& scenario);

/// validate() without the path check (make_trajectory does that, once, for a run).
std::vector<std::string> validate_settings(const Scenario& scenario);

/// The whole path checked: builds the master's joint-space trajectory, or throws
/// ScenarioError on key "trajectory" naming the time and point that cannot be followed (a
/// circle), or what is wrong with the recording (a recorded motion).
[[nodiscard]] MasterTrajectory make_trajectory(const Scenario& scenario);

/// The person's other leg (trajectory.compare of a recorded motion), smoothed like the
/// master's record; nullopt when the scenario has none.
[[nodiscard]] std::optional<RecordedTrajectory> make_other_leg(const Scenario& scenario);

/// The circle of a circle scenario, or null.
[[nodiscard]] inline const CirclePath* circle_path(const Scenario& scenario) noexcept {
  return std::get_if<CirclePath>(&scenario.trajectory);
}
/// The recorded motion of a recorded scenario, or null.
[[nodiscard]] inline const RecordedPath* recorded_path(const Scenario& scenario) noexcept {
  return std::get_if<RecordedPath>(&scenario.trajectory);
}

[[nodiscard]] std::string_view to_string(IntegratorKind kind) noexcept;
/// "dopri5", "rk4", "rosenbrock23", "rodas4", "rodas3" (the scenario's names); nullopt for any other.
[[nodiscard]] std::optional<IntegratorKind> integrator_from_string(std::string_view name) noexcept;
[[nodiscard]] std::string_view to_string(SyncMode mode) noexcept;
[[nodiscard]] std::string_view to_string(MasterMode mode) noexcept;

}  // namespace legsync
