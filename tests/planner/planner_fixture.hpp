#pragma once
// The paper's rig with its workspace map and regulation, built once per test binary, and a planner
// runner used by the planner tests (deterministic, property, no-allocation).

#include <functional>

#include "kinematics/paper_rig.hpp"
#include "stewart/planner/planner.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace stewart::test {

struct PlannerRig {
  Kinematics kin;
  WorkspaceMap map;
  VelocityRegulation regulation;
  planner::PlannerConfig config;
};

/// Built on first use (about a second for the map).
const PlannerRig& planner_rig();

/// A validated move from the planner's current pose (fails the test when validation fails).
planner::PreparedMove prepared_move(const planner::Planner& p, const Pose& from, const Pose& target,
                                    double duration = 0.0);

/// Checks every invariant of one output row against the previous one (nullptr for the first row of a
/// run); returns an empty string or what was violated. Invariants: finite; leg velocities within the
/// limit; leg accelerations within the limit unless the row is flagged infeasible; stroke; the pose is
/// P(s) of the planner's current path; leg velocities change by at most one cycle of acceleration.
std::string check_row(const planner::Planner& p, const planner::PlannerOutput& row,
                      const planner::PlannerOutput* previous);

}  // namespace stewart::test
