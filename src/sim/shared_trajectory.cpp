#include "shared_trajectory.hpp"

namespace legsync::internal {
namespace {

/// Everything a CircleTrajectory is made from.
struct CircleKey {
  CirclePath path;
  double l1 = 0.0, l2 = 0.0, duration = 0.0;

  friend bool operator==(const CircleKey& a, const CircleKey& b) = default;
};

struct LastCircle {
  CircleKey key;
  std::shared_ptr<const MasterTrajectory> trajectory;
};
thread_local LastCircle last_circle;

}  // namespace

std::shared_ptr<const MasterTrajectory> shared_trajectory(const Scenario& scenario) {
  const CirclePath* circle = circle_path(scenario);
  if (circle == nullptr) return std::make_shared<const MasterTrajectory>(make_trajectory(scenario));
  const CircleKey key{*circle, scenario.master.leg.l1(), scenario.master.leg.l2(),
                      scenario.simulation.duration};
  if (last_circle.trajectory == nullptr || !(last_circle.key == key)) {
    // Built before the old one is let go: a refused path (ScenarioError) keeps it.
    last_circle.trajectory = std::make_shared<const MasterTrajectory>(make_trajectory(scenario));
    last_circle.key = key;
  }
  return last_circle.trajectory;
}

}  // namespace legsync::internal
