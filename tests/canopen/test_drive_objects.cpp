// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The drive objects and the config's sdo lists as the master writes them: every value lands in the
// simulated drive, every value the drive does not take refuses the start naming the leg, the node, the
// object and both values; the identity check catches a foreign drive and swapped node ids.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "hal/canopen/bus_probe.hpp"
#include "hal/canopen/drive_objects.hpp"
#include "rig.hpp"

using namespace stewart;
using namespace stewart::canopen;
using stewart::test::CanopenRig;

namespace {
/// A config whose drive objects all differ from the simulated drive's factory values, so a write the
/// drive ignores shows in the read-back.
CanopenConfig distinct_config() {
  CanopenConfig c = CanopenRig::default_config();
  c.objects.abort_connection = AbortConnection::kQuickStop;
  c.objects.error_behaviour = ErrorBehaviour::kNoChange;
  c.objects.quick_stop_option = 5;
  c.objects.fault_reaction_option = 1;
  c.objects.following_error_window = 0.03;
  return c;
}

std::uint32_t factory_value(const sim::DriveObjectValues& o, std::uint16_t index, std::uint8_t sub) {
  switch (index) {
    case object::kAbortConnection:
      return static_cast<std::uint16_t>(o.abort_connection);
    case object::kErrorBehaviour:
      return o.error_behaviour;
    case object::kQuickStopOption:
      return static_cast<std::uint16_t>(o.quick_stop_option);
    case object::kFaultReactionOption:
      return static_cast<std::uint16_t>(o.fault_reaction_option);
    case object::kProfileDeceleration:
      return o.profile_deceleration;
    case object::kQuickStopDeceleration:
      return o.quick_stop_deceleration;
    case object::kFollowingErrorWindow:
      return o.following_error_window;
    case object::kFollowingErrorTimeout:
      return o.following_error_timeout;
    case object::kSoftwarePositionLimit:
      return static_cast<std::uint32_t>(sub == 1 ? o.position_min : o.position_max);
    case object::kMaxProfileVelocity:
      return o.max_profile_velocity;
    case object::kMaxMotorSpeed:
      return o.max_motor_speed;
    default:
      return 0xFFFFFFFFu;
  }
}

/// The drive of `leg` confirms writes to `index` but keeps its own value (a parameter locked on it).
void lock_object(CanopenRig& rig, std::size_t leg, std::uint16_t index) {
  sim::DriveFaults f;
  f.ignore_write_index = index;
  rig.drives().set_faults(leg, f);
}

/// Powers the drives and runs configure(), which must refuse: the error it threw, or nothing (and a
/// test failure) when it succeeded.
std::optional<CanopenError> refused_configure(CanopenRig& rig) {
  rig.power_on();
  try {
    rig.master().configure();
  } catch (const CanopenError& e) {
    return e;
  }
  ADD_FAILURE() << "configure() succeeded";
  return std::nullopt;
}
}  // namespace

TEST(DriveObjects, DerivedFromTheLegLimitsIdenticalOnEveryLegInSiUnits) {
  CanopenConfig c = CanopenRig::default_config();
  c.drives[3].units = DriveUnits{4096.0, 0.005, 1.43};  // another encoder and spindle on one leg
  const ResolvedDriveObjects r = resolve_drive_objects(c);
  EXPECT_DOUBLE_EQ(r.settings.quick_stop_deceleration, c.limits.acceleration);
  EXPECT_DOUBLE_EQ(r.settings.profile_deceleration, 0.5 * c.limits.acceleration);
  EXPECT_DOUBLE_EQ(r.settings.max_velocity, 1.2 * c.limits.velocity);
  EXPECT_DOUBLE_EQ(r.position_min, c.limits.stroke_min + c.objects.position_limit_margin);
  EXPECT_DOUBLE_EQ(r.position_max, c.limits.stroke_max - c.objects.position_limit_margin);
  for (std::size_t leg = 0; leg < kLegs; ++leg) {
    const double cpm = c.drives[leg].units.counts_per_metre();
    for (const ObjectWrite& w : drive_object_writes(c, leg)) {
      if (w.index == object::kQuickStopDeceleration) {
        EXPECT_NEAR(w.value / cpm, 0.6, 1.0 / cpm) << leg;
      }
      if (w.index == object::kProfileDeceleration) {
        EXPECT_NEAR(w.value / cpm, 0.3, 1.0 / cpm) << leg;
      }
      if (w.index == object::kSoftwarePositionLimit && w.sub == 1) {
        EXPECT_NEAR(c.drives[leg].units.to_metres(static_cast<std::int32_t>(w.value)), r.position_min,
                    1.0 / cpm);
      }
      if (w.index == object::kMaxMotorSpeed) {
        EXPECT_NEAR(w.value, 0.24 / c.drives[leg].units.lead * 60, 0.5);
      }
    }
  }
}

TEST(DriveObjects, WrittenToEveryDriveAndReadBack) {
  CanopenRig rig(distinct_config());
  rig.boot();
  for (std::size_t leg = 0; leg < kLegs; ++leg) {
    const auto o = rig.drives().snapshot(leg).objects;
    for (const ObjectWrite& w : drive_object_writes(rig.config(), leg)) {
      EXPECT_EQ(factory_value(o, w.index, w.sub), w.value) << "leg " << leg << " " << w.name;
    }
  }
}

// One case per object: the drive confirms the write but keeps its own value (a parameter locked on
// the drive). configure() must refuse, and say which leg, node and object, and both values.
TEST(DriveObjects, EveryObjectTheDriveDoesNotTakeRefusesTheStart) {
  const CanopenConfig c = distinct_config();
  const sim::DriveObjectValues factory = [&] {
    CanopenRig probe(c);
    probe.power_on();
    return probe.drives().snapshot(2).objects;
  }();
  int cases = 0;
  for (const ObjectWrite& w : drive_object_writes(c, 2)) {
    if (w.index == object::kSoftwarePositionLimit && w.sub == 2) continue;  // sub 1 is refused first
    const std::uint32_t kept = factory_value(factory, w.index, w.sub);
    ASSERT_NE(kept, w.value) << w.name << ": the test needs a value the drive does not have already";
    SCOPED_TRACE(w.name);
    CanopenRig rig(c);
    lock_object(rig, 2, w.index);
    if (const auto e = refused_configure(rig)) {
      EXPECT_EQ(e->failure().kind, FailureKind::kVerifyMismatch) << e->what();
      EXPECT_EQ(e->failure().node, 3);
      EXPECT_EQ(e->failure().index, w.index);
      EXPECT_EQ(e->failure().sub, w.sub);
      EXPECT_EQ(e->failure().code, w.value);
      EXPECT_EQ(e->failure().detail, kept);
      const std::string expected = fmt::format("leg 2: node 3: 0x{:04X}:{:02X} read back {} after writing {}",
                                               w.index, w.sub, format_object_value(kept, w.size, w.is_signed),
                                               format_object_value(w.value, w.size, w.is_signed));
      EXPECT_EQ(std::string(e->what()).substr(0, expected.size()), expected) << e->what();
    }
    EXPECT_EQ(rig.master().drive(2).hal_state, hal::DriveState::kFault);
    EXPECT_THROW(rig.master().activate(), CanopenError);  // nothing is enabled after a refusal
    ++cases;
  }
  EXPECT_EQ(cases, 11);
}

TEST(DriveObjects, CommunicationObjectsAreVerifiedToo) {
  for (std::uint16_t index :
       {std::uint16_t{0x1017}, std::uint16_t{0x1016}, std::uint16_t{0x1006}, std::uint16_t{0x6060}}) {
    SCOPED_TRACE(fmt::format("object 0x{:04X}", index));
    CanopenRig rig;
    lock_object(rig, 0, index);
    if (const auto e = refused_configure(rig)) {
      EXPECT_EQ(e->failure().kind, FailureKind::kVerifyMismatch) << e->what();
      EXPECT_EQ(e->failure().index, index) << e->what();
    }
  }
}

TEST(DriveObjects, TypedSdoListsIncludingASegmentedStringAreWrittenAndReadBack) {
  CanopenConfig c = CanopenRig::default_config();
  const auto entry = [](std::uint16_t index, std::uint8_t sub, SdoType type, std::vector<std::uint8_t> bytes,
                        std::string text) {
    SdoWrite w;
    w.index = index;
    w.sub = sub;
    w.type = type;
    w.bytes = std::move(bytes);
    w.text = std::move(text);
    w.source = "rig.yaml:7";
    return w;
  };
  const std::string label = "hexapod leg, rig 1";  // 18 bytes: three segments
  c.sdo.push_back(entry(0x2000, 0, SdoType::kString, {label.begin(), label.end()}, label));
  c.sdo.push_back(entry(0x2001, 1, SdoType::kI8, {0xFB}, "-5"));
  c.sdo.push_back(entry(0x2001, 2, SdoType::kU16, {0x2C, 0x01}, "300"));
  c.sdo.push_back(entry(0x2001, 3, SdoType::kI32, {0x60, 0x79, 0xFE, 0xFF}, "-100000"));
  c.drives[4].sdo.push_back(entry(0x2001, 4, SdoType::kU32, {0xEF, 0xBE, 0xAD, 0xDE}, "0xDEADBEEF"));
  {
    CanopenRig rig(c);
    rig.boot();
    for (std::size_t leg = 0; leg < kLegs; ++leg) {
      const auto o = rig.drives().snapshot(leg).objects;
      EXPECT_EQ(std::string(o.label.data(), o.label_size), label) << leg;
      EXPECT_EQ(o.vendor[0], -5);
      EXPECT_EQ(o.vendor[1], 300);
      EXPECT_EQ(o.vendor[2], -100000);
      EXPECT_EQ(o.vendor[3], leg == 4 ? 0xDEADBEEF : 0) << leg;
    }
  }
  // An entry the drive keeps its own value of: refused with the leg, the node, the type, the entry's
  // source and both values.
  struct LockedEntry {
    std::size_t leg;
    std::uint16_t index;
    const char* message;
  };
  for (const LockedEntry& locked :
       {LockedEntry{1, 0x2000,
                    "leg 1: node 2: 0x2000:00 (string from the sdo entry at rig.yaml:7) read back \"\" after "
                    "writing \"hexapod leg, rig 1\", refusing to enable"},
        LockedEntry{0, 0x2001,
                    "leg 0: node 1: 0x2001:01 (i8 from the sdo entry at rig.yaml:7) read back 0 after "
                    "writing -5, refusing to enable"}}) {
    SCOPED_TRACE(fmt::format("leg {}, object 0x{:04X}", locked.leg, locked.index));
    CanopenRig rig(c);
    lock_object(rig, locked.leg, locked.index);
    if (const auto e = refused_configure(rig)) {
      EXPECT_STREQ(e->what(), locked.message);
    }
  }
  {  // an entry the drive does not have: the drive's abort, named
    c.sdo.push_back(entry(0x2002, 0, SdoType::kU8, {1}, "1"));
    CanopenRig rig(c);
    if (const auto e = refused_configure(rig)) {
      EXPECT_EQ(e->failure().kind, FailureKind::kSdoAbort);
      EXPECT_EQ(e->failure().code, 0x06020000u);
    }
  }
}

TEST(Identity, ForeignDriveIsRefusedWithLegNodeAndValues) {
  CanopenConfig c = CanopenRig::default_config();
  c.identity.vendor_id = 0x00535457;
  c.identity.product_code = 0x00000403;  // the rig expects another product
  CanopenRig rig(c);
  const auto e = refused_configure(rig);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->failure().kind, FailureKind::kIdentityMismatch);
  EXPECT_STREQ(e->what(),
               "leg 0: node 1: identity 0x1018:02 (product code) is 0x00000402, the config expects "
               "0x00000403: not the drive this rig is configured for, refusing to start");
  // nothing was written to it: its heartbeat producer is still at the factory value
  EXPECT_EQ(rig.drives().snapshot(0).objects.abort_connection, 1);
  EXPECT_THROW(rig.master().activate(), CanopenError);
}

TEST(Identity, SwappedNodeIdsAreCaughtByTheSerialNumbers) {
  CanopenConfig c = CanopenRig::default_config();
  c.identity.vendor_id = 0x00535457;
  c.identity.product_code = 0x00000402;
  for (std::size_t i = 0; i < kLegs; ++i) c.drives[i].serial = 0x5000u + static_cast<std::uint32_t>(i);
  {
    CanopenRig rig(c);
    rig.boot();  // the right drives: accepted, identity kept for diagnostics
    EXPECT_EQ(rig.master().drive(3).identity[3], 0x5003u);
    EXPECT_EQ(rig.master().drive(3).identity[0], 0x00535457u);
  }
  CanopenConfig swapped = c;  // the drives of legs 1 and 4 carry each other's node id
  std::swap(swapped.drives[1].node_id, swapped.drives[4].node_id);
  CanopenRig rig(c, swapped);
  const auto e = refused_configure(rig);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->failure().kind, FailureKind::kIdentityMismatch);
  EXPECT_STREQ(e->what(),
               "leg 1: node 2: identity 0x1018:04 (serial number) is 0x00005004, the config expects "
               "0x00005001: another leg's drive answers on this node id (swapped node ids?), refusing to "
               "start");
}

TEST(BusProbe, ReadsIdentityAndStateWithoutWritingAndNamesEveryMismatch) {
  CanopenConfig c = CanopenRig::default_config();
  c.identity.vendor_id = 0x00535457;
  c.identity.product_code = 0x00000402;
  for (std::size_t i = 0; i < kLegs; ++i) c.drives[i].serial = 0x1000u + static_cast<std::uint32_t>(i);
  CanopenConfig swapped = c;  // legs 1 and 4 swapped on the bus
  std::swap(swapped.drives[1].node_id, swapped.drives[4].node_id);
  CanopenRig rig(c, swapped);
  sim::DriveFaults silent;
  silent.silent = true;
  rig.drives().set_faults(5, silent);
  rig.power_on();
  auto& probe_end = rig.bus().add_endpoint("probe");
  ProbeHooks hooks;
  hooks.now = [&] { return rig.now(); };
  hooks.wait = [&](std::chrono::steady_clock::time_point) { rig.advance(std::chrono::microseconds{200}); };
  const ProbeResult r = probe_bus(probe_end, c, std::chrono::milliseconds{50}, hooks);
  ASSERT_EQ(r.drives.size(), kLegs);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.drives[0].problems.empty());
  EXPECT_EQ(r.drives[0].identity[3], 0x1000u);
  EXPECT_EQ(r.drives[0].name, "stewartd simulated CiA 402 drive");  // 32 bytes: a segmented upload
  EXPECT_FALSE(r.drives[0].nmt);  // factory 0x1017 = 0: no heartbeat, and the probe writes none
  EXPECT_NEAR(*r.drives[0].position, 1.6, 1e-6);
  ASSERT_EQ(r.drives[1].problems.size(), 1u);
  EXPECT_EQ(r.drives[1].problems[0],
            "0x1018:04 (serial number) is 0x00001004, the config expects 0x00001001");
  EXPECT_FALSE(r.drives[5].answered);
  const std::string text = format_probe(r);
  EXPECT_NE(
      text.find("    leg 4 (node 5): 0x1018:04 (serial number) is 0x00001001, the config expects 0x00001004"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("5   6     no answer"), std::string::npos) << text;
  EXPECT_NE(text.find("bus probe FAILED"), std::string::npos);
  // read-only: the drives are as they powered on
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(rig.drives().snapshot(i).objects.abort_connection, 1);
  EXPECT_EQ(rig.drives().snapshot(0).nmt, NmtState::kPreOperational);
}
