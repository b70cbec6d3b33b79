#include "legsync/scenario/scenario.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include "legsync/control/gain_design.hpp"

namespace legsync {
namespace {

/// A circle's PathError as the ScenarioError of key "trajectory" (its message starts with
/// "trajectory: ", kept as the key).
ScenarioError path_refusal(const PathError& error) {
  const std::string message = error.what();
  const std::string prefix = "trajectory: ";
  return ScenarioError("trajectory", message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message);
}

std::string number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

void require(bool condition, const std::string& key, double value, const std::string& expected) {
  if (!condition) throw ScenarioError(key, "got " + number(value) + ", expected " + expected);
}

void require_positive(const std::string& key, double value) {
  require(std::isfinite(value) && value > 0.0, key, value, "a finite number > 0");
}

void require_finite(const std::string& key, const Vector2& value) {
  for (int i = 0; i < 2; ++i) {
    require(std::isfinite(value[i]), key + "[" + std::to_string(i) + "]", value[i], "a finite number");
  }
}

void validate_controller(const std::string& leg, const LegSetup& setup, std::vector<std::string>& warnings) {
  const std::string prefix = leg + ".controller.";
  const SlidingModeParameters& c = setup.controller;
  for (int i = 0; i < 2; ++i) require_positive(prefix + "lambda[" + std::to_string(i) + "]", c.lambda[i]);
  // Checked also under `sign`, which ignores it: a value given is a value meant.
  require_positive(prefix + "boundary_layer", c.boundary_layer);
  if (c.gain == GainType::constant) {
    for (int i = 0; i < 2; ++i) require_positive(prefix + "k[" + std::to_string(i) + "]", c.k[i]);
  }
  if (c.gain == GainType::regressor || setup.bounds_given) {
    for (int j = 0; j < 4; ++j) {
      require(std::isfinite(c.pbar[j]) && c.pbar[j] >= 0.0, prefix + "pbar[" + std::to_string(j) + "]",
              c.pbar[j], "a finite number >= 0");
    }
    require(std::isfinite(c.xi) && c.xi >= 0.0, prefix + "xi", c.xi, "a finite number >= 0");
    for (const UnboundedParameter& u : unbounded_parameters(setup.leg, c.pbar)) {
      warnings.push_back(prefix + "pbar[" + std::to_string(u.index) + "] = " + number(u.bound) +
                         " does not bound |" + u.name + "| = " + number(u.magnitude) + " of the " + leg +
                         " leg: eq. 28 no longer guarantees sliding (MODEL.md, erratum 6)");
    }
  }
  require_finite(leg + ".initial.q", setup.initial_q);
  require_finite(leg + ".initial.dq", setup.initial_dq);
  // A start outside the workspace would be a run diverged at t = 0.
  for (int i = 0; i < 2; ++i) {
    require(std::abs(setup.initial_dq[i]) <= kMaxJointSpeed, leg + ".initial.dq[" + std::to_string(i) + "]",
            setup.initial_dq[i],
            "a speed within +-" + number(kMaxJointSpeed) + " rad/s (the leg's workspace)");
    require(std::abs(setup.initial_q[i]) <= kMaxJointError, leg + ".initial.q[" + std::to_string(i) + "]",
            setup.initial_q[i], "an angle within +-" + number(kMaxJointError) + " rad (the leg's workspace)");
  }
}

}  // namespace

double Scenario::period() const noexcept {
  if (sync.estimate_period) return sync.estimator.initial_period;
  if (sync.period) return *sync.period;
  if (const CirclePath* circle = circle_path(*this)) return circle->period();
  return std::numeric_limits<double>::infinity();
}

double Scenario::delay() const noexcept { return sync.mode == SyncMode::anti_phase ? 0.5 * period() : 0.0; }

std::vector<std::string> validate(const Scenario& scenario) {
  std::vector<std::string> warnings = validate_settings(scenario);
  if (const CirclePath* circle = circle_path(scenario)) {
    // The check alone, in closed form: the table a run needs is built by make_trajectory.
    try {
      CircleTrajectory::check_path(*circle, scenario.master.leg, scenario.simulation.duration);
    } catch (const PathError& error) {
      throw path_refusal(error);
    }
  } else {
    (void)make_trajectory(scenario);
  }
  return warnings;
}

std::vector<std::string> validate_settings(const Scenario& scenario) {
  std::vector<std::string> warnings;
  const SimulationSettings& sim = scenario.simulation;
  require_positive("simulation.duration", sim.duration);
  require_positive("simulation.output_dt", sim.output_dt);
  // A bound on the table's size, so a typo in output_dt cannot fill the disk.
  constexpr double kMaxRows = 5e7;
  require(sim.duration / sim.output_dt <= kMaxRows, "simulation.output_dt", sim.output_dt,
          "at most " + number(kMaxRows) + " rows over the duration (" + number(sim.duration) + " s)");
  // Every key that is present is range-checked, also one the chosen integrator ignores.
  if (sim.rtol) {
    // ode45 raises a smaller rtol to 100 eps: below it the error test is rounding.
    require(std::isfinite(*sim.rtol) && *sim.rtol >= 100.0 * std::numeric_limits<double>::epsilon(),
            "simulation.rtol", *sim.rtol, "a finite number >= 2.2e-14 (100 machine epsilons)");
  }
  if (sim.atol) require_positive("simulation.atol", *sim.atol);
  if (sim.max_step) require_positive("simulation.max_step", *sim.max_step);
  if (sim.step) require_positive("simulation.step", *sim.step);
  // (Built by appending: GCC 12 warns falsely (-Wrestrict) on "\"" + std::string + "\"".)
  std::string integrator(1, '"');
  integrator.append(to_string(sim.integrator)).push_back('"');
  if (is_adaptive(sim.integrator)) {
    if (!sim.rtol) throw ScenarioError("simulation.rtol", "required for integrator " + integrator);
    if (!sim.atol) throw ScenarioError("simulation.atol", "required for integrator " + integrator);
    if (sim.step) warnings.push_back("simulation.step is ignored by the adaptive integrator " + integrator);
  } else {
    if (!sim.step) throw ScenarioError("simulation.step", "required for integrator " + integrator);
    if (sim.rtol || sim.atol || sim.max_step) {
      warnings.push_back("simulation.rtol, atol and max_step are ignored by the fixed-step integrator " +
                         integrator);
    }
  }

  if (const CirclePath* circle = circle_path(scenario)) {
    const CirclePath& path = *circle;
    require_finite("trajectory.center", path.center);
    require_positive("trajectory.radius", path.radius);
    require(std::isfinite(path.omega), "trajectory.omega", path.omega, "a finite number");
    // The desired foot's acceleration is radius omega^2 (MODEL.md, the circle's derivatives);
    // beyond a double's range the reference is infinite and the run meaningless.
    require(std::isfinite(path.radius * path.omega * path.omega), "trajectory.omega", path.omega,
            "a finite foot acceleration radius * omega^2 (|omega| below about 1e154 rad/s)");
    require(std::isfinite(path.phase), "trajectory.phase", path.phase, "a finite number");
    require(path.knee == 1 || path.knee == -1, "trajectory.knee", path.knee, "1 or -1");
    if (scenario.sync.mode == SyncMode::anti_phase && !scenario.sync.period && path.omega == 0.0) {
      throw ScenarioError(
          "sync.period",
          "required for mode \"anti-phase\" when trajectory.omega = 0 (the path has no period)");
    }
  } else {
    const RecordedPath& recorded = *recorded_path(scenario);
    const RecordedMotionSpec& motion = recorded.motion;
    for (int j = 0; j < 2; ++j) {
      const auto key = [j](std::string name) {
        return name.append("[").append(std::to_string(j)).append("]");
      };
      const JointColumn& joint = motion.joints[static_cast<std::size_t>(j)];
      require(joint.sign == 1.0 || joint.sign == -1.0, key("trajectory.sign"), joint.sign, "1 or -1");
      require(std::isfinite(joint.offset), key("trajectory.offset"), joint.offset, "a finite number");
    }
    require(std::isfinite(motion.start_time), "trajectory.start", motion.start_time, "a finite number");
    require(std::isfinite(motion.cutoff_hz) && motion.cutoff_hz >= 0.0, "trajectory.cutoff", motion.cutoff_hz,
            "a finite number >= 0 (Hz; 0 turns the filter off)");
    if (recorded.recording == nullptr) throw ScenarioError("trajectory.file", "the recording was not read");
    if (scenario.sync.mode == SyncMode::anti_phase && !scenario.sync.period &&
        !scenario.sync.estimate_period) {
      throw ScenarioError("sync.period",
                          "required for mode \"anti-phase\" with a recorded trajectory (a record has no "
                          "declared period; give the gait period in s)");
    }
  }

  if (scenario.sync.period) require_positive("sync.period", *scenario.sync.period);
  if (scenario.sync.mode == SyncMode::phase && scenario.sync.period) {
    warnings.push_back("sync.period is ignored in mode \"phase\"");
  }
  require_positive("metrics.sync_tolerance", scenario.sync_tolerance);
  if (scenario.sampled) {
    const SampledControlSettings& sampled = *scenario.sampled;
    const double rate = sampled.rate;
    require(std::isfinite(rate) && rate > 0.0 && rate <= 1e6, "slave.controller.rate", rate,
            "a rate > 0 and <= 1e6 Hz");
    require(rate * sim.duration <= 5e7, "slave.controller.rate", rate,
            "at most 5e7 samples in the run (rate x duration)");
    // The components' own rules, named by their scenario keys.
    const auto check = [](const std::string& table, auto&& validate_component) {
      try {
        validate_component();
      } catch (const SensingParameterError& error) {
        throw ScenarioError(table + "." + error.parameter(), error.what());
      }
    };
    if (sampled.master_sensors) {
      check("master.sensors", [&] { validate_sensor_parameters(*sampled.master_sensors); });
      check("master.differentiator", [&] { validate_levant_parameters(sampled.master_differentiator); });
    }
    if (sampled.slave_sensors) {
      check("slave.sensors", [&] { validate_sensor_parameters(*sampled.slave_sensors); });
      check("slave.differentiator", [&] { validate_levant_parameters(sampled.slave_differentiator); });
    }
    check("slave.actuator", [&] { (void)ActuatorLimits(sampled.actuator); });
    if (sampled.watchdog) check("slave.watchdog", [&] { validate_watchdog_parameters(*sampled.watchdog); });
  }
  if (scenario.sync.estimate_period) {
    if (!scenario.sampled) {
      throw ScenarioError("sync.estimator", "needs a sampled controller: give slave.controller.rate (Hz)");
    }
    if (scenario.sync.mode != SyncMode::anti_phase) {
      throw ScenarioError("sync.estimator", "is for mode \"anti-phase\" (in phase there is no delay)");
    }
    PeriodEstimatorParameters estimator = scenario.sync.estimator;
    estimator.sample_interval = 1.0 / scenario.sampled->rate;
    try {
      validate_period_estimator_parameters(estimator);
    } catch (const SyncParameterError& error) {
      throw ScenarioError("sync." + error.parameter(), error.what());
    }
    if (scenario.sync.period)
      warnings.push_back("sync.period is not used: sync.estimator estimates the period");
  }

  // A driven master plays its record back: no law of its own to check.
  if (scenario.master_mode == MasterMode::controlled)
    validate_controller("master", scenario.master, warnings);
  validate_controller("slave", scenario.slave, warnings);
  return warnings;
}

namespace {

RecordedTrajectory recorded_trajectory(const RecordedPath& recorded, const std::array<JointColumn, 2>& joints,
                                       double duration, const std::string& key) {
  if (recorded.recording == nullptr) throw ScenarioError("trajectory.file", "the recording was not read");
  RecordedMotionSpec spec = recorded.motion;
  spec.joints = joints;
  spec.duration = duration;
  try {
    return RecordedTrajectory(*recorded.recording, spec);
  } catch (const RecordingError& error) {
    throw ScenarioError(key, error.what());
  }
}

}  // namespace

std::optional<RecordedTrajectory> make_other_leg(const Scenario& scenario) {
  const RecordedPath* recorded = recorded_path(scenario);
  if (recorded == nullptr || !recorded->other_leg) return std::nullopt;
  return recorded_trajectory(*recorded, *recorded->other_leg, scenario.simulation.duration,
                             "trajectory.compare");
}

MasterTrajectory make_trajectory(const Scenario& scenario) {
  if (const RecordedPath* recorded = recorded_path(scenario)) {
    return MasterTrajectory(
        recorded_trajectory(*recorded, recorded->motion.joints, scenario.simulation.duration, "trajectory"),
        scenario.master.leg);
  }
  try {
    return MasterTrajectory(
        CircleTrajectory(*circle_path(scenario), scenario.master.leg, scenario.simulation.duration));
  } catch (const PathError& error) {
    throw path_refusal(error);
  }
}

std::string_view to_string(IntegratorKind kind) noexcept {
  switch (kind) {
    case IntegratorKind::dopri5:
      return "dopri5";
    case IntegratorKind::rk4:
      return "rk4";
    case IntegratorKind::rosenbrock23:
      return "rosenbrock23";
    case IntegratorKind::rodas4:
      return "rodas4";
    case IntegratorKind::rodas3:
      return "rodas3";
  }
  return "?";
}

std::optional<IntegratorKind> integrator_from_string(std::string_view name) noexcept {
  for (IntegratorKind kind : {IntegratorKind::dopri5, IntegratorKind::rk4, IntegratorKind::rosenbrock23,
                              IntegratorKind::rodas4, IntegratorKind::rodas3}) {
    if (to_string(kind) == name) return kind;
  }
  return std::nullopt;
}

std::string_view to_string(MasterMode mode) noexcept {
  switch (mode) {
    case MasterMode::controlled:
      return "controlled";
    case MasterMode::driven:
      return "driven";
  }
  return "?";
}

std::string_view to_string(SyncMode mode) noexcept {
  switch (mode) {
    case SyncMode::phase:
      return "phase";
    case SyncMode::anti_phase:
      return "anti-phase";
  }
  return "?";
}

}  // namespace legsync
