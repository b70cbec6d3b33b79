#include "legsync/sim/sampled_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "integrate_with.hpp"
#include "legsync/prosthesis/prosthesis_controller.hpp"
#include "legsync/sim/closed_loop.hpp"
#include "legsync/sim/dormand_prince.hpp"
#include "legsync/sim/run_clock.hpp"
#include "shared_trajectory.hpp"

namespace legsync {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string watchdog_message(const WatchdogEvent& event) {
  std::string text(to_string(event.kind));
  if (event.joint >= 0) text.append(" (joint ").append(std::to_string(event.joint + 1)).append(")");
  return text;
}

}  // namespace

SimulationResult simulate_sampled(const Scenario& scenario, const SimulationOptions& options) {
  SimulationResult result;
  result.warnings = validate_settings(scenario);
  const std::shared_ptr<const MasterTrajectory> shared = internal::shared_trajectory(scenario);
  const MasterTrajectory& trajectory = *shared;
  const SampledControlSettings& sampled = *scenario.sampled;
  ProsthesisController prosthesis(scenario);
  std::optional<LegSensors> master_sensors, slave_sensors;
  if (sampled.master_sensors) master_sensors.emplace(*sampled.master_sensors);
  if (sampled.slave_sensors) slave_sensors.emplace(*sampled.slave_sensors);
  const RunClock clock;

  // The plant: both legs, the master under its own (continuous) law or driven, the slave's
  // torque held. Phase rules inside the loop: the slave's reference is the prosthesis's.
  Scenario plant_scenario = scenario;
  plant_scenario.sync.mode = SyncMode::phase;
  ClosedLoop plant(plant_scenario, trajectory, nullptr);
  const SimulationSettings& sim = scenario.simulation;
  const double duration = sim.duration;
  const double sample_interval = 1.0 / sampled.rate;
  const long samples = fixed_step_count(duration, sample_interval);
  result.delay = scenario.delay();

  const OutputTimeGrid times(duration, sim.output_dt);
  result.rows.reserve(times.size());
  result.gait.reserve(times.size());
  std::size_t next_row = 0;
  ProsthesisOutput held;
  const auto observe = [&](double t, const ClosedLoopState& state) {
    OutputRow row = plant.observe(t, state);
    row.tau_s = held.torque;
    row.qrs = held.reference.q;
    row.es = held.reference.q - row.qs;
    result.rows.push_back(row);
    check_joint_errors(row);  // the leg's workspace (scenario.hpp)
    GaitRow gait;
    gait.period = held.period;
    gait.period_trusted = held.period_trusted;
    gait.cycle_phase = held.cycle_phase;
    gait.safe_state = held.watchdog != WatchdogState::normal;
    result.gait.push_back(gait);
  };

  AdaptiveOptions adaptive;
  if (is_adaptive(sim.integrator)) {
    adaptive.rtol = *sim.rtol;
    adaptive.atol = *sim.atol;
    adaptive.max_step = std::min(sim.max_step ? *sim.max_step : 0.1 * duration, sample_interval);
    adaptive.max_steps = kMaxStepsPerRun;
  }
  const auto integrate = [&](ClosedLoopState& x, double t0, double t1) {
    const auto on_step = [&](const DenseStep<8>& step) {
      const double end = step.t1();
      check_joint_speeds(end, x);  // x is the step's end state already
      // Rows strictly before t1; a row at t1 is written after what happens there.
      while (next_row < times.size() && times[next_row] < t1 && times[next_row] <= end) {
        const double row_time = times[next_row++];
        observe(row_time, step(row_time));
      }
      if (options.progress) options.progress(end);
    };
    internal::integrate_with<8>(sim.integrator, plant, plant, x, t0, t1, adaptive, sim.step,
                                result.statistics, on_step);
  };

  ClosedLoopState x = initial_state(scenario, trajectory);
  double t = 0.0;
  long next_tick = 0;
  bool trusted_logged = false;
  std::size_t watchdog_events_logged = 0;
  std::array<bool, 2> limited = {false, false};
  while (true) {
    // The next instant anything happens: a controller sample or a sensor sample.
    const double tick_time =
        next_tick >= samples ? duration : static_cast<double>(next_tick) * sample_interval;
    const double event = std::min({tick_time, master_sensors ? master_sensors->next_sample_time() : kInfinity,
                                   slave_sensors ? slave_sensors->next_sample_time() : kInfinity});
    if (event > t) {
      integrate(x, t, event);
      t = event;
    }
    if (master_sensors && master_sensors->next_sample_time() <= t * (1.0 + 1e-15) + 1e-12) {
      const ClosedLoopEvaluation now = plant.evaluate(t, x);
      (void)master_sensors->sample(t, now.master_state.head<2>());
    }
    if (slave_sensors && slave_sensors->next_sample_time() <= t * (1.0 + 1e-15) + 1e-12) {
      (void)slave_sensors->sample(t, x.segment<2>(4));
    }
    if (event < tick_time) continue;

    // The controller's sample: measure, compute, hold.
    const ClosedLoopEvaluation now = plant.evaluate(t, x);
    ExactLegState master_exact, slave_exact;
    master_exact.joints.q = now.master_state.head<2>();
    master_exact.joints.dq = now.master_state.tail<2>();
    master_exact.joints.ddq = now.master_acceleration;
    slave_exact.joints.q = x.segment<2>(4);
    slave_exact.joints.dq = x.segment<2>(6);
    SensorReading master_reading, slave_reading;
    if (master_sensors) master_reading = master_sensors->read(t);
    if (slave_sensors) slave_reading = slave_sensors->read(t);
    held = prosthesis.update(t, master_sensors ? &master_reading : nullptr, master_exact,
                             slave_sensors ? &slave_reading : nullptr, slave_exact);
    plant.hold_slave_torque(held.torque);

    // Events, with their times: the estimator's warm-up over, the watchdog's transitions,
    // the first time each joint's torque is limited.
    if (!trusted_logged && held.period_trusted && prosthesis.estimator() != nullptr) {
      result.events.push_back({t, "period_trusted", -1, held.period, "the period estimate is trusted"});
      trusted_logged = true;
    }
    if (const Watchdog* watchdog = prosthesis.watchdog()) {
      const auto events = watchdog->events();
      for (; watchdog_events_logged < events.size(); ++watchdog_events_logged) {
        const WatchdogEvent& e = events[watchdog_events_logged];
        result.events.push_back(
            {e.time, std::string(to_string(e.kind)), e.joint, e.value, watchdog_message(e)});
      }
    }
    for (int j = 0; j < 2; ++j) {
      const TorqueLimit limit = held.limit[static_cast<std::size_t>(j)];
      if (!limited[static_cast<std::size_t>(j)] && limit != TorqueLimit::none) {
        limited[static_cast<std::size_t>(j)] = true;
        result.events.push_back({t, "torque_limited", j, held.torque[j],
                                 "first " + std::string(to_string(limit)) + " limit of the actuator"});
      }
    }
    while (next_row < times.size() && times[next_row] <= t) observe(times[next_row++], x);
    if (next_tick >= samples) break;
    ++next_tick;
  }
  while (next_row < times.size()) observe(times[next_row++], x);

  result.master_regressor_bound = plant.master_regressor_bound();
  result.slave_regressor_bound = plant.slave_regressor_bound();
  result.wall_time_s = clock.wall_s();
  result.cpu_time_s = clock.cpu_s();
  if (recorded_path(scenario) != nullptr) add_other_leg(scenario, result);
  return result;
}

}  // namespace legsync
