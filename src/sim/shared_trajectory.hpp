// The master's trajectory of a run, shared with the thread's last run that had the same one.
#pragma once

#include <memory>

#include "legsync/scenario/scenario.hpp"
#include "legsync/trajectory/master_trajectory.hpp"

namespace legsync::internal {

/// make_trajectory(scenario), or the calling thread's last circle trajectory if this scenario's
/// is the same: the same path, master leg lengths (all the inverse kinematics uses) and
/// duration. The trajectory is a function of these alone, built deterministically, so the
/// run is bit for bit the one a fresh build gives; a sweep's cases mostly vary the slave, the
/// gains or the integrator, and building the path table is a good part of a short run
/// (docs/performance.md). Recorded motions are built afresh.
[[nodiscard]] std::shared_ptr<const MasterTrajectory> shared_trajectory(const Scenario& scenario);

}  // namespace legsync::internal
