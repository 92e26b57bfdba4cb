// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "support/error_of.hpp"
#include "stewart/config/config_node.hpp"

#include <gtest/gtest.h>

#include <functional>

using stewart::ConfigError;
using stewart::ConfigNode;

namespace {
std::string error_of(const std::function<void()>& f) { return stewart::test::error_of<ConfigError>(f); }
}  // namespace

TEST(ConfigNode, NamesFileLineAndKeyOfAWrongType) {
  const auto root = ConfigNode::parse("limits:\n  velocity: 0.2\n  acceleration: fast\n", "rig.yaml");
  EXPECT_EQ(error_of([&] { root.at("limits").get_double("acceleration"); }),
            "rig.yaml:3: limits.acceleration: expected a number, got 'fast'");
}

TEST(ConfigNode, MissingKeyNamesTheParentLine) {
  const auto root = ConfigNode::parse("a: 1\nlimits:\n  velocity: 0.2\n", "rig.yaml");
  EXPECT_EQ(error_of([&] { root.at("limits").get_double("acceleration"); }),
            "rig.yaml:3: limits.acceleration: missing required key");
}

TEST(ConfigNode, RejectsNanAndUnknownKeysAndOutOfRange) {
  const auto root = ConfigNode::parse("x: .nan\ny: 3\nveloc1ty: 2\n", "c.yaml");
  EXPECT_NE(error_of([&] { root.get_double("x"); }).find("c.yaml:1: x: expected a finite number"), std::string::npos);
  EXPECT_EQ(error_of([&] { root.expect_only({"x", "y"}); }), "c.yaml:3: veloc1ty: unknown key (allowed: x, y)");
  EXPECT_EQ(error_of([&] { root.get_double_in("y", 0, 1); }), "c.yaml:2: y: value 3 outside the allowed range [0, 1]");
  EXPECT_EQ(error_of([&] { root.get_positive("veloc1ty"); }), stewart::test::kNoError);
}

TEST(ConfigNode, SyntaxErrorAndMissingFile) {
  EXPECT_EQ(error_of([] { ConfigNode::parse("a: [1, 2\nb: 3\n", "bad.yaml"); }).rfind("bad.yaml:", 0), 0u);
  EXPECT_EQ(error_of([] { ConfigNode::load_file("/nonexistent/x.yaml"); }),
            "/nonexistent/x.yaml: cannot open config file");
}

TEST(ConfigNode, SequencesHaveIndexedKeys) {
  const auto root = ConfigNode::parse("nodes: [1, 2, x]\n", "n.yaml");
  EXPECT_EQ(error_of([&] { root.at("nodes").as_doubles(3); }), "n.yaml:1: nodes[2]: expected a number, got 'x'");
  EXPECT_EQ(error_of([&] { root.at("nodes").as_doubles(2); }), "n.yaml:1: nodes: expected a list of 2 numbers, got 3");
}

#include "support/allocation_counter.hpp"

TEST(AllocationCounter, SeesAnAllocation) {
  stewart::test::AllocationGuard guard;
  auto* p = new int(3);
  EXPECT_EQ(guard.allocations(), 1u);
  delete p;
}

// A handle assigned a section refers to it; the document keeps every section (stewart-drivesim walks
// dotted section paths this way and then looks for a second section in the same document).
TEST(ConfigNode, AssigningASectionToAHandleLeavesTheDocumentWhole) {
  const ConfigNode root = ConfigNode::parse("canopen:\n  bitrate: 1000000\nsimulation:\n  damping: 1.0\n", "t.yaml");
  ConfigNode walk = root;
  walk = walk.at("canopen");
  EXPECT_TRUE(walk.has("bitrate"));
  EXPECT_EQ(walk.key_path(), "canopen");
  EXPECT_TRUE(root.has("simulation"));
  EXPECT_TRUE(root.has("canopen"));
  EXPECT_FALSE(root.has("bitrate"));
}
