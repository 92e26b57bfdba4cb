// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the config loaders. The first byte picks the document: even = a deployment config
// (rig, hal, canopen, daemon; its rig path resolves against config/ of the source tree), odd = a rig
// file (geometry, limits, workspace, regulation, planner). Any input must load or fail with a
// stewart::ConfigError (file:line:key); any other exception or a crash is a finding.
//
// A rig file that loaded once is kept by its resolved path: the files in config/ do not change during a
// run, and reading, parsing and checking paper-rig.yaml again had been most of the time of a deployment
// input. Paths that fail to load are tried on disk every time (their errors are what is under test).
#include <cstdint>
#include <map>
#include <string>

#include "daemon/daemon_config.hpp"

namespace {

stewart::daemon::RigFile kept_rig_file(const stewart::ConfigNode& rig_node, const std::string& path) {
  static std::map<std::string, stewart::daemon::RigFile> kept;
  if (const auto it = kept.find(path); it != kept.end()) return it->second;
  return kept.emplace(path, stewart::daemon::load_rig_file(rig_node, path)).first->second;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] % 2 == 0) {
      const auto root = stewart::ConfigNode::parse(text, STEWART_SOURCE_DIR "/config/fuzz.yaml");
      (void)stewart::daemon::load_deployment_config(root, {}, kept_rig_file);
    } else {
      const auto root = stewart::ConfigNode::parse(text, STEWART_SOURCE_DIR "/config/rigs/fuzz.yaml");
      (void)stewart::load_rig_config(root);
      (void)stewart::planner::load_planner_config(root);
    }
  } catch (const stewart::ConfigError&) {
    // the expected way to fail
  }
  return 0;
}
