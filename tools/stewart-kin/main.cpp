// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewart-kin: the kinematic core of stewartd on the command line.
//
//   stewart-kin [-c rig.yaml] --pose 0.1,0,1.6,2,0,0 [--pose ...] [--format csv|json] [--radians]
//   printf '0,0,1.58,0,0,0\n' | stewart-kin -c rig.yaml          (CSV on stdin: x,y,z,roll,pitch,yaw)
//   stewart-kin -c rig.yaml --map-stats                          (volumes per level, kappa distribution)
//   stewart-kin -c rig.yaml --map-slice slice.png [--slice-axis z --slice-at 1.58]
//   stewart-kin -c rig.yaml --write-map rig.map                  (for workspace.map_file)
//
// Per pose: six leg lengths [m], within stroke per leg, kappa (eqs 55-58), workspace level, lambda_v
// (eqs 62-66) and the pose found by forward kinematics from the leg lengths. Positions in metres, angles
// in degrees unless --radians. Exit status: 0 ok, 2 bad input or config, 3 map/plot failure.
#include <fmt/format.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "stewart/config/rig_config.hpp"
#include "stewart/kinematics/condition_number.hpp"
#include "stewart/kinematics/forward_kinematics.hpp"
#include "stewart/workspace/velocity_regulation.hpp"
#include "stewart/workspace/workspace_map.hpp"

namespace {

using namespace stewart;

constexpr double kDeg = 0.017453292519943295;

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// "x,y,z,roll,pitch,yaw" (commas and/or blanks); angles in degrees unless radians.
Pose parse_pose(const std::string& text, bool radians, const std::string& where) {
  std::string s = text;
  for (char& c : s)
    if (c == ',' || c == ';' || c == '\t') c = ' ';
  std::istringstream in(s);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(tok, &used));
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throw InputError(fmt::format("{}: '{}' is not a number", where, tok));
    }
  }
  if (v.size() != 6) {
    throw InputError(fmt::format("{}: expected 6 numbers x,y,z,roll,pitch,yaw, got {}", where, v.size()));
  }
  Pose x;
  for (int k = 0; k < 6; ++k) x[k] = (k >= 3 && !radians) ? v[k] * kDeg : v[k];
  if (!x.allFinite()) throw InputError(where + ": pose is not finite");
  return x;
}

std::vector<Pose> read_stdin_poses(bool radians) {
  std::vector<Pose> poses;
  std::string line;
  int n = 0;
  while (std::getline(std::cin, line)) {
    ++n;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (std::isalpha(static_cast<unsigned char>(line[first])) && poses.empty()) continue;  // header
    if (!line.empty() && line.back() == '\r') line.pop_back();
    poses.push_back(parse_pose(line, radians, fmt::format("stdin:{}", n)));
  }
  return poses;
}

struct Result {
  Pose pose;
  LegVector lengths;
  unsigned stroke_mask;
  double kappa;
  WorkspaceLevel level;
  double lambda_v;
  FkStatus fk_status;
  Pose fk_pose;
  int fk_iterations;
  double fk_error;  // max |fk - pose| over the six coordinates [m or rad]
};

void print_csv_header(bool radians) {
  const char* a = radians ? "rad" : "deg";
  std::printf(
      "x,y,z,roll_%s,pitch_%s,yaw_%s,l1,l2,l3,l4,l5,l6,in1,in2,in3,in4,in5,in6,kappa,level,lambda_v,"
      "fk_status,fk_x,fk_y,fk_z,fk_roll_%s,fk_pitch_%s,fk_yaw_%s,fk_iterations,fk_error\n",
      a, a, a, a, a, a);
}

std::string fmt_pose(const Pose& x, bool radians) {
  const double s = radians ? 1.0 : 1.0 / kDeg;
  return fmt::format("{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}", x[0], x[1], x[2], x[3] * s, x[4] * s,
                     x[5] * s);
}

void print_csv(const Result& r, bool radians) {
  std::string line = fmt_pose(r.pose, radians);
  for (std::size_t i = 0; i < kLegs; ++i) line += fmt::format(",{:.6f}", r.lengths[i]);
  for (std::size_t i = 0; i < kLegs; ++i) line += (r.stroke_mask >> i) & 1u ? ",1" : ",0";
  line += fmt::format(",{:.4f},{},{:.4f},{},{},{},{:.3e}\n", r.kappa, to_string(r.level), r.lambda_v,
                      to_string(r.fk_status), fmt_pose(r.fk_pose, radians), r.fk_iterations, r.fk_error);
  std::fputs(line.c_str(), stdout);
}

nlohmann::json pose_json(const Pose& x, bool radians) {
  const double s = radians ? 1.0 : 1.0 / kDeg;
  return {{"x", x[0]}, {"y", x[1]}, {"z", x[2]}, {"roll", x[3] * s}, {"pitch", x[4] * s}, {"yaw", x[5] * s}};
}

void print_json(const Result& r, bool radians) {
  nlohmann::json j;
  j["pose"] = pose_json(r.pose, radians);
  j["angle_unit"] = radians ? "rad" : "deg";
  j["lengths"] = std::vector<double>(r.lengths.data(), r.lengths.data() + 6);
  std::vector<bool> in;
  for (std::size_t i = 0; i < kLegs; ++i) in.push_back((r.stroke_mask >> i) & 1u);
  j["within_stroke"] = in;
  j["kappa"] = std::isfinite(r.kappa) ? nlohmann::json(r.kappa) : nlohmann::json(nullptr);
  j["level"] = to_string(r.level);
  j["lambda_v"] = r.lambda_v;
  j["fk"] = {{"status", to_string(r.fk_status)},
             {"pose", pose_json(r.fk_pose, radians)},
             {"iterations", r.fk_iterations},
             {"error", r.fk_error}};
  std::printf("%s\n", j.dump().c_str());
}

std::string percent_table(const WorkspaceStats& s) {
  std::string out;
  for (int k = 0; k < 10; ++k) {
    out += fmt::format("  p{:<3g} {:.4f}\n", WorkspaceStats::kPercentiles[k], s.kappa_percentile[k]);
  }
  return out;
}

/// Approximate share [%] of kappa samples above `kappa` (inverse of the percentile table).
double share_above(const WorkspaceStats& s, double kappa) {
  const double* p = WorkspaceStats::kPercentiles;
  if (kappa >= s.kappa_percentile[9]) return 0;
  if (kappa < s.kappa_percentile[0]) return 100 - p[0];  // at least 99 %
  for (int k = 0; k < 9; ++k) {
    if (kappa < s.kappa_percentile[k + 1]) {
      const double span = s.kappa_percentile[k + 1] - s.kappa_percentile[k];
      const double t = span > 0 ? (kappa - s.kappa_percentile[k]) / span : 0;
      return 100 - (p[k] + t * (p[k + 1] - p[k]));
    }
  }
  return 0;
}

void print_stats(const RigConfig& rig, const WorkspaceMap& map, const VelocityRegulation& reg, bool loaded) {
  const WorkspaceStats& s = map.stats();
  const GridSpec& g = map.grid();
  const OrientationRange& o = rig.workspace.orientation;
  std::string out;
  out += fmt::format("workspace map of {}\n", rig.source_file);
  out += fmt::format(
      "grid: {} x {} x {} = {} cells of {:.3f} m, x [{:g}, {:g}] y [{:g}, {:g}] z [{:g}, {:g}] m; {} in "
      "{:.3f} s\n",
      map.nx(), map.ny(), map.nz(), map.cell_count(), g.resolution, g.min.x(), g.max.x(), g.min.y(),
      g.max.y(), g.min.z(), g.max.z(), loaded ? "loaded" : "built", s.build_seconds);
  out += fmt::format("orientation range: roll +-{:g}, pitch +-{:g}, yaw +-{:g} deg, {} samples per angle\n",
                     o.roll_max / kDeg, o.pitch_max / kDeg, o.yaw_max / kDeg, o.samples);
  if (s.reachable_touches_boundary)
    out += "WARNING: the reachable workspace touches the grid boundary: enlarge the grid\n";
  out += "region             cells     volume [m^3]\n";
  out += fmt::format("reachable          {:8}  {:.4f}\n", s.cells[1] + s.cells[2] + s.cells[3],
                     s.region_volume[1]);
  out += fmt::format("total-orientation  {:8}  {:.4f}\n", s.cells[2] + s.cells[3], s.region_volume[2]);
  out += fmt::format("rated              {:8}  {:.4f}\n", s.cells[3], s.region_volume[3]);
  out += fmt::format("level counts: outside {}, reachable only {}, total-orientation only {}, rated {}\n",
                     s.cells[0], s.cells[1], s.cells[2], s.cells[3]);
  out += fmt::format(
      "kappa at the neutral orientation over the total-orientation cells: min {:.4f}, mean {:.4f}, max "
      "{:.4f}\n",
      s.kappa_min, s.kappa_mean, s.kappa_max);
  out += fmt::format(
      "kappa percentiles over the total-orientation workspace ({} samples, one random orientation of "
      "the range per cell):\n",
      s.kappa_samples);
  out += percent_table(s);
  const RegulationConfig& rc = rig.regulation;
  out += fmt::format("regulation: {}, lambda_min {:g}, lambda_out {:g}, kappa0 {:.4g}, kappac {:.4g}{}\n",
                     rc.enabled ? "enabled" : "disabled", rc.lambda_min, rc.lambda_out, reg.kappa0(),
                     reg.kappac(), rc.kappa0_percentile || rc.kappac_percentile ? " (from percentiles)" : "");
  const double above0 = share_above(s, reg.kappa0()), abovec = share_above(s, reg.kappac());
  if (above0 <= 0) {
    out += fmt::format(
        "  eq 63 never engages: kappa0 = {:.4g} is above every sampled kappa (max {:.4f}); only the "
        "region levels act\n",
        reg.kappa0(), s.kappa_percentile[9]);
  } else {
    out += fmt::format(
        "  about {:.1f} % of the total-orientation samples have kappa > kappa0 (scaled), {:.1f} % have "
        "kappa >= kappac (lambda_min)\n",
        above0, abovec);
  }
  out += fmt::format(
      "suggested thresholds from this distribution: kappa0 = p50 = {:.4f}, kappac = p99 = {:.4f}\n",
      s.kappa_percentile[4], s.kappa_percentile[8]);
  out +=
      "  (regulation: kappa0_percentile: 50, kappac_percentile: 99; or p75 / p99: kappa0_percentile: 75)\n";
  std::fputs(out.c_str(), stdout);
}

/// Writes the slice as CSV (u, v, level, kappa) and runs the plot script on it.
int write_slice(const RigConfig& rig, const WorkspaceMap& map, char axis, double at, const std::string& png,
                const std::string& script, const std::string& csv_path_opt) {
  const int a = axis - 'x';
  const double f = (at - map.grid().min[a]) / map.grid().resolution;
  const int n[3] = {map.nx(), map.ny(), map.nz()};
  if (!(f >= 0 && f < n[a])) {
    std::fprintf(stderr, "stewart-kin: --slice-at %g is outside the grid on axis %c\n", at, axis);
    return 2;
  }
  const int slice = static_cast<int>(f);
  const int ua = a == 0 ? 1 : 0, va = a == 2 ? 1 : 2;  // the two other axes, in order
  const std::string csv = csv_path_opt.empty() ? png + ".csv" : csv_path_opt;
  {
    std::FILE* out = std::fopen(csv.c_str(), "w");
    if (!out) {
      std::fprintf(stderr, "stewart-kin: cannot write %s\n", csv.c_str());
      return 3;
    }
    std::fprintf(out, "%c,%c,level,kappa\n", "xyz"[ua], "xyz"[va]);
    int idx[3];
    idx[a] = slice;
    for (int v = 0; v < n[va]; ++v)
      for (int u = 0; u < n[ua]; ++u) {
        idx[ua] = u;
        idx[va] = v;
        const Vec3 c = map.cell_centre(idx[0], idx[1], idx[2]);
        const float k = map.kappa(idx[0], idx[1], idx[2]);
        std::fprintf(out, "%.4f,%.4f,%d,%s\n", c[ua], c[va],
                     static_cast<int>(map.level(idx[0], idx[1], idx[2])),
                     std::isnan(k) ? "nan" : fmt::format("{:.4f}", k).c_str());
      }
    std::fclose(out);
  }
  const double centre = map.grid().min[a] + (slice + 0.5) * map.grid().resolution;
  const std::string title = fmt::format(
      "{}: {} = {:.3f} m", std::filesystem::path(rig.source_file).filename().string(), axis, centre);
  const std::string cmd =
      fmt::format("/usr/bin/python3 '{}' --input '{}' --output '{}' --title '{}'", script, csv, png, title);
  const int rc = std::system(cmd.c_str());
  if (csv_path_opt.empty()) std::filesystem::remove(csv);
  if (rc != 0) {
    std::fprintf(stderr, "stewart-kin: plot script failed (%s)\n", cmd.c_str());
    return 3;
  }
  std::fprintf(stderr, "stewart-kin: wrote %s (%c = %.3f m slice)\n", png.c_str(), axis, centre);
  return 0;
}

int run(int argc, char** argv) {
  CLI::App app{"stewart-kin: leg lengths, stroke, kappa, workspace level, lambda_v and FK per pose"};
  std::string config_path = STEWART_DEFAULT_RIG;
  std::vector<std::string> pose_args;
  std::string format = "csv";
  bool radians = false, map_stats = false;
  std::string map_file, write_map, slice_png, slice_csv, plot_script = STEWART_PLOT_SCRIPT;
  std::string slice_axis = "z";
  std::optional<double> slice_at;
  app.add_option("-c,--config", config_path, "rig file (geometry, limits, workspace, regulation)")
      ->capture_default_str();
  app.add_option("-p,--pose", pose_args,
                 "pose x,y,z,roll,pitch,yaw [m, deg]; repeatable. Without it, poses are read "
                 "as CSV from stdin (unless a map action is given)");
  app.add_option("-f,--format", format, "output format")
      ->check(CLI::IsMember({"csv", "json"}))
      ->capture_default_str();
  app.add_flag("--radians", radians, "angles in and out are in radians (default degrees)");
  app.add_option("--map", map_file,
                 "load the workspace map from this file (default: workspace.map_file, else build)");
  app.add_option("--write-map", write_map, "write the workspace map to this file");
  app.add_flag("--map-stats", map_stats, "print volumes per level and the kappa distribution");
  app.add_option("--map-slice", slice_png, "write a PNG of a map slice showing the three regions");
  app.add_option("--slice-axis", slice_axis, "axis normal to the slice")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  app.add_option("--slice-at", slice_at, "slice position on that axis [m] (default: the neutral pose)");
  app.add_option("--slice-csv", slice_csv, "also keep the slice data as CSV here");
  app.add_option("--plot-script", plot_script, "plot script")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  // Input first, so that a typo fails before the map is built.
  const bool map_action = map_stats || !write_map.empty() || !slice_png.empty();
  std::vector<Pose> poses;
  for (std::size_t i = 0; i < pose_args.size(); ++i) {
    poses.push_back(parse_pose(pose_args[i], radians, fmt::format("--pose #{}", i + 1)));
  }
  const RigConfig rig = load_rig_config_file(config_path);
  if (pose_args.empty() && !map_action) poses = read_stdin_poses(radians);
  const Kinematics kin(rig.geometry);
  const bool loaded = !map_file.empty() || !rig.workspace.map_file.empty();
  const WorkspaceMap map = WorkspaceMap::create(kin, rig.workspace, map_file);
  const VelocityRegulation reg(rig.regulation, &map.stats());

  int rc = 0;
  if (!write_map.empty()) {
    map.save(write_map);
    std::fprintf(stderr, "stewart-kin: wrote the workspace map to %s\n", write_map.c_str());
  }
  if (map_stats) print_stats(rig, map, reg, loaded);
  if (!slice_png.empty()) {
    const char axis = slice_axis[0];
    const double at = slice_at ? *slice_at : rig.geometry.neutral_pose[axis - 'x'];
    rc = write_slice(rig, map, axis, at, slice_png, plot_script, slice_csv);
    if (rc != 0) return rc;
  }

  if (poses.empty()) return rc;

  if (format == "csv") print_csv_header(radians);
  ForwardKinematics fk(kin);
  Pose seed = rig.geometry.neutral_pose;
  for (const Pose& x : poses) {
    Result r;
    r.pose = x;
    kin.inverse(x, r.lengths);
    r.stroke_mask = kin.stroke_mask(r.lengths);
    Mat6 J;
    kin.twist_jacobian(x, J);
    r.kappa = condition_number(J);
    r.level = map.classify(x.head<3>());
    r.lambda_v = reg.lambda_v(r.level, r.kappa);
    // FK as the daemon runs it: from the previous solution (the previous cycle), else from neutral.
    r.fk_status = fk.solve(r.lengths, seed, r.fk_pose);
    if (r.fk_status != FkStatus::kConverged)
      r.fk_status = fk.solve(r.lengths, rig.geometry.neutral_pose, r.fk_pose);
    r.fk_iterations = fk.iterations();
    r.fk_error = (r.fk_pose - x).cwiseAbs().maxCoeff();
    if (r.fk_status == FkStatus::kConverged) seed = r.fk_pose;
    if (format == "csv") {
      print_csv(r, radians);
    } else {
      print_json(r, radians);
    }
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "stewart-kin: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "stewart-kin: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "stewart-kin: %s\n", e.what());
    return 3;
  }
}
