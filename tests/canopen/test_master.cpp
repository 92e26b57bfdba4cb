// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The master and six simulated drives on the virtual bus: boot, configuration, enable, following,
// the frame sequence in the candump capture, allocation-free cycles, and every failure path ending in
// a defined state with a reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "hal/can/candump_log.hpp"
#include "hal/canopen/pdo.hpp"
#include "hal/canopen/sdo.hpp"
#include "rig.hpp"
#include "support/allocation_counter.hpp"

using namespace stewart;
using namespace stewart::canopen;
using stewart::test::CanopenRig;
using std::chrono::milliseconds;
using DriveState = hal::DriveState;

namespace {
/// A 0.5 Hz cosine move from rest, 3..5 cm per leg: peak 0.157 m/s, 0.49 m/s^2 (the drives allow 0.25, 1.0).
LegVector sine_offsets(int k) {
  LegVector t;
  for (int i = 0; i < static_cast<int>(kLegs); ++i) t[i] = (0.03 + 0.004 * i) * (1.0 - std::cos(2 * M_PI * 0.5 * k * 0.002)) * (i % 2 ? 1 : -1);
  return t;
}

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/" + name; }
}  // namespace

TEST(CanopenMaster, BootsConfiguresEnablesAndFollowsALegSequence) {
  const std::string log_path = temp_path("canopen_boot.log");
  CanopenRig rig(CanopenRig::default_config(), log_path);
  rig.boot();
  ASSERT_TRUE(rig.master().operational());
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto s = rig.drives().snapshot(i);
    EXPECT_EQ(s.nmt, NmtState::kOperational);
    EXPECT_EQ(s.mode, cia402::kModeCsp);
    EXPECT_NEAR(rig.master().drive(i).actual_position, 1.6, 1e-6);
  }
  ASSERT_TRUE(rig.enable_all());

  const LegVector base = rig.actual();
  const int cycles = 1500;  // 3 s of a 0.5 Hz move on every leg
  double worst = 0.0;
  std::vector<LegVector> sent;
  for (int k = 0; k < cycles; ++k) {
    const LegVector target = base + sine_offsets(k);
    sent.push_back(target);
    ASSERT_EQ(rig.cycle(target), CycleResult::kOk) << "cycle " << k << ": " << rig.master().last_error();
    if (k >= 2) {
      // The TPDO read at cycle k shows the drive after following target k-2 for one period.
      for (std::size_t i = 0; i < kLegs; ++i) {
        const double err = std::abs(rig.master().drive(i).actual_position - sent[k - 2][static_cast<Eigen::Index>(i)]);
        worst = std::max(worst, err);
      }
    }
    ASSERT_TRUE(rig.master().all_enabled()) << "cycle " << k;
  }
  // Servo lag at 0.157 m/s with omega_n = 60 rad/s: 2 v / omega_n = 5.2 mm; the drives never fault.
  std::printf("worst following lag over %d cycles: %.2f mm\n", cycles, worst * 1e3);
  EXPECT_LT(worst, 0.008);
  EXPECT_GT(worst, 0.001);  // and they really are a lag, not a copy of the command
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto s = rig.drives().snapshot(i);
    EXPECT_EQ(s.state, cia402::State::kOperationEnabled);
    // The last RPDO waits for the next SYNC: the drive holds the one before (one cycle of latency).
    EXPECT_NEAR(s.target, sent[sent.size() - 2][static_cast<Eigen::Index>(i)],
                1.0 / rig.config().drives[i].units.counts_per_metre());
  }
  hal::ActuatorFeedback fb;
  rig.master().fill_feedback(fb);
  EXPECT_TRUE(fb.all_enabled);
  EXPECT_FALSE(fb.any_fault);
  EXPECT_EQ(fb.stale_cycles, 0u);
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_LT(std::abs(fb.velocity[i]), 0.2);

  rig.master().deactivate();
  rig.advance(std::chrono::microseconds{2000});
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(rig.drives().snapshot(i).state, cia402::State::kSwitchOnDisabled);
    EXPECT_EQ(rig.drives().snapshot(i).nmt, NmtState::kPreOperational);
  }

  // ---- the capture: boot-up, SDO configuration, NMT start, then SYNC + PDOs every cycle ----
  rig.log()->flush();
  const auto records = can::read_candump_log(log_path);
  std::size_t at = 0;
  const auto is = [](const can::CanFrame& f, std::uint32_t id, std::initializer_list<int> bytes) {
    if (f.id != id || f.dlc != bytes.size()) return false;
    std::size_t j = 0;
    for (int b : bytes) {
      if (f.data[j++] != b) return false;
    }
    return true;
  };
  // the power-on boot-ups were drained; then reset communication of each node ...
  while (at < records.size() && records[at].frame.id != 0) ++at;
  for (int n = 1; n <= 6; ++n, ++at) {
    ASSERT_LT(at, records.size());
    EXPECT_TRUE(is(records[at].frame, 0x000, {0x82, n})) << can::format_candump_line(records[at]);
  }
  // ... and each node boots (master heartbeats 0x77F may interleave)
  std::vector<int> booted;
  for (; at < records.size() && records[at].frame.id != 0x601; ++at) {
    const auto& f = records[at].frame;
    if (f.id >= 0x701 && f.id <= 0x706 && is(f, f.id, {0x00})) booted.push_back(static_cast<int>(f.id - 0x700));
  }
  EXPECT_EQ(booted, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  // SDO configuration of node 1: the exact request sequence, each answered.
  struct Req {
    int command;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
  };
  // Every write is followed by a read of the same object (the read-back check).
  std::vector<Req> expected = {{0x40, 0x1000, 0, 0}, {0x40, 0x1018, 1, 0}};
  const auto write = [&](int command, std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
    expected.push_back({command, index, sub, value});
    expected.push_back({0x40, index, sub, 0});
  };
  write(0x2B, 0x1017, 0, 20);
  write(0x23, 0x1016, 1, 0x007F0064);
  write(0x2F, 0x60C2, 1, 2);
  write(0x2F, 0x60C2, 2, 0xFD);
  write(0x23, 0x1006, 0, 2000);
  write(0x23, 0x1400, 1, 0x80000201);
  write(0x2F, 0x1400, 2, 1);
  write(0x2F, 0x1600, 0, 0);
  write(0x23, 0x1600, 1, 0x60400010);
  write(0x23, 0x1600, 2, 0x607A0020);
  write(0x2F, 0x1600, 0, 2);
  write(0x23, 0x1400, 1, 0x201);
  write(0x23, 0x1800, 1, 0x80000181);
  write(0x2F, 0x1800, 2, 1);
  write(0x2F, 0x1A00, 0, 0);
  write(0x23, 0x1A00, 1, 0x60410010);
  write(0x23, 0x1A00, 2, 0x60640020);
  write(0x2F, 0x1A00, 0, 2);
  write(0x23, 0x1800, 1, 0x181);
  write(0x23, 0x1401, 1, 0x80000301);
  write(0x23, 0x1801, 1, 0x80000281);
  write(0x23, 0x1402, 1, 0x80000401);
  write(0x23, 0x1802, 1, 0x80000381);
  write(0x23, 0x1403, 1, 0x80000501);
  write(0x23, 0x1803, 1, 0x80000481);
  // the drive objects, from the paper rig's limits (131072 counts/rev, 10 mm/rev: 13107200 counts/m)
  write(0x2B, 0x6007, 0, 1);          // heartbeat loss -> fault
  write(0x2F, 0x1029, 1, 1);          // NMT state unchanged on a communication error
  write(0x2B, 0x605A, 0, 6);          // quick-stop ramp, stay in quick stop active
  write(0x2B, 0x605E, 0, 2);          // fault reaction on the quick-stop ramp
  write(0x23, 0x6084, 0, 3932160);    // 0.3 m/s^2
  write(0x23, 0x6085, 0, 7864320);    // 0.6 m/s^2
  write(0x23, 0x6065, 0, 262144);     // 20 mm
  write(0x2B, 0x6066, 0, 20);         // 20 ms
  write(0x23, 0x607D, 1, 6554);       // 1.4255 m
  write(0x23, 0x607D, 2, 8840806);    // 2.0995 m
  write(0x23, 0x607F, 0, 3145728);    // 0.24 m/s
  write(0x23, 0x6080, 0, 1440);       // 0.24 m/s at 10 mm/rev: 1440 rpm
  write(0x2F, 0x6060, 0, 8);
  for (std::uint16_t index : {std::uint16_t{0x6061}, std::uint16_t{0x6064}, std::uint16_t{0x6041}}) {
    expected.push_back({0x40, index, 0, 0});
  }
  std::size_t req = 0;
  int answers = 0;
  for (; at < records.size() && records[at].frame.id != 0x602; ++at) {
    const auto& f = records[at].frame;
    if (f.id == 0x601) {
      ASSERT_LT(req, expected.size());
      const auto m = decode_sdo(f, false);
      ASSERT_TRUE(m);
      EXPECT_EQ(m->command, expected[req].command) << "request " << req;
      EXPECT_EQ(m->index, expected[req].index) << "request " << req;
      EXPECT_EQ(m->sub, expected[req].sub) << "request " << req;
      EXPECT_EQ(m->value, expected[req].value) << "request " << req;
      ++req;
    } else if (f.id == 0x581) {
      const auto m = decode_sdo(f, true);
      ASSERT_TRUE(m);
      EXPECT_NE(m->kind, SdoKind::kAbort) << can::format_candump_line(records[at]);
      ++answers;
    }
  }
  EXPECT_EQ(req, expected.size());
  EXPECT_EQ(answers, static_cast<int>(expected.size()));
  // NMT start of each node after the configuration, then the cycles.
  while (at < records.size() && records[at].frame.id != 0x000) ++at;
  for (int n = 1; n <= 6; ++n, ++at) {
    ASSERT_LT(at, records.size());
    EXPECT_TRUE(is(records[at].frame, 0x000, {0x01, n})) << can::format_candump_line(records[at]);
  }
  // Every cycle: SYNC first, then RPDO 0x201..0x206 (applied at the next SYNC) and the six TPDOs of the
  // SYNC before. deactivate() sends one more SYNC so that the drives take its disabling RPDO.
  int syncs = 0;
  std::vector<std::uint32_t> since_sync;
  bool first = true;
  for (; at < records.size(); ++at) {
    const auto& f = records[at].frame;
    if (f.id == 0x000) break;  // deactivate: NMT pre-operational
    if (f.id >= 0x700) continue;  // heartbeats of the master and the drives run on their own period
    if (f.id == 0x080) {
      std::vector<std::uint32_t> ids;
      for (auto id : since_sync) {
        if (id >= 0x181 && id <= 0x186) continue;
        ids.push_back(id);
      }
      std::vector<std::uint32_t> tpdos;
      for (auto id : since_sync) {
        if (id >= 0x181 && id <= 0x186) tpdos.push_back(id);
      }
      if (!first) {
        EXPECT_EQ(ids, (std::vector<std::uint32_t>{0x201, 0x202, 0x203, 0x204, 0x205, 0x206})) << "sync " << syncs;
        // The master logs what it drains after its SYNC: the TPDOs of the SYNC before (none before SYNC 1).
        if (syncs >= 2) {
          EXPECT_EQ(tpdos.size(), 6u) << "sync " << syncs;
        }
      } else {
        EXPECT_TRUE(ids.empty()) << "sync " << syncs << ": nothing between NMT start and the first SYNC";
      }
      first = false;
      since_sync.clear();
      ++syncs;
      continue;
    }
    since_sync.push_back(f.id);
  }
  EXPECT_EQ(static_cast<std::uint64_t>(syncs), rig.master().cycles() + 1);
  EXPECT_GE(syncs, cycles);
  EXPECT_EQ(rig.log()->dropped(), 0u);
}

TEST(CanopenMaster, CycleCallsDoNotAllocateEvenWhenFaultsLatch) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  hal::ActuatorFeedback fb;
  std::size_t allocations = 0;
  for (int k = 0; k < 400; ++k) {
    if (k == 200) rig.bus().faults().drop_matching(0x183, 0x7FF);  // leg 2's TPDOs vanish: an alarm latches
    if (k == 300) rig.drives().fault_now(4);                       // and leg 4 faults
    const auto t = rig.now();
    const LegVector target = base + sine_offsets(k);
    {
      test::AllocationGuard guard;
      rig.master().cycle_read(t);
      rig.master().cycle_write(target, t);
      rig.master().fill_feedback(fb);
      allocations += guard.allocations();
    }
    rig.drives().step(t);
    rig.advance(std::chrono::microseconds{2000});
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(fb.alarm[2].fault, hal::LegFault::kFeedbackLate);
  EXPECT_EQ(fb.alarm[4].fault, hal::LegFault::kDriveFault);
  EXPECT_TRUE(fb.any_fault);
}

// ---------------------------------------------------------------- set-up failures

TEST(CanopenMasterFailure, SdoTimeoutAfterBoundedRetries) {
  CanopenRig rig;
  rig.bus().faults().drop_matching(0x583, 0x7FF);  // node 3 never answers an SDO
  rig.power_on();
  try {
    rig.master().configure();
    FAIL() << "configure() succeeded";
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kSdoTimeout);
    EXPECT_EQ(e.failure().node, 3);
    EXPECT_EQ(e.failure().index, 0x1000);
    EXPECT_EQ(e.failure().code, 3u);  // 1 + sdo_retries attempts
    EXPECT_STREQ(e.what(), "leg 2: node 3: SDO time-out on 0x1000:00 after 3 attempts");
  }
  EXPECT_EQ(rig.master().last_failure().kind, FailureKind::kSdoTimeout);
  EXPECT_EQ(rig.master().drive(2).hal_state, DriveState::kFault);
  EXPECT_EQ(rig.master().drive(2).failure.kind, FailureKind::kSdoTimeout);
  EXPECT_THROW(rig.master().activate(), CanopenError);
}

TEST(CanopenMasterFailure, SdoAbortIsReportedByName) {
  CanopenRig rig;
  sim::DriveFaults f;
  f.abort_index = 0x60C2;
  f.abort_code = 0x06090030;
  rig.drives().set_faults(1, f);
  rig.power_on();
  try {
    rig.master().configure();
    FAIL() << "configure() succeeded";
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kSdoAbort);
    EXPECT_EQ(e.failure().node, 2);
    EXPECT_EQ(e.failure().code, 0x06090030u);
    EXPECT_STREQ(e.what(), "leg 1: node 2: SDO abort 0x06090030 (invalid value for parameter) on 0x60C2:01");
  }
  EXPECT_EQ(rig.master().drive(1).failure.kind, FailureKind::kSdoAbort);
}

TEST(CanopenMasterFailure, WrongDeviceTypeIsRefused) {
  CanopenRig rig;
  sim::DriveFaults f;
  f.device_type = 0x00000191;  // profile 401 (I/O module)
  rig.drives().set_faults(4, f);
  rig.power_on();
  try {
    rig.master().configure();
    FAIL() << "configure() succeeded";
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kWrongDeviceType);
    EXPECT_EQ(e.failure().node, 5);
    EXPECT_STREQ(e.what(), "leg 4: node 5: wrong device type 0x00000191 (profile 401, expected 402)");
  }
}

TEST(CanopenMasterFailure, NodeThatNeverBootsTimesOut) {
  CanopenRig rig;
  sim::DriveFaults f;
  f.silent = true;
  rig.drives().set_faults(5, f);
  rig.power_on();
  try {
    rig.master().configure();
    FAIL() << "configure() succeeded";
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kBootTimeout);
    EXPECT_EQ(e.failure().node, 6);
    EXPECT_STREQ(e.what(), "leg 5: node 6: boot time-out: no boot-up message");
  }
}

// ---------------------------------------------------------------- cycle failures

TEST(CanopenMasterFailure, EnableTimeOutNamesTheStuckState) {
  CanopenRig rig;
  rig.boot();
  sim::DriveFaults f;
  f.fail_to_enable = true;
  rig.drives().set_faults(3, f);
  rig.master().request_enable();
  const LegVector hold = rig.actual();
  const int cycles = static_cast<int>(rig.config().enable_timeout_ms / 2) + 20;
  for (int k = 0; k < cycles; ++k) rig.cycle(hold);
  const DriveStatus& d = rig.master().drive(3);
  EXPECT_EQ(d.hal_state, DriveState::kFault);
  EXPECT_EQ(d.failure.kind, FailureKind::kEnableTimeout);
  EXPECT_EQ(d.failure.state, cia402::State::kSwitchedOn);
  EXPECT_EQ(describe(d.failure), "node 4: enable time-out: stuck in 'switched on' for more than 500 ms");
  for (std::size_t i : {0u, 1u, 2u, 4u, 5u}) EXPECT_EQ(rig.master().drive(i).hal_state, DriveState::kEnabled) << i;
  hal::ActuatorFeedback fb;
  rig.master().fill_feedback(fb);
  EXPECT_TRUE(fb.any_fault);
  EXPECT_FALSE(fb.all_enabled);
}

TEST(CanopenMasterFailure, DriveFaultWithEmcyThenFaultResetAndEnableAgain) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  rig.drives().fault_now(1, 0x2310);  // over-current
  const LegVector hold = rig.actual();
  for (int k = 0; k < 10; ++k) rig.cycle(hold);
  const DriveStatus& d = rig.master().drive(1);
  EXPECT_EQ(d.hal_state, DriveState::kFault);
  EXPECT_EQ(d.failure.kind, FailureKind::kEmcy);
  EXPECT_EQ(d.failure.code, 0x2310u);
  EXPECT_EQ(d.last_emcy.code, 0x2310);
  EXPECT_EQ(describe(d.failure), "node 2: EMCY 0x2310 (current), error register 0x21");
  EXPECT_EQ(rig.drives().snapshot(1).state, cia402::State::kFault);
  EXPECT_EQ(d.state, cia402::State::kFault);
  hal::ActuatorFeedback fb;
  rig.master().fill_feedback(fb);
  EXPECT_EQ(fb.error_code[1], 0x2310);

  rig.master().request_fault_reset();
  for (int k = 0; k < 10; ++k) rig.cycle(hold);
  EXPECT_FALSE(rig.master().drive(1).failure);
  EXPECT_EQ(rig.master().drive(1).hal_state, DriveState::kDisabled);
  EXPECT_EQ(rig.drives().snapshot(1).state, cia402::State::kSwitchOnDisabled);
  EXPECT_TRUE(rig.enable_all());
}

TEST(CanopenMasterFailure, DriveStillInFaultFromAnEarlierSessionIsReportedWithItsCode) {
  CanopenRig rig;
  rig.power_on();
  rig.drives().fault_now(3, 0x8130);  // as after losing the heartbeat of a killed master
  rig.advance(std::chrono::microseconds{100});
  rig.master().configure();  // reads 0x6041 and 0x603F of the faulted drive, logs a warning
  EXPECT_EQ(rig.master().drive(3).last_emcy.code, 0x8130);
  rig.master().activate();
  const LegVector hold = rig.actual();
  for (int k = 0; k < 3; ++k) rig.cycle(hold);
  const DriveStatus& d = rig.master().drive(3);
  EXPECT_EQ(d.failure.kind, FailureKind::kDriveFault);
  EXPECT_EQ(describe(d.failure),
            "node 4: drive fault (statusword 0x0208), error code 0x8130 (heartbeat / life guard error)");
  rig.master().request_fault_reset();
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  EXPECT_FALSE(rig.master().drive(3).failure);
  EXPECT_TRUE(rig.enable_all());
}

TEST(CanopenMasterFailure, FollowingErrorFaultsTheDriveWithEmcy8611) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  LegVector target = rig.actual();
  target[0] += 0.1;  // a 10 cm step: the drive's own limits cannot follow it
  for (int k = 0; k < 20; ++k) rig.cycle(target);
  const DriveStatus& d = rig.master().drive(0);
  EXPECT_EQ(d.failure.kind, FailureKind::kEmcy);
  EXPECT_EQ(d.failure.code, emcy_code::kFollowingError);
  EXPECT_NE(d.statusword & cia402::statusword::kFollowingError, 0);
  EXPECT_NE(describe(d.failure).find("following error"), std::string::npos);
}

TEST(CanopenMasterFailure, HeartbeatLossOfADrive) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  sim::DriveFaults f;
  f.no_heartbeat = true;
  rig.drives().set_faults(4, f);
  const LegVector hold = rig.actual();
  for (int k = 0; k < 40; ++k) rig.cycle(hold);  // 80 ms: within the 100 ms time-out
  EXPECT_FALSE(rig.master().drive(4).failure);
  for (int k = 0; k < 30; ++k) rig.cycle(hold);
  const DriveStatus& d = rig.master().drive(4);
  EXPECT_EQ(d.failure.kind, FailureKind::kHeartbeatLost);
  EXPECT_GT(d.failure.code, 100u);
  EXPECT_EQ(d.hal_state, DriveState::kFault);
  // The drive is still alive on the PDOs: the master quick-stops it.
  EXPECT_EQ(rig.drives().snapshot(4).state, cia402::State::kQuickStopActive);
}

TEST(CanopenMasterFailure, MissingTpdoForNCyclesIsALateFeedbackAlarmNotADriveFault) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.bus().faults().drop_matching(0x185, 0x7FF);  // node 5's TPDOs
  const std::uint32_t n = rig.config().tpdo_missing_cycles;
  hal::ActuatorFeedback fb;
  for (std::uint32_t k = 0; k < n; ++k) {
    rig.master().fill_feedback(fb);
    EXPECT_FALSE(fb.alarm[4]) << "after " << k << " missing TPDOs";
    rig.cycle(hold);
  }
  rig.master().cycle_read(rig.now());
  const DriveStatus& d = rig.master().drive(4);
  // The drive still takes its RPDOs (heartbeat fine): it keeps following, the daemon stops on the path.
  EXPECT_FALSE(d.failure);
  EXPECT_EQ(d.hal_state, DriveState::kEnabled);
  rig.master().fill_feedback(fb);
  EXPECT_EQ(fb.alarm[4].fault, hal::LegFault::kFeedbackLate);
  EXPECT_EQ(fb.alarm[4].value, n);
  EXPECT_EQ(hal::stop_class(fb.alarm[4].fault), hal::StopClass::kPathStop);
  EXPECT_FALSE(fb.any_fault);
  EXPECT_EQ(fb.stale_cycles, n);
  EXPECT_EQ(fb.tpdo_missed[4], n);
  EXPECT_EQ(fb.tpdo_missed[3], 0u);
}

TEST(CanopenMasterFailure, BusOffLatchesEveryDriveAndRecovers) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.master_endpoint().inject_state(can::BusState::kBusOff);
  EXPECT_EQ(rig.cycle(hold), CycleResult::kFault);
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(rig.master().drive(i).failure.kind, FailureKind::kBusOff) << i;
    EXPECT_EQ(rig.master().drive(i).hal_state, DriveState::kFault) << i;
  }
  EXPECT_EQ(rig.master().last_error(), "node 1: CAN controller bus-off");
  rig.master_endpoint().recover();
  rig.master().request_fault_reset();
  for (int k = 0; k < 10; ++k) rig.cycle(hold);
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_FALSE(rig.master().drive(i).failure) << i;
  EXPECT_TRUE(rig.enable_all());
}

TEST(CanopenMasterFailure, DeadMasterMakesEveryDriveStopOnItsOwn) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  for (int k = 0; k < 300; ++k) rig.cycle(base + sine_offsets(k));  // moving
  double speed = 0;
  for (std::size_t i = 0; i < kLegs; ++i) speed = std::max(speed, std::abs(rig.drives().snapshot(i).velocity));
  EXPECT_GT(speed, 0.05);
  // kill -9: no SYNC, no RPDO, no heartbeat. The drives' own time-out (0x1016: 100 ms) must stop them.
  for (int k = 0; k < 60; ++k) rig.advance(std::chrono::microseconds{2000});
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto s = rig.drives().snapshot(i);
    EXPECT_EQ(s.last_error, emcy_code::kHeartbeat) << i;
    EXPECT_TRUE(s.state == cia402::State::kFaultReactionActive || s.state == cia402::State::kFault) << i;
  }
  for (int k = 0; k < 150; ++k) rig.advance(std::chrono::microseconds{2000});  // braking at 1 m/s^2 takes < 0.16 s
  for (std::size_t i = 0; i < kLegs; ++i) {
    const auto s = rig.drives().snapshot(i);
    EXPECT_EQ(s.state, cia402::State::kFault) << i;
    EXPECT_LT(std::abs(s.velocity), 1e-3) << i;
  }
}

TEST(CanopenMasterFailure, DriveThatRebootsWhileOperational) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  auto& tester = rig.bus().add_endpoint("tester");
  ASSERT_FALSE(tester.send(encode_nmt(NmtCommand::kResetNode, 2)));  // e.g. a brown-out of drive 2
  const LegVector hold = rig.actual();
  rig.advance(std::chrono::microseconds{100});
  for (int k = 0; k < 3; ++k) rig.cycle(hold);
  EXPECT_EQ(rig.master().drive(1).failure.kind, FailureKind::kDriveRebooted);
  EXPECT_EQ(rig.master().drive(1).hal_state, DriveState::kFault);
  EXPECT_EQ(rig.master().last_error(), "node 2: drive rebooted (boot-up message while operational)");
  for (std::size_t i : {0u, 2u, 3u, 4u, 5u}) EXPECT_FALSE(rig.master().drive(i).failure) << i;
}

TEST(CanopenMaster, OtherNodeIdsMasterIdAndUnits) {
  test::CanopenRigConfig c = CanopenRig::default_config();
  c.master_node_id = 100;
  for (std::size_t i = 0; i < kLegs; ++i) {
    c.drives[i].node_id = static_cast<NodeId>(21 + 2 * i);
    const double k = static_cast<double>(i);
    c.drives[i].units = DriveUnits{4096.0 + 1000.0 * k, 0.005, 1.43 + 0.01 * k};
  }
  c.simulation.initial_length = std::nan("");  // each drive starts at its own offset (0 counts), inside the stroke
  CanopenRig rig(c);
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_NEAR(rig.master().drive(i).actual_position, c.drives[i].units.offset, 1e-9);
  LegVector target = rig.actual() + LegVector::Constant(0.002);
  for (int k = 0; k < 200; ++k) rig.cycle(target);
  for (std::size_t i = 0; i < kLegs; ++i) {
    const double resolution = 1.0 / c.drives[i].units.counts_per_metre();
    EXPECT_NEAR(rig.master().drive(i).actual_position, target[static_cast<Eigen::Index>(i)], resolution) << i;
    EXPECT_NEAR(rig.drives().snapshot(i).position, target[static_cast<Eigen::Index>(i)], resolution) << i;
    EXPECT_EQ(rig.drives().snapshot(i).node, 21 + 2 * i);
  }
  EXPECT_FALSE(rig.master().any_fault()) << rig.master().last_error();
}

TEST(CanopenMaster, QuickStopAndDisableRequests) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.master().request_quick_stop();
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(rig.master().drive(i).hal_state, DriveState::kQuickStop);
    EXPECT_EQ(rig.drives().snapshot(i).state, cia402::State::kQuickStopActive);
  }
  rig.master().request_disable();
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(rig.master().drive(i).hal_state, DriveState::kDisabled);
    EXPECT_EQ(rig.drives().snapshot(i).state, cia402::State::kSwitchOnDisabled);
  }
  EXPECT_FALSE(rig.master().any_fault());
}

TEST(CanopenMaster, BadTargetHoldsTheLastOneAndLatches) {
  CanopenRig rig;
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  LegVector target = rig.actual();
  rig.cycle(target);
  const std::int32_t before = rig.master().drive(2).target_counts;
  target[2] = std::nan("");
  EXPECT_EQ(rig.cycle(target), CycleResult::kFault);
  EXPECT_EQ(rig.master().drive(2).failure.kind, FailureKind::kBadTarget);
  EXPECT_EQ(rig.master().drive(2).target_counts, before);
}

TEST(CanopenMaster, RefusesABusLoadOver90Percent) {
  CanopenConfig c = CanopenRig::default_config();
  c.cycle_us = 1500;  // 95.7 % cyclic
  can::VirtualBus bus;
  try {
    Master m(bus.add_endpoint(), c);
    FAIL() << "constructed";
  } catch (const CanopenError& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds 90 %"), std::string::npos) << e.what();
  }
}

// The same master and drives with real threads and the steady clock (generous time-outs: the machine
// is shared), as the daemon's virtual backend runs them.
TEST(CanopenMaster, RunsWithDrivesOnTheirOwnThread) {
  test::CanopenRigConfig c = CanopenRig::default_config();
  c.heartbeat_timeout_ms = 2000;
  c.drive_consumer_timeout_ms = 2000;
  c.sdo_timeout_ms = 1000;
  c.enable_timeout_ms = 2000;
  c.tpdo_missing_cycles = 500;
  can::VirtualBus bus;
  auto& master_ep = bus.add_endpoint("master");
  auto& drive_ep = bus.add_endpoint("drives");
  sim::SimulatedDriveSet drives(drive_ep, c, c.simulation);
  drives.start();
  Master master(master_ep, c);
  master.configure();
  master.activate();
  master.request_enable();
  LegVector hold = LegVector::Constant(1.6);
  auto next = std::chrono::steady_clock::now();
  int k = 0;
  for (; k < 1000 && !master.all_enabled(); ++k) {
    next += milliseconds{2};
    std::this_thread::sleep_until(next);
    master.cycle_read(std::chrono::steady_clock::now());
    master.cycle_write(hold, std::chrono::steady_clock::now());
  }
  EXPECT_TRUE(master.all_enabled()) << master.last_error();
  master.deactivate();
  drives.stop();
}

// Master::sent_target is the target of the RPDO on the bus, count for count, in every cycle: while the
// drives follow (the command rounded to counts) and through a disable (held last targets, then actual
// positions), which the command no longer tells.
TEST(MasterSentTarget, IsTheTargetOfTheRpdoOnTheBus) {
  test::CanopenRigOptions options;
  options.tester = true;
  CanopenRig rig(CanopenRig::default_config(), options);
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector start = rig.actual();
  rig.heard();
  std::size_t cycles = 0, held = 0;
  const auto check_cycle = [&](const LegVector& command) {
    rig.cycle(command);
    std::array<bool, kLegs> seen{};
    for (const auto& frame : rig.heard()) {
      const auto cob = classify_cob_id(frame.id);
      if (cob.kind != CobKind::kRpdo1) continue;
      const auto pdo = decode_rpdo(frame);
      ASSERT_TRUE(pdo.has_value());
      const auto leg = static_cast<std::size_t>(cob.node - 1);
      const auto& units = rig.config().drives[leg].units;
      EXPECT_EQ(rig.master().sent_target(leg), units.to_metres(pdo->target_position)) << "cycle " << cycles;
      std::int32_t rounded = 0;
      ASSERT_TRUE(units.to_counts(command[static_cast<Eigen::Index>(leg)], rounded));
      if (pdo->target_position != rounded) ++held;
      seen[leg] = true;
    }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), true), static_cast<long>(kLegs)) << "cycle " << cycles;
    ++cycles;
  };
  // Following: 0.05 m/s on every leg for 100 cycles, the sent target is the command rounded.
  LegVector command = start;
  for (int k = 1; k <= 100; ++k) {
    command = start + LegVector::Constant(0.05 * 0.002 * k);
    check_cycle(command);
  }
  EXPECT_EQ(held, 0u) << "targets off the rounded command while following";
  // Disable while the command goes on: the powered drives keep their last target, then get their
  // actual positions; neither is the command.
  rig.master().request_disable();
  for (int k = 101; k <= 130; ++k) check_cycle(start + LegVector::Constant(0.05 * 0.002 * k));
  EXPECT_GT(held, 0u);
  EXPECT_FALSE(rig.master().all_enabled());
}
