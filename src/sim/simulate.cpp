#include "legsync/sim/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "integrate_with.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/dormand_prince.hpp"
#include "legsync/sim/integration_error.hpp"
#include "legsync/sim/run_clock.hpp"
#include "legsync/sim/sampled_simulation.hpp"
#include "legsync/sim/stiffness.hpp"
#include "memoized_loop.hpp"
#include "shared_trajectory.hpp"

namespace legsync {
namespace {

const char* const kLegNames[] = {"master", "slave"};

[[noreturn]] void diverged(const std::string& what, double t, const double* state, int leg, int joint,
                           double value) {
  std::vector<double> x(state, state + 8);
  throw DivergenceError("the " + std::string(kLegNames[leg]) +
                            " leg left its workspace (the run diverged): " + what + " " +
                            describe_state(t, state, 8),
                        t, std::move(x), kLegNames[leg], joint, value);
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

}  // namespace

void check_joint_speeds(double t, const StateVector<8>& x) {
  for (int leg = 0; leg < 2; ++leg) {
    for (int j = 0; j < 2; ++j) {
      const double speed = x[4 * leg + 2 + j];
      if (std::abs(speed) > kMaxJointSpeed) {
        diverged("joint " + std::to_string(j + 1) + "'s speed dq" + std::to_string(j + 1) + " = " +
                     number(speed) + " rad/s is beyond " + number(kMaxJointSpeed) + " rad/s",
                 t, x.data(), leg, j + 1, speed);
      }
    }
  }
}

void check_joint_errors(const OutputRow& row) {
  const Vector2* errors[] = {&row.em, &row.es};
  const char* symbols[] = {"em", "es"};
  for (int leg = 0; leg < 2; ++leg) {
    for (int j = 0; j < 2; ++j) {
      const double error = (*errors[leg])[j];
      if (std::abs(error) > kMaxJointError) {
        const double x[8] = {row.qm[0], row.qm[1], row.dqm[0], row.dqm[1],
                             row.qs[0], row.qs[1], row.dqs[0], row.dqs[1]};
        diverged("joint " + std::to_string(j + 1) + " is " + number(std::abs(error)) +
                     " rad from its reference (" + symbols[leg] + std::to_string(j + 1) + " = " +
                     number(error) + " rad), beyond " + number(kMaxJointError) + " rad",
                 row.t, x, leg, j + 1, error);
      }
    }
  }
}

OutputTimeGrid::OutputTimeGrid(double duration, double output_dt) noexcept
    : intervals_(static_cast<std::size_t>(fixed_step_count(duration, output_dt))),
      duration_(duration),
      output_dt_(output_dt) {}

std::vector<double> output_times(double duration, double output_dt) {
  const OutputTimeGrid grid(duration, output_dt);
  std::vector<double> times(grid.size());
  for (std::size_t k = 0; k < times.size(); ++k) times[k] = grid[k];
  return times;
}

void add_other_leg(const Scenario& scenario, SimulationResult& result) {
  const std::optional<RecordedTrajectory> other = make_other_leg(scenario);
  if (result.gait.size() != result.rows.size()) {
    // A fixed delay: the period is the scenario's, trusted from the start.
    const double period = scenario.sync.mode == SyncMode::anti_phase ? scenario.period() : 0.0;
    result.gait.assign(result.rows.size(), GaitRow{});
    for (std::size_t i = 0; i < result.rows.size(); ++i) {
      GaitRow& gait = result.gait[i];
      gait.period = period;
      gait.period_trusted = true;
      gait.cycle_phase = period > 0.0 ? std::fmod(result.rows[i].t, period) / period : 0.0;
    }
  }
  if (!other) return;
  result.has_other_leg = true;
  for (std::size_t i = 0; i < result.rows.size(); ++i) {
    result.gait[i].other_leg_q = other->evaluate(result.rows[i].t).joints.q;
  }
}

SimulationResult simulate(const Scenario& scenario, const SimulationOptions& options) {
  // A bound on the work of one run: a discontinuous law (`sign` switching) at a tight
  // tolerance can make an adaptive method take ever smaller steps without end.
  if (scenario.sampled) return simulate_sampled(scenario, options);
  SimulationResult result;
  result.warnings = validate_settings(scenario);
  const std::shared_ptr<const MasterTrajectory> shared = internal::shared_trajectory(scenario);
  const MasterTrajectory& trajectory = *shared;
  if (scenario.simulation.integrator == IntegratorKind::rk4) {
    // A fixed step beyond the stability limit does not always blow up: the saturation keeps
    // the state bounded and the slave silently chatters. Say so before the run.
    // Eigenvalues only (no sampled-controller analysis): a few milliseconds before the run.
    for (std::string& warning :
         stability_warnings(scenario, stiffness_along_path(scenario, 200, /*sampled_controller=*/false))) {
      result.warnings.push_back(std::move(warning));
    }
  }
  // SCENARIO.md's wall_time_s: from the checked scenario to the rows in memory.
  const RunClock clock;
  MasterHistory history;
  ClosedLoop loop(scenario, trajectory, &history);
  loop.track_regressor_bounds(options.regressor_bounds);
  internal::MemoizedLoop memoized(loop);  // for the Rosenbrock methods' linearizations
  const SimulationSettings& sim = scenario.simulation;
  const double duration = sim.duration;
  result.delay = loop.delay();
  const bool anti_phase = scenario.sync.mode == SyncMode::anti_phase;

  const OutputTimeGrid times(duration, sim.output_dt);
  result.rows.reserve(times.size());
  std::size_t next_row = 0;

  ClosedLoopState x = initial_state(scenario, trajectory);

  const auto on_step = [&](const DenseStep<8>& step) {
    if (anti_phase) history.append(step);
    const double t1 = step.t1();
    check_joint_speeds(t1, x);  // x is the step's end state already
    while (next_row < times.size() && times[next_row] <= t1) {
      const double t = times[next_row++];
      result.rows.push_back(loop.observe(t, step(t)));
      check_joint_errors(result.rows.back());
    }
    if (options.progress) options.progress(t1);
  };

  // Segment boundaries: every multiple of the delay in anti-phase, else the whole run.
  std::vector<double> boundaries{0.0};
  if (anti_phase && result.delay > 0.0) {
    for (double b = result.delay; b < duration * (1.0 - 1e-12); b += result.delay) boundaries.push_back(b);
  }
  boundaries.push_back(duration);

  AdaptiveOptions adaptive;
  if (is_adaptive(sim.integrator)) {
    adaptive.rtol = *sim.rtol;
    adaptive.atol = *sim.atol;
    // ode45's default, a tenth of the whole run (not of a segment).
    adaptive.max_step = sim.max_step ? *sim.max_step : 0.1 * duration;
    adaptive.max_steps = kMaxStepsPerRun;
  }
  for (std::size_t s = 0; s + 1 < boundaries.size(); ++s) {
    const double t0 = boundaries[s];
    const double t1 = boundaries[s + 1];
    // This segment reads the master back to t0 - delay at the earliest.
    if (anti_phase) history.discard_before(t0 - result.delay);
    // At a multiple of the delay the slave's reference starts replaying a new stretch of the
    // master's past (at the first, its start transient, where the reference leaves the
    // initial posture): the slope at t0 says nothing of it, so ode45's first-step rule can
    // take a step across the whole transient. The segment's first step is instead the
    // master's own step at t0 - delay, the time scale of what the reference does next.
    if (anti_phase && s > 0 && is_adaptive(sim.integrator)) {
      adaptive.initial_step = history.step_size_at(t0 - result.delay);
    }
    internal::integrate_with<8>(sim.integrator, loop, memoized, x, t0, t1, adaptive, sim.step,
                                result.statistics, on_step);
  }
  // Rounding may leave the last output time a hair past the last step's end.
  while (next_row < times.size()) {
    result.rows.push_back(loop.observe(times[next_row++], x));
    check_joint_errors(result.rows.back());
  }

  result.master_regressor_bound = loop.master_regressor_bound();
  result.slave_regressor_bound = loop.slave_regressor_bound();
  result.wall_time_s = clock.wall_s();
  result.cpu_time_s = clock.cpu_s();
  if (options.stiffness_points > 0) {
    result.stiffness = stiffness_at_rows(loop, result.rows, options.stiffness_points, "along the run");
  }
  if (recorded_path(scenario) != nullptr) add_other_leg(scenario, result);
  return result;
}

}  // namespace legsync
