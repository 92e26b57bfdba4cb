#include "planner/planner_fixture.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <sstream>

namespace stewart::test {

namespace {

// Building the paper rig's map takes about a second (over a minute under ASan) and every gtest case runs
// in its own process under ctest, so the first process saves it next to the test binaries and the others
// load it (WorkspaceMap::load checks the fingerprint; anything wrong with the file means a rebuild).
WorkspaceMap cached_map(const Kinematics& kin, const WorkspaceConfig& cfg) {
  const std::string path = std::string(STEWART_TEST_CACHE_DIR) + "/paper-rig-test.map";
  try {
    return WorkspaceMap::load(path, kin, cfg);
  } catch (const std::exception&) {
  }
  WorkspaceMap map = WorkspaceMap::build(kin, cfg);
  const std::string tmp = path + "." + std::to_string(::getpid());
  try {
    map.save(tmp);
    std::rename(tmp.c_str(), path.c_str());  // atomic: a concurrent reader sees the old or the new file
  } catch (const std::exception&) {
    std::remove(tmp.c_str());
  }
  return map;
}

}  // namespace

const PlannerRig& planner_rig() {
  static const PlannerRig rig = [] {
    const RigConfig& cfg = paper_rig();
    Kinematics kin(cfg.geometry);
    WorkspaceMap map = cached_map(kin, cfg.workspace);
    VelocityRegulation reg(cfg.regulation, &map.stats());
    return PlannerRig{kin, std::move(map), reg, planner::load_planner_config(ConfigNode::load_file(paper_rig_path()))};
  }();
  return rig;
}

planner::PreparedMove prepared_move(const planner::Planner& p, const Pose& from, const Pose& target,
                                    double duration) {
  const auto checked = p.validate_move({target, duration, 1}, from);
  EXPECT_TRUE(checked.ok()) << checked.reason;
  return checked.value;
}

std::string check_row(const planner::Planner& p, const planner::PlannerOutput& row,
                      const planner::PlannerOutput* previous) {
  std::ostringstream why;
  const LegLimits& lim = p.kinematics().limits();
  const double ts = p.config().ts;
  if (!row.pose.allFinite() || !row.lengths.allFinite() || !row.velocities.allFinite() ||
      !row.accelerations.allFinite() || !std::isfinite(row.s) || !std::isfinite(row.sdot) ||
      !std::isfinite(row.sddot)) {
    why << "non-finite output; ";
  }
  const double vmax = row.velocities.cwiseAbs().maxCoeff();
  if (vmax > lim.velocity * (1 + 1e-9)) why << "leg velocity " << vmax << " > " << lim.velocity << "; ";
  const double amax = row.accelerations.cwiseAbs().maxCoeff();
  if (amax > lim.acceleration * (1 + 1e-6) && !row.infeasible) {
    why << "leg acceleration " << amax << " > " << lim.acceleration << " on a cycle not flagged infeasible; ";
  }
  if (row.acceleration_violation != (amax > lim.acceleration * (1 + p.config().violation_tolerance))) {
    why << "acceleration_violation flag wrong; ";
  }
  if (row.lengths.minCoeff() < lim.stroke_min || row.lengths.maxCoeff() > lim.stroke_max) {
    why << "stroke exceeded: " << row.lengths.transpose() << "; ";
  }
  planner::PathPoint on;
  p.path().eval(row.s, on);
  if ((on.pose - row.pose).cwiseAbs().maxCoeff() > 1e-12) why << "pose is not P(s) of the current path; ";
  if (row.s < p.path().s_begin() - 1e-12 || row.s > row.s_end + 1e-12) why << "s outside the known path; ";
  if (previous != nullptr) {
    // One cycle of the acceleration limit, plus the second-order (jerk) term: within a cycle sddot is
    // constant but T' and T'' move, so the leg acceleration drifts from the sampled one by O(Ts); 25 % allowance (a velocity discontinuity would be orders of magnitude larger).
    const double dv = (row.velocities - previous->velocities).cwiseAbs().maxCoeff();
    if (dv > lim.acceleration * ts * 1.25 + 1e-7 && !previous->infeasible) {
      why << "leg velocity step " << dv << " > one cycle of the acceleration limit; ";
    }
    const double dl = (row.lengths - previous->lengths).cwiseAbs().maxCoeff();
    if (dl > lim.velocity * ts * 1.001 + 1e-9) why << "leg length step " << dl << "; ";
  }
  return why.str();
}

}  // namespace stewart::test
