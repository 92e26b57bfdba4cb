// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The master's cycle and supervision against six simulated drives (manual clock): SYNC first and the
// one-cycle latency, TX failures counted and latched, the TPDO watchdog without SYNC, a TPDO time-out
// as late feedback (path stop), the host-side following error, EMCY warnings against errors, a drive
// that reboots and is configured again, drives found enabled at start-up, and a disable that never
// steps the target.
#include <gtest/gtest.h>

#include <cmath>

#include "canopen/rig.hpp"
#include "hal/canopen/pdo.hpp"

using namespace stewart;
using namespace stewart::canopen;
using hal::LegFault;
using hal::StopClass;
using stewart::test::CanopenRig;
using stewart::test::CanopenRigOptions;

namespace {

hal::SupervisionConfig default_supervision() {
  hal::SupervisionConfig s;
  s.following_error_limit = 0.010;  // [m]
  s.following_error_time = 0.020;   // [s]
  return s;
}

/// The rig of these tests: every master supervised with `supervision`, a tester hearing every frame.
CanopenRigOptions supervised(const hal::SupervisionConfig& supervision = default_supervision()) {
  CanopenRigOptions options;
  options.supervision = supervision;
  options.tester = true;
  return options;
}

/// A ramp of every leg at `speed` [m/s] from `base`, k cycles in.
LegVector ramp(const LegVector& base, double speed, int k, double period = 0.002) {
  return base + LegVector::Constant(speed * k * period);
}

bool is_rpdo(const can::CanFrame& f) {
  return f.id > 0x200 && f.id <= 0x27F;
}

}  // namespace

TEST(MasterCycle, SyncLeavesFirstAndTheRpdosOfTheCycleAreAppliedAtTheNextSync) {
  CanopenRig rig(CanopenRig::default_config(), supervised());
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  rig.heard();
  const auto target = [&](int k) { return ramp(base, 0.05, k + 1); };
  for (int k = 0; k < 20; ++k) {
    rig.master().cycle_read(rig.now());
    auto frames = rig.heard();
    ASSERT_FALSE(frames.empty());
    EXPECT_EQ(frames.front().id, cob::kSync) << "cycle " << k << ": the SYNC leaves before anything else";
    rig.master().cycle_write(target(k), rig.now());
    frames = rig.heard();
    int rpdos = 0;
    for (const auto& f : frames) {
      EXPECT_NE(f.id, cob::kSync) << "cycle " << k << ": one SYNC per cycle, at its start";
      rpdos += is_rpdo(f);
    }
    EXPECT_EQ(rpdos, 6);
    rig.advance(std::chrono::microseconds{rig.config().cycle_us});  // the drives answer
    rig.heard();                                                    // (their TPDOs)
    // At this cycle's SYNC the drives applied the previous cycle's RPDO; this cycle's waits for the next.
    if (k > 0) {
      EXPECT_NEAR(rig.drives().snapshot(0).target, target(k - 1)[0], 1e-6) << "cycle " << k;
    }
  }
}

TEST(MasterCycle, TxFailuresAreCountedPerDriveAndNConsecutiveLatch) {
  auto sup = default_supervision();
  sup.send_failure_cycles = 4;
  CanopenRig rig(CanopenRig::default_config(), supervised(sup));
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  // Three refused RPDOs to node 4, then one that goes out: counted, not latched.
  rig.refusing().refuse(0x204, 0x7FF, 3);
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  auto fb = rig.feedback();
  EXPECT_EQ(fb.tx_errors[3], 3u);
  EXPECT_EQ(fb.tx_errors[2], 0u);
  EXPECT_FALSE(fb.alarm[3]);
  // Four in a row: the leg cannot be commanded.
  rig.refusing().refuse(0x204, 0x7FF, 4);
  for (int k = 0; k < 4; ++k) rig.cycle(hold);
  fb = rig.feedback();
  EXPECT_EQ(fb.tx_errors[3], 7u);
  EXPECT_EQ(fb.alarm[3].fault, LegFault::kSendFailed);
  EXPECT_EQ(fb.alarm[3].value, 4.0);
  EXPECT_EQ(fb.alarm[3].limit, 4.0);
  EXPECT_EQ(hal::stop_class(fb.alarm[3].fault), StopClass::kQuickStop);
  EXPECT_TRUE(fb.any_fault);
  for (std::size_t i : {0u, 1u, 2u, 4u, 5u}) EXPECT_FALSE(fb.alarm[i]) << i;
  // A fault reset clears it.
  rig.master().request_fault_reset();
  rig.cycle(hold);
  rig.cycle(hold);
  EXPECT_FALSE(rig.feedback().alarm[3]);
}

TEST(MasterCycle, TheTpdoWatchdogRunsWhenTheSyncIsRefused) {
  auto sup = default_supervision();
  sup.send_failure_cycles = 100;  // watch the TPDO watchdog alone
  CanopenRig rig(CanopenRig::default_config(), supervised(sup));
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.refusing().refuse(cob::kSync, 0x7FF, 1000);  // every SYNC refused: the drives send no TPDO
  const std::uint32_t n = rig.config().tpdo_missing_cycles;
  for (std::uint32_t k = 0; k <= n; ++k) rig.cycle(hold);
  const auto fb = rig.feedback();
  EXPECT_EQ(fb.sync_errors, n + 1);
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(fb.alarm[i].fault, LegFault::kFeedbackLate) << i;
    EXPECT_GE(fb.tpdo_missed[i], n) << i;
    EXPECT_EQ(fb.state[i], hal::DriveState::kEnabled) << i;  // still following: a path stop is possible
  }
}

TEST(MasterCycle, SyncRefusedNTimesInARowLatchesSendFailedOnEveryLeg) {
  auto sup = default_supervision();
  sup.send_failure_cycles = 3;
  CanopenRig rig(CanopenRig::default_config(), supervised(sup));
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.refusing().refuse(cob::kSync, 0x7FF, 3);
  for (int k = 0; k < 3; ++k) rig.cycle(hold);
  const auto fb = rig.feedback();
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_EQ(fb.alarm[i].fault, LegFault::kSendFailed) << i;
}

TEST(MasterSupervision, HostFollowingErrorLatchesWithTheLegAndTheFigures) {
  CanopenRig rig(CanopenRig::default_config(), supervised());
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  // Node 3 stops hearing its RPDOs (a broken wire to one drive): it holds while the others follow.
  rig.bus().faults().drop_matching(0x203, 0x7FF);
  const double speed = 0.1;  // [m/s]: 10 mm behind after 100 ms
  int first_over = -1;
  int latched_at = -1;
  for (int k = 1; k < 200 && latched_at < 0; ++k) {
    rig.cycle(ramp(base, speed, k));
    const auto fb = rig.feedback();
    if (first_over < 0 && fb.following_error[2] > 0.010) first_over = k;
    if (fb.alarm[2]) latched_at = k;
    for (std::size_t i : {0u, 1u, 3u, 4u, 5u}) ASSERT_FALSE(fb.alarm[i]) << "leg " << i << " cycle " << k;
  }
  ASSERT_GT(first_over, 0);
  ASSERT_GT(latched_at, 0);
  // Latched once the excess lasted following_error_time (20 ms = 10 cycles), not at the first excess.
  EXPECT_GE(latched_at - first_over, 10);
  EXPECT_LE(latched_at - first_over, 11);
  const auto fb = rig.feedback();
  EXPECT_EQ(fb.alarm[2].fault, LegFault::kFollowingError);
  EXPECT_GT(fb.alarm[2].value, 0.010);
  EXPECT_EQ(fb.alarm[2].limit, 0.010);
  EXPECT_EQ(hal::stop_class(fb.alarm[2].fault), StopClass::kQuickStop);
  EXPECT_TRUE(fb.any_fault);
  // The healthy legs lag their ramp by less than the limit (the simulated servo accelerates at 1 m/s^2
  // into the 0.1 m/s ramp: 5 mm).
  for (std::size_t i : {0u, 1u, 3u, 4u, 5u}) EXPECT_LT(fb.following_error[i], 0.008) << i;
}

TEST(MasterSupervision, ABriefExcessUnderTheTimeDoesNotLatch) {
  auto sup = default_supervision();
  sup.following_error_time = 0.5;
  CanopenRig rig(CanopenRig::default_config(), supervised(sup));
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  rig.bus().faults().drop_matching(0x203, 0x7FF);
  int k = 1;
  for (; k < 80; ++k) rig.cycle(ramp(base, 0.1, k));  // 0.16 s, up to 16 mm behind
  EXPECT_GT(rig.feedback().following_error[2], 0.010);
  rig.bus().faults().clear();
  const LegVector end = ramp(base, 0.1, k);
  for (int j = 0; j < 100; ++j) rig.cycle(end);  // it catches up
  const auto fb = rig.feedback();
  EXPECT_LT(fb.following_error[2], 0.001);
  EXPECT_FALSE(fb.alarm[2]);
}

TEST(MasterSupervision, DriveFollowingErrorEmcy8611IsAFollowingErrorAlarm) {
  CanopenRig rig(CanopenRig::default_config(), supervised());
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.drives().fault_now(1, emcy_code::kFollowingError);
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  const auto fb = rig.feedback();
  EXPECT_EQ(fb.alarm[1].fault, LegFault::kFollowingError);
  EXPECT_EQ(fb.alarm[1].code, emcy_code::kFollowingError);
  EXPECT_EQ(hal::stop_class(fb.alarm[1].fault), StopClass::kQuickStop);
}

TEST(MasterSupervision, EmcyWarningKeepsTheDriveFollowingAnErrorDoesNot) {
  CanopenRig rig(CanopenRig::default_config(), supervised());
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.drives().warn_now(3, 0x8120);  // CAN error passive
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  auto fb = rig.feedback();
  EXPECT_EQ(fb.alarm[3].fault, LegFault::kEmcyWarning);
  EXPECT_EQ(fb.alarm[3].code, 0x8120);
  EXPECT_EQ(hal::stop_class(fb.alarm[3].fault), StopClass::kPathStop);
  EXPECT_EQ(fb.state[3], hal::DriveState::kEnabled);
  EXPECT_FALSE(rig.master().drive(3).failure);
  EXPECT_FALSE(fb.any_fault);
  EXPECT_EQ(fb.emcy_warnings, 1u);
  // An EMCY not listed as a warning (0x2310: continuous over-current) is an error: that drive is
  // quick-stopped by the master and the platform must quick-stop.
  rig.drives().warn_now(4, 0x2310);
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  fb = rig.feedback();
  EXPECT_EQ(rig.master().drive(4).failure.kind, FailureKind::kEmcy);
  EXPECT_EQ(fb.alarm[4].fault, LegFault::kDriveFault);
  EXPECT_EQ(fb.alarm[4].code, 0x2310);
  EXPECT_EQ(hal::stop_class(fb.alarm[4].fault), StopClass::kQuickStop);
  EXPECT_TRUE(fb.any_fault);
}

TEST(MasterSupervision, ADriveThatRebootsIsReportedAndConfiguredAgainWithoutARestart) {
  CanopenRig rig(CanopenRig::default_config(), supervised());
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector hold = rig.actual();
  rig.drives().power_cycle(1, rig.now());  // power loss and return of drive 2
  for (int k = 0; k < 5; ++k) rig.cycle(hold);
  auto fb = rig.feedback();
  EXPECT_EQ(fb.alarm[1].fault, LegFault::kDriveRebooted);
  EXPECT_EQ(hal::stop_class(fb.alarm[1].fault), StopClass::kQuickStop);
  EXPECT_EQ(rig.master().drive(1).reboots, 1u);
  ASSERT_TRUE(rig.master().needs_reconfigure());
  EXPECT_NE(rig.drives().snapshot(1).mode, cia402::kModeCsp);  // its configuration is gone

  rig.master().reconfigure_rebooted();
  EXPECT_FALSE(rig.master().needs_reconfigure());
  const auto s = rig.drives().snapshot(1);
  EXPECT_EQ(s.mode, cia402::kModeCsp);
  EXPECT_EQ(s.nmt, NmtState::kOperational);
  rig.master().request_fault_reset();
  for (int k = 0; k < 10; ++k) rig.cycle(rig.actual());
  fb = rig.feedback();
  for (std::size_t i = 0; i < kLegs; ++i) EXPECT_FALSE(fb.alarm[i]) << i;
  EXPECT_FALSE(fb.any_fault);
  EXPECT_TRUE(rig.enable_all());
  // It follows again.
  const LegVector base = rig.actual();
  for (int k = 1; k <= 100; ++k) rig.cycle(ramp(base, 0.05, k));
  EXPECT_NEAR(rig.master().drive(1).actual_position, base[1] + 0.05 * 0.2, 0.002);
}

TEST(MasterStartUp, ADriveFoundEnabledIsHeldWhereItStandsWithoutDisabling) {
  CanopenRig rig(CanopenRig::default_config(), supervised());
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  for (int k = 1; k <= 50; ++k) rig.cycle(ramp(base, 0.05, k));
  for (int k = 0; k < 50; ++k) rig.cycle(ramp(base, 0.05, 50));  // at rest, enabled
  const LegVector stand = rig.actual();
  // The daemon dies and comes back (Restart=on-failure) within the drives' consumer time-out.
  rig.new_master();
  rig.heard();
  rig.master().configure();
  rig.master().activate();
  for (int k = 0; k < 20; ++k) rig.cycle(LegVector::Constant(1.7));  // the caller's targets are not used yet
  for (const auto& f : rig.heard()) {
    if (!is_rpdo(f)) continue;
    const auto pdo = decode_rpdo(f);
    ASSERT_TRUE(pdo);
    EXPECT_NE(pdo->controlword, cia402::controlword::kDisableVoltage) << "id 0x" << std::hex << f.id;
  }
  for (std::size_t i = 0; i < kLegs; ++i) {
    EXPECT_EQ(rig.drives().snapshot(i).state, cia402::State::kOperationEnabled) << i;
    EXPECT_NEAR(rig.drives().snapshot(i).position, stand[static_cast<Eigen::Index>(i)], 1e-4) << i;
    EXPECT_TRUE(rig.master().drive(i).held) << i;
  }
  // Then a normal enable: it follows from where it stands.
  ASSERT_TRUE(rig.enable_all());
  EXPECT_FALSE(rig.master().drive(0).held);
}

TEST(MasterStartUp, ADriveFoundEnabledRefusesStartUpWhenConfigured) {
  auto sup = default_supervision();
  sup.enabled_at_start = hal::EnabledAtStart::kRefuse;
  CanopenRig rig(CanopenRig::default_config(), supervised(sup));
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  rig.new_master();
  try {
    rig.master().configure();
    FAIL() << "configure() accepted a drive in operation enabled";
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kFoundEnabled);
    EXPECT_EQ(e.failure().node, 1);
    EXPECT_NE(std::string(e.what()).find("found in operation enabled at start-up"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(rig.drives().snapshot(0).state, cia402::State::kOperationEnabled);  // left as it was
}

TEST(MasterCycle, TheDisablingRpdoCarriesTheLastTargetNotTheActualPosition) {
  CanopenRig rig(CanopenRig::default_config(), supervised());
  rig.boot();
  ASSERT_TRUE(rig.enable_all());
  const LegVector base = rig.actual();
  for (int k = 1; k <= 100; ++k) rig.cycle(ramp(base, 0.1, k));  // moving: the drives lag the command
  const std::int32_t last_target = rig.master().drive(0).target_counts;
  EXPECT_GT(std::abs(last_target - rig.master().drive(0).actual_counts), 100);
  rig.heard();
  rig.master().request_disable();
  rig.cycle(rig.actual());  // whatever the caller passes: a disabling drive keeps its last target
  bool seen = false;
  for (const auto& f : rig.heard()) {
    if (f.id != 0x201) continue;
    const auto pdo = decode_rpdo(f);
    ASSERT_TRUE(pdo);
    EXPECT_EQ(pdo->controlword, cia402::controlword::kDisableVoltage);
    EXPECT_EQ(pdo->target_position, last_target);
    seen = true;
  }
  EXPECT_TRUE(seen);
}
