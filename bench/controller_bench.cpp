// The cost of one SlidingModeController::update (include/legsync/control/controller.hpp),
// the call a 1 kHz prosthesis loop makes every millisecond, on the paper scenario's legs:
// with the constant gain (the paper's) and the on-line regressor gain of eq. 28, against the
// bare law sliding_mode_control it wraps (the difference is the non-finite guard and the
// status). The inputs cycle through 1024 pre-drawn states and references, inside and
// outside the boundary layer, so nothing is constant-folded and the branches are realistic.
#include <benchmark/benchmark.h>

#include <array>
#include <random>

#include "legsync/control/controller.hpp"
#include "legsync/io/scenario_reader.hpp"

namespace legsync {
namespace {

constexpr std::size_t kInputs = 1024;

struct Inputs {
  std::array<MeasuredJointState, kInputs> states;
  std::array<JointReference, kInputs> references;
};

const Inputs& inputs() {
  static const Inputs drawn = [] {
    Inputs in;
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> q1(-1.7, -1.4), q2(1.5, 1.8), dq(-1.0, 1.0), offset(-0.02, 0.02),
        ddq(-5.0, 5.0);
    for (std::size_t i = 0; i < kInputs; ++i) {
      in.states[i].q = {q1(rng), q2(rng)};
      in.states[i].dq = {dq(rng), dq(rng)};
      in.references[i].q = in.states[i].q + Vector2(offset(rng), offset(rng));
      in.references[i].dq = in.states[i].dq + Vector2(offset(rng), offset(rng));
      in.references[i].ddq = {ddq(rng), ddq(rng)};
    }
    return in;
  }();
  return drawn;
}

SlidingModeParameters slave_parameters(GainType gain) {
  const Scenario scenario = paper_scenario();
  SlidingModeParameters p = scenario.slave.controller;
  p.gain = gain;
  p.pbar = scenario.slave.leg.p().cwiseAbs().array() + 0.5;
  p.xi = 0.1;
  return p;
}

void controller_update(benchmark::State& state, GainType gain) {
  const Scenario scenario = paper_scenario();
  const SlidingModeController controller(scenario.slave.leg, slave_parameters(gain));
  const Inputs& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    ControllerOutput out = controller.update(in.states[i], in.references[i]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kInputs;
  }
  state.SetItemsProcessed(state.iterations());
}

void bare_law(benchmark::State& state, GainType gain) {
  const Scenario scenario = paper_scenario();
  const LegModel leg = scenario.slave.leg;
  const SlidingModeParameters params = slave_parameters(gain);
  const Inputs& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    SlidingModeOutput out =
        sliding_mode_control(params, leg, in.states[i].q, in.states[i].dq, in.references[i]);
    benchmark::DoNotOptimize(out);
    i = (i + 1) % kInputs;
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(controller_update, constant_gain, GainType::constant);
BENCHMARK_CAPTURE(controller_update, regressor_gain, GainType::regressor);
BENCHMARK_CAPTURE(bare_law, constant_gain, GainType::constant);
BENCHMARK_CAPTURE(bare_law, regressor_gain, GainType::regressor);

}  // namespace
}  // namespace legsync
