// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// stewart-plan: the online planner run offline. A rig file and a target file (moves and/or a
// timestamped pose stream, YAML or CSV; see docs/planner.md) -> one CSV row per 2 ms cycle and a
// summary on stdout.
//
//   stewart-plan -c config/rigs/paper-rig.yaml -t moves.yaml -o plan.csv [--scaling none] [--stream-mode follow]
//                [--jerk 5]
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>

#include "plan_support.hpp"

int main(int argc, char** argv) {
  CLI::App app{"stewart-plan: run the online planner offline on a target file"};
  std::string rig_file, target_file, out_file, map_file, scaling, stream_mode;
  app.add_option("-c,--config", rig_file, "rig file (config/rigs/*.yaml)")->required()->check(CLI::ExistingFile);
  app.add_option("-t,--targets", target_file, "target file: .yaml/.yml or CSV")->required()->check(CLI::ExistingFile);
  app.add_option("-o,--out", out_file, "CSV output, one row per cycle (default: none)");
  app.add_option("--map", map_file, "workspace map file (default: workspace.map_file, else built)");
  app.add_option("--scaling", scaling, "override planner.velocity_scaling")->check(CLI::IsMember({"paper", "none"}));
  app.add_option("--stream-mode", stream_mode, "override planner.stream_mode: path (keep the path through the "
                 "samples) or follow (head for the newest sample)")
      ->check(CLI::IsMember({"path", "follow"}));
  double jerk = 0;
  app.add_option("--jerk,--jerk-moves", jerk, "plan with a leg jerk limit [m/s^3] (third order, docs/jerk.md), as a "
                 "finite limits.jerk in the rig file does: moves, retargets, stops and streams in both modes are "
                 "jerk-limited (path-mode streams unless the rig file sets planner.jerk_path_streams: false)")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    stewart::RigModel rig = stewart::RigModel::load_file(rig_file, map_file);
    stewart::planner::PlannerConfig config = rig.planner_config;
    if (jerk > 0) {
      // (the map and the regulation do not depend on the jerk limit)
      stewart::RigGeometry geometry = rig.kinematics.geometry();
      geometry.limits.jerk = jerk;
      rig.kinematics = stewart::Kinematics(geometry);
      config.jerk_limited_moves = true;
    }
    if (!scaling.empty()) {
      config.velocity_scaling =
          scaling == "none" ? stewart::planner::VelocityScaling::kNone : stewart::planner::VelocityScaling::kPaper;
    }
    if (!stream_mode.empty()) {
      config.stream_mode =
          stream_mode == "follow" ? stewart::planner::StreamMode::kFollow : stewart::planner::StreamMode::kPath;
    }
    const stewart::tools::TargetScript script = stewart::tools::load_target_script(target_file);
    std::ofstream csv;
    if (!out_file.empty()) {
      csv.open(out_file);
      if (!csv) throw std::runtime_error("cannot write " + out_file);
      stewart::tools::write_csv_header(csv);
    }
    const auto summary = stewart::tools::run_script(rig, config, script, [&](const auto& row) {
      if (csv.is_open()) stewart::tools::write_csv_row(csv, row);
    });
    stewart::tools::print_summary(std::cout, rig, summary);
    if (!out_file.empty()) std::cout << "csv                 " << out_file << "\n";
    return summary.numerical_error ? 3 : (summary.rejected.empty() ? 0 : 1);
  } catch (const std::exception& e) {
    std::cerr << "stewart-plan: " << e.what() << "\n";
    return 2;
  }
}
