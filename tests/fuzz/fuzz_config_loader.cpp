// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the config loaders. The first byte picks the document: even = a deployment config
// (rig, hal, canopen, daemon; its rig path resolves against config/ of the source tree), odd = a rig
// file (geometry, limits, workspace, regulation, planner). Any input must load or fail with a
// stewart::ConfigError (file:line:key); any other exception or a crash is a finding.
#include <cstdint>
#include <string>

#include "daemon/daemon_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] % 2 == 0) {
      const auto root = stewart::ConfigNode::parse(text, STEWART_SOURCE_DIR "/config/fuzz.yaml");
      (void)stewart::daemon::load_deployment_config(root);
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
