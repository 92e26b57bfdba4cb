// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// Golden replay of the CANopen protocol: tests/data/golden-boot-move.log is the master's
// view of a known session (boot, SDO configuration, enable, a move, deactivate) with the simulated
// drives. Replaying its DRIVE side against a fresh master must make the master send exactly the
// logged frames (ids, order within each cycle, SDO configuration bytes, at the logged times), so any
// unintended protocol change fails here. Runs on the in-process bus; no CAN needed.
//
// Regenerate on purpose (after an intended protocol change), then review the diff of the log:
//   build/tests/vcan/test_golden_replay --write-golden tests/data/golden-boot-move.log
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <map>

#include "golden_session.hpp"
#include "hal/canopen/cob_id.hpp"
#include "hal/canopen/pdo.hpp"

using namespace stewart;
using stewart::test::golden_config;
using stewart::test::replay_golden_log;
using stewart::test::sent_by_master;

namespace {

const std::string kGolden = STEWART_GOLDEN_LOG;
constexpr const char* kRegenerate =
    "if the protocol change is intended, regenerate the log: build/tests/vcan/test_golden_replay --write-golden "
    "tests/data/golden-boot-move.log (and review its diff)";

std::vector<can::CandumpRecord> golden() { return can::read_candump_log(kGolden); }

std::size_t first_master_index(const std::vector<can::CandumpRecord>& log, std::uint32_t id, std::uint8_t byte0,
                               std::uint16_t index) {
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto& f = log[i].frame;
    if (f.id == id && f.data[0] == byte0 && (f.data[1] | f.data[2] << 8) == index) return i;
  }
  return log.size();
}

}  // namespace

TEST(GoldenReplay, MasterReproducesEveryFrameOfTheGoldenLog) {
  const auto log = golden();
  ASSERT_GT(log.size(), 1000u) << kGolden << " looks truncated";
  const auto r = replay_golden_log(log, kGolden);
  EXPECT_EQ(r.mismatch, "") << kRegenerate;
  EXPECT_EQ(r.session_error, "") << kRegenerate;
  EXPECT_EQ(r.consumed, r.total) << "the replay stopped at line " << r.consumed + 1 << " of " << kGolden << "; "
                                 << kRegenerate;
  std::cout << "replayed " << r.total << " frames, " << r.master_frames << " sent by the master and matched\n";
}

// What the golden log pins down, stated explicitly (so a regenerated log is reviewed against it).
TEST(GoldenReplay, LogHasTheExpectedSessionStructure) {
  const auto log = golden();
  const auto config = golden_config();
  // Every cycle: SYNC first, then the RPDOs of nodes 1..6 in order, which act at the next SYNC (so every
  // SYNC but the first follows six RPDOs; deactivate() ends with one more SYNC for its disabling RPDOs);
  // node i is commanded up to i mm above where it stood while enabling.
  std::vector<std::vector<std::uint32_t>> cycles;
  std::vector<std::uint32_t> current;
  std::map<int, std::vector<std::int32_t>> targets;
  for (const auto& r : log) {
    if (!sent_by_master(r.frame, config)) continue;
    const auto cob = canopen::classify_cob_id(r.frame.id);
    if (cob.kind == canopen::CobKind::kRpdo1) {
      current.push_back(r.frame.id);
      const auto pdo = canopen::decode_rpdo(r.frame);
      ASSERT_TRUE(pdo.has_value()) << can::format_candump_line(r);
      targets[cob.node].push_back(pdo->target_position);
    } else if (cob.kind == canopen::CobKind::kSync) {
      cycles.push_back(current);
      current.clear();
    }
  }
  ASSERT_GT(cycles.size(), 100u);
  const std::vector<std::uint32_t> expected{0x201, 0x202, 0x203, 0x204, 0x205, 0x206};
  EXPECT_TRUE(cycles[0].empty()) << "nothing but the SYNC starts the first cycle";
  for (std::size_t k = 1; k < cycles.size(); ++k) EXPECT_EQ(cycles[k], expected) << "cycle " << k;
  const double counts_per_mm = config.drives[0].units.counts_per_metre() * 1e-3;
  for (int node = 1; node <= 6; ++node) {
    const auto& t = targets[node];
    const double moved = (*std::max_element(t.begin(), t.end()) - t.front()) / counts_per_mm;
    EXPECT_NEAR(moved, node, 0.05) << "node " << node;
  }
  // The SDO configuration: each node gets the same sequence of requests (apart from its node id in the
  // PDO COB-IDs), starting with the device type read.
  std::map<int, std::vector<std::array<std::uint8_t, 8>>> sdo;
  for (const auto& r : log) {
    const auto cob = canopen::classify_cob_id(r.frame.id);
    if (cob.kind != canopen::CobKind::kSdoRequest) continue;
    auto data = r.frame.data;
    // PDO communication parameters (0x1400.. / 0x1800.. sub 1) carry the node's own COB-ID: subtract it.
    const unsigned index = data[1] | data[2] << 8;
    if (((index & 0xFFFC) == 0x1400 || (index & 0xFFFC) == 0x1800) && data[3] == 1 && data[0] != 0x40) {
      std::uint32_t value = data[4] | data[5] << 8 | data[6] << 16 | static_cast<std::uint32_t>(data[7]) << 24;
      value -= cob.node;
      for (int b = 0; b < 4; ++b) data[4 + b] = static_cast<std::uint8_t>(value >> (8 * b));
    }
    sdo[cob.node].push_back(data);
  }
  ASSERT_EQ(sdo.size(), 6u);
  EXPECT_GT(sdo[1].size(), 15u);
  EXPECT_EQ(sdo[1][0][0], 0x40);  // upload request
  EXPECT_EQ(sdo[1][0][1] | sdo[1][0][2] << 8, 0x1000);
  for (int node = 2; node <= 6; ++node) {
    // 0x1016:1 carries the master's id, the same for every node.
    EXPECT_EQ(sdo[node], sdo[1]) << "node " << node;
  }
}

TEST(GoldenReplay, AChangedSdoByteOfTheMasterFailsWithTheLine) {
  auto log = golden();
  // The producer heartbeat time written to node 3 (download 0x1017): the master writes another value.
  const std::size_t i = first_master_index(log, 0x603, 0x2B, 0x1017);
  ASSERT_LT(i, log.size()) << "no 0x1017 download to node 3 in " << kGolden;
  log[i].frame.data[4] ^= 0x01;
  const auto r = replay_golden_log(log, "mutated");
  EXPECT_NE(r.mismatch.find("mutated:" + std::to_string(i + 1) + ": the master sent "), std::string::npos) << r.mismatch;
  EXPECT_NE(r.mismatch.find("vcan0 603#2B17100014000000, the log has"), std::string::npos) << r.mismatch;
}

TEST(GoldenReplay, AFrameMissingFromTheMasterFailsAtItsLine) {
  auto log = golden();
  // A SYNC in the middle of the move that the master would no longer send.
  std::size_t syncs = 0, i = 0;
  for (; i < log.size(); ++i) {
    if (log[i].frame.id == 0x080 && log[i].frame.dlc == 0 && ++syncs == 50) break;
  }
  ASSERT_LT(i, log.size());
  log.erase(log.begin() + static_cast<std::ptrdiff_t>(i));
  const auto r = replay_golden_log(log, "mutated");
  EXPECT_NE(r.mismatch.find("mutated:" + std::to_string(i + 1) + ":"), std::string::npos) << r.mismatch;
  EXPECT_NE(r.mismatch.find("080#"), std::string::npos) << r.mismatch;
}

TEST(GoldenReplay, ADriveThatAnswersDifferentlyMakesTheMasterDeviate) {
  auto log = golden();
  // Node 4 reports another device type (0x1000 upload answer): the master refuses it and goes its own way.
  std::size_t i = 0;
  for (; i < log.size(); ++i) {
    const auto& f = log[i].frame;
    if (f.id == 0x584 && f.data[0] == 0x43 && (f.data[1] | f.data[2] << 8) == 0x1000) break;
  }
  ASSERT_LT(i, log.size());
  log[i].frame.data[4] = 0x91;  // profile 0x191 instead of 402 (0x192)
  const auto r = replay_golden_log(log, "mutated");
  EXPECT_FALSE(r.mismatch.empty() && r.session_error.empty()) << "the replay accepted a drive of another profile";
  EXPECT_LT(r.consumed, r.total);
}

TEST(GoldenReplay, GenerationIsDeterministic) {
  const auto a = stewart::test::generate_golden_log();
  const auto b = stewart::test::generate_golden_log();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "record " << i;
  // A freshly generated log replays cleanly too (the replay does not depend on the committed file).
  const auto r = replay_golden_log(a, "generated");
  EXPECT_EQ(r.mismatch, "");
  EXPECT_EQ(r.consumed, r.total);
}

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--write-golden") == 0) {
      if (i + 1 >= argc) {
        std::cerr << "--write-golden needs a path (tests/data/golden-boot-move.log)\n";
        return 2;
      }
      try {
        const auto records = stewart::test::generate_golden_log();
        stewart::test::write_candump_file(argv[i + 1], records);
        std::cout << "wrote " << records.size() << " frames to " << argv[i + 1] << "\n";
        return 0;
      } catch (const std::exception& e) {
        std::cerr << "test_golden_replay: " << e.what() << "\n";
        return 1;
      }
    }
  }
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
