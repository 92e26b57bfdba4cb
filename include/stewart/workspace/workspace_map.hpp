// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Precomputed 3-D grid of workspace levels (paper section 2.4, docs/design.md "Workspace levels"):
//   reachable         : some orientation of the prescribed range is feasible at the position,
//   total-orientation : every orientation of the range is feasible,
//   rated             : inside the configured rated region (checked at build to be total-orientation).
// Feasible = stroke limits (and joint-angle limits when configured), on the orientation samples of
// OrientationRange. Positions are classified by the cell whose centre is nearest, in O(1).
//
// build()/load()/save() are set-up only (allocate, may throw); classify() and the accessors are
// noexcept and allocation-free (RT-safe).

#include <cstdint>
#include <string>
#include <vector>

#include "stewart/kinematics/kinematics.hpp"
#include "stewart/workspace/workspace_config.hpp"

namespace stewart {

enum class WorkspaceLevel : std::uint8_t { kOutside = 0, kReachable = 1, kTotalOrientation = 2, kRated = 3 };

const char* to_string(WorkspaceLevel level) noexcept;

/// Summary of a map: volumes per level and the kappa distribution over the total-orientation
/// workspace (rated cells included).
struct WorkspaceStats {
  std::size_t cells[4] = {0, 0, 0, 0};  ///< cells per level (exactly that level)
  double cell_volume = 0;               ///< [m^3]
  /// Volume of each region, nested: [1] = reachable (levels >= 1), [2] = total (>= 2), [3] = rated [m^3].
  double region_volume[4] = {0, 0, 0, 0};
  /// kappa at the neutral orientation over the total-orientation cells.
  double kappa_min = 0, kappa_max = 0, kappa_mean = 0;
  /// Percentiles of kappa over the total-orientation workspace (at p = 1, 5, 10, 25, 50, 75, 90, 95, 99,
  /// 100): one orientation per cell drawn uniformly from the range with a fixed seed, at most 40000 cells
  /// (strided), so the same map always reports the same numbers.
  static constexpr double kPercentiles[10] = {1, 5, 10, 25, 50, 75, 90, 95, 99, 100};
  double kappa_percentile[10] = {};
  std::size_t kappa_samples = 0;
  double build_seconds = 0;  ///< time build() or load() took [s]
  /// A reachable cell lies on the grid's outer layer: the grid may cut the reachable workspace off.
  bool reachable_touches_boundary = false;
};

class WorkspaceMap {
 public:
  /// Builds the map (set-up, on all cores; 0.5 s for the paper rig at 2 cm cells). Throws ConfigError naming
  /// config.rated.source when the rated region is not inside the total-orientation workspace or not
  /// inside the grid, and ConfigError for an invalid grid.
  static WorkspaceMap build(const Kinematics& kinematics, const WorkspaceConfig& config);

  /// The one way every program gets its map: load(map_file) when given (a command-line override),
  /// else load(config.map_file) when set, else build(). A configured map file that cannot be read, is
  /// corrupt or stale is a ConfigError at config.map_file_source (workspace.map_file); an override
  /// that fails throws std::runtime_error naming the file.
  static WorkspaceMap create(const Kinematics& kinematics, const WorkspaceConfig& config,
                             const std::string& map_file = {});

  /// Loads a map written by save(). Throws std::runtime_error when the file is unreadable or corrupt,
  /// and when its fingerprint does not match `kinematics` + `config` (stale map).
  static WorkspaceMap load(const std::string& path, const Kinematics& kinematics,
                           const WorkspaceConfig& config);
  /// Writes the map (binary, little-endian, with the fingerprint). Throws std::runtime_error.
  void save(const std::string& path) const;

  /// Level of the cell containing `position` [m, base frame]; kOutside outside the grid. O(1).
  WorkspaceLevel classify(const Vec3& position) const noexcept;

  /// Grid access (for tests, statistics and plots).
  int nx() const noexcept { return n_[0]; }
  int ny() const noexcept { return n_[1]; }
  int nz() const noexcept { return n_[2]; }
  std::size_t cell_count() const noexcept { return levels_.size(); }
  WorkspaceLevel level(int ix, int iy, int iz) const noexcept;
  /// Reachable / total-orientation flags of a cell before the rated region was applied.
  bool reachable(int ix, int iy, int iz) const noexcept;
  bool total_orientation(int ix, int iy, int iz) const noexcept;
  Vec3 cell_centre(int ix, int iy, int iz) const noexcept;
  /// kappa at the cell centre and neutral orientation (NaN when the pose is not stroke-feasible).
  float kappa(int ix, int iy, int iz) const noexcept;

  const GridSpec& grid() const noexcept { return grid_; }
  const WorkspaceStats& stats() const noexcept { return stats_; }
  std::uint64_t fingerprint() const noexcept { return fingerprint_; }

  /// Hash of everything the map depends on (geometry, limits, orientation range, grid, rated region).
  static std::uint64_t fingerprint_of(const RigGeometry& geometry, const WorkspaceConfig& config) noexcept;

 private:
  WorkspaceMap() = default;
  std::size_t index(int ix, int iy, int iz) const noexcept {
    return (static_cast<std::size_t>(iz) * n_[1] + iy) * n_[0] + ix;
  }
  void check_rated_region(const WorkspaceConfig& config) const;  // inside the grid, contains a cell centre
  void apply_rated(const Kinematics& kinematics, const WorkspaceConfig& config);
  void compute_stats(const Kinematics& kinematics, const WorkspaceConfig& config);

  GridSpec grid_;
  int n_[3] = {0, 0, 0};
  std::vector<std::uint8_t> levels_;  // WorkspaceLevel per cell
  std::vector<std::uint8_t> flags_;   // bit 0 reachable, bit 1 total-orientation
  std::vector<float> kappa_;
  WorkspaceStats stats_;
  std::uint64_t fingerprint_ = 0;
};

}  // namespace stewart
