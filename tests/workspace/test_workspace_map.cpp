// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The workspace map of the paper's rig: nesting on every cell, agreement with direct feasibility checks,
// known outside poses, the start-up check of the rated region, save/load and statistics.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include "kinematics/paper_rig.hpp"
#include "stewart/workspace/workspace_map.hpp"
#include "support/allocation_counter.hpp"
#include "support/error_of.hpp"

namespace stewart {
namespace {

const Kinematics& kin() {
  static const Kinematics k(test::paper_rig().geometry);
  return k;
}

const WorkspaceMap& paper_map() {
  static const WorkspaceMap map = WorkspaceMap::build(kin(), test::paper_rig().workspace);
  return map;
}

using test::error_of;

// The build time is a benchmark figure (bench_kinematics BM_WorkspaceMapBuild, docs/kinematics.md), not a
// test assertion: this checks the grid's shape and that it holds the whole reachable workspace.
TEST(WorkspaceMap, GridCoversTheReachableWorkspace) {
  const WorkspaceMap& map = paper_map();
  EXPECT_EQ(map.nx(), 101);
  EXPECT_EQ(map.ny(), 101);
  EXPECT_EQ(map.nz(), 46);
  EXPECT_FALSE(map.stats().reachable_touches_boundary) << "the grid cuts the reachable workspace off";
}

TEST(WorkspaceMap, LevelsAreNestedOnEveryCell) {
  const WorkspaceMap& map = paper_map();
  const RatedRegion& rated = test::paper_rig().workspace.rated;
  std::size_t counts[4] = {0, 0, 0, 0};
  for (int iz = 0; iz < map.nz(); ++iz)
    for (int iy = 0; iy < map.ny(); ++iy)
      for (int ix = 0; ix < map.nx(); ++ix) {
        const WorkspaceLevel level = map.level(ix, iy, iz);
        const bool reach = map.reachable(ix, iy, iz), total = map.total_orientation(ix, iy, iz);
        ++counts[static_cast<int>(level)];
        ASSERT_TRUE(!total || reach) << ix << " " << iy << " " << iz;  // total within reachable
        const bool in_rated = rated.contains(map.cell_centre(ix, iy, iz));
        ASSERT_TRUE(!in_rated || total) << "rated cell not total-orientation";  // rated within total
        const WorkspaceLevel expected = in_rated ? WorkspaceLevel::kRated
                                        : total  ? WorkspaceLevel::kTotalOrientation
                                        : reach  ? WorkspaceLevel::kReachable
                                                 : WorkspaceLevel::kOutside;
        ASSERT_EQ(level, expected);
        ASSERT_EQ(map.classify(map.cell_centre(ix, iy, iz)), level);
      }
  for (int k = 0; k < 4; ++k) {
    EXPECT_GT(counts[k], 0u) << "level " << k;
    EXPECT_EQ(counts[k], map.stats().cells[k]);
  }
  const auto& v = map.stats().region_volume;
  EXPECT_GT(v[1], v[2]);
  EXPECT_GT(v[2], v[3]);
  EXPECT_GT(v[3], 0.0);
}

TEST(WorkspaceMap, AgreesWithDirectFeasibilityChecks) {
  // An independent evaluation through Kinematics::feasible on the same orientation samples.
  const WorkspaceMap& map = paper_map();
  const OrientationRange& r = test::paper_rig().workspace.orientation;
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> cx(0, map.nx() - 1), cy(0, map.ny() - 1), cz(0, map.nz() - 1);
  for (int n = 0; n < 3000; ++n) {
    const int ix = cx(rng), iy = cy(rng), iz = cz(rng);
    bool any = false, all = true;
    for (int a = 0; a < r.samples; ++a)
      for (int b = 0; b < r.samples; ++b)
        for (int c = 0; c < r.samples; ++c) {
          Pose x = kin().geometry().neutral_pose;
          x.head<3>() = map.cell_centre(ix, iy, iz);
          const double step = 2.0 / (r.samples - 1);
          x[3] += r.roll_max * (-1 + a * step);
          x[4] += r.pitch_max * (-1 + b * step);
          x[5] += r.yaw_max * (-1 + c * step);
          const bool ok = kin().feasible(x);
          any = any || ok;
          all = all && ok;
        }
    ASSERT_EQ(map.reachable(ix, iy, iz), any) << ix << " " << iy << " " << iz;
    ASSERT_EQ(map.total_orientation(ix, iy, iz), all && any) << ix << " " << iy << " " << iz;
  }
}

TEST(WorkspaceMap, KnownPositions) {
  const WorkspaceMap& map = paper_map();
  const Pose neutral = kin().geometry().neutral_pose;
  EXPECT_EQ(map.classify(neutral.head<3>()), WorkspaceLevel::kRated);
  // 2.05 m up: at the neutral orientation the legs are 2.17 m > stroke_max, and no +-5 deg tilt fixes that.
  EXPECT_EQ(map.classify(Vec3(0, 0, 2.05)), WorkspaceLevel::kOutside);
  Pose high = neutral;
  high[2] = 1.97;
  EXPECT_FALSE(kin().feasible(high));
  EXPECT_EQ(map.classify(high.head<3>()), WorkspaceLevel::kOutside);
  EXPECT_EQ(map.classify(Vec3(0, 0, 1.22)), WorkspaceLevel::kReachable);  // low: legs short, tilt still ok
  EXPECT_EQ(map.classify(Vec3(0.9, 0.0, 1.6)), WorkspaceLevel::kOutside);
  EXPECT_EQ(map.classify(Vec3(0.3, 0.0, 1.6)), WorkspaceLevel::kTotalOrientation);
  // Outside the grid and NaN.
  EXPECT_EQ(map.classify(Vec3(0, 0, 5)), WorkspaceLevel::kOutside);
  EXPECT_EQ(map.classify(Vec3(-3, 0, 1.6)), WorkspaceLevel::kOutside);
  EXPECT_EQ(map.classify(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 1.6)), WorkspaceLevel::kOutside);
  EXPECT_STREQ(to_string(WorkspaceLevel::kTotalOrientation), "total_orientation");
}

TEST(WorkspaceMap, ClassifyDoesNotAllocate) {
  const WorkspaceMap& map = paper_map();
  test::AllocationGuard guard;
  int sum = 0;
  for (double z = 1.1; z < 2.0; z += 0.01) sum += static_cast<int>(map.classify(Vec3(0.1, -0.1, z)));
  EXPECT_GT(sum, 0);
  EXPECT_EQ(guard.allocations(), 0u);
}

TEST(WorkspaceMap, RejectsARatedRegionNotInsideTotalOrientation) {
  WorkspaceConfig config = test::paper_rig().workspace;
  config.grid.resolution = 0.04;  // coarse: the message is what matters here (and ASan builds are slow)
  config.rated.radius = 0.6;
  const std::string msg = error_of([&] { WorkspaceMap::build(kin(), config); });
  const ConfigLocation& at = config.rated.source;
  EXPECT_EQ(msg.find(fmt::format("{}:{}: workspace.rated: rated region is not inside the total-orientation "
                                 "workspace: ",
                                 at.file, at.line)),
            0u)
      << msg;
  EXPECT_NE(msg.find("is infeasible: leg "), std::string::npos) << msg;

  config = test::paper_rig().workspace;
  config.rated.z_max = 2.3;  // beyond the grid
  EXPECT_NE(error_of([&] { WorkspaceMap::build(kin(), config); }).find("is not inside the workspace grid"),
            std::string::npos);
  config = test::paper_rig().workspace;
  config.rated.radius = 0.001;
  config.rated.z_min = 1.581;
  config.rated.z_max = 1.582;
  EXPECT_NE(error_of([&] { WorkspaceMap::build(kin(), config); }).find("contains no grid cell centre"),
            std::string::npos);
}

TEST(WorkspaceMap, WithoutOrientationRangeTotalEqualsReachable) {
  WorkspaceConfig config = test::paper_rig().workspace;
  config.orientation.roll_max = config.orientation.pitch_max = config.orientation.yaw_max = 0;
  config.grid.resolution = 0.05;
  const WorkspaceMap map = WorkspaceMap::build(kin(), config);
  EXPECT_EQ(map.stats().cells[1], 0u);
  EXPECT_GT(map.stats().cells[2], 0u);
}

TEST(WorkspaceMap, SaveLoadRoundTripAndStaleMapRejected) {
  const WorkspaceMap& map = paper_map();
  const std::string path = (std::filesystem::temp_directory_path() / "stewart_test_map.bin").string();
  map.save(path);
  const WorkspaceMap loaded = WorkspaceMap::load(path, kin(), test::paper_rig().workspace);
  ASSERT_EQ(loaded.cell_count(), map.cell_count());
  for (int iz = 0; iz < map.nz(); ++iz)
    for (int iy = 0; iy < map.ny(); ++iy)
      for (int ix = 0; ix < map.nx(); ++ix) {
        ASSERT_EQ(loaded.level(ix, iy, iz), map.level(ix, iy, iz));
        const float a = loaded.kappa(ix, iy, iz), b = map.kappa(ix, iy, iz);
        ASSERT_TRUE(a == b || (std::isnan(a) && std::isnan(b)));
      }
  EXPECT_EQ(loaded.stats().kappa_percentile[4], map.stats().kappa_percentile[4]);
  WorkspaceConfig with_file = test::paper_rig().workspace;
  with_file.map_file = path;  // start-up loads it instead of building
  const WorkspaceMap created = WorkspaceMap::create(kin(), with_file);
  EXPECT_EQ(created.fingerprint(), map.fingerprint());
  EXPECT_EQ(created.stats().cells[3], map.stats().cells[3]);

  RigGeometry other = test::paper_rig().geometry;
  other.limits.stroke_max = 2.05;
  EXPECT_NE(error_of([&] {
              WorkspaceMap::load(path, Kinematics(other), test::paper_rig().workspace);
            }).find("was built for another geometry or workspace config"),
            std::string::npos);
  WorkspaceConfig moved = test::paper_rig().workspace;
  moved.rated.radius = 0.1;
  EXPECT_NE(error_of([&] { WorkspaceMap::load(path, kin(), moved); }).find("fingerprint"), std::string::npos);

  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 10);
  EXPECT_NE(error_of([&] { WorkspaceMap::load(path, kin(), test::paper_rig().workspace); }).find("truncated"),
            std::string::npos);
  { std::ofstream(path) << "not a map"; }
  EXPECT_NE(error_of([&] {
              WorkspaceMap::load(path, kin(), test::paper_rig().workspace);
            }).find("is not a stewartd workspace map"),
            std::string::npos);
  // Through create() (start-up), a bad configured map file is a ConfigError at workspace.map_file.
  with_file.map_file_source = {"rig.yaml", 12, "workspace.map_file"};
  EXPECT_EQ(test::error_of<ConfigError>([&] { WorkspaceMap::create(kin(), with_file); }),
            "rig.yaml:12: workspace.map_file: '" + path + "' is not a stewartd workspace map (version 1)");
  std::filesystem::remove(path);
  EXPECT_NE(
      error_of([&] { WorkspaceMap::load(path, kin(), test::paper_rig().workspace); }).find("cannot read"),
      std::string::npos);
  EXPECT_EQ(test::error_of<ConfigError>([&] { WorkspaceMap::create(kin(), with_file); }),
            "rig.yaml:12: workspace.map_file: cannot read workspace map '" + path + "'");
  // A name the file system refuses (too long) is the same kind of error, not a filesystem_error.
  with_file.map_file = "/tmp/" + std::string(400, 'm') + ".map";
  EXPECT_NE(test::error_of<ConfigError>([&] {
              WorkspaceMap::create(kin(), with_file);
            }).find("rig.yaml:12: workspace.map_file: cannot read workspace map"),
            std::string::npos);
}

TEST(WorkspaceMap, KappaDistributionMatchesTheDesignNote) {
  const WorkspaceStats& s = paper_map().stats();
  EXPECT_GT(s.kappa_samples, 10000u);
  for (int k = 1; k < 10; ++k) EXPECT_LE(s.kappa_percentile[k - 1], s.kappa_percentile[k]);
  // docs/design.md: kappa about 2.4 .. 3.4 on this rig, so kappa0 = 10 never engages.
  EXPECT_GT(s.kappa_percentile[0], 2.3);
  EXPECT_LT(s.kappa_percentile[9], 3.8);
  EXPECT_GT(s.kappa_min, 2.3);
  EXPECT_LT(s.kappa_max, 3.8);
  EXPECT_LE(s.kappa_min, s.kappa_mean);
  EXPECT_LE(s.kappa_mean, s.kappa_max);
}

}  // namespace
}  // namespace stewart
