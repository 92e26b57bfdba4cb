// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The loop body allocates nothing: Controller::cycle with the virtual backend (CANopen master + six
// simulated drives on the in-process bus) through enable, a move, a retarget, a stream with its
// time-out, a stop, an injected fault and the shutdown sequence, at the real 2 ms period, recording
// every cycle. Every heap allocation on the loop's thread is counted (tests/support/allocation_counter.hpp).
// The same rig, without fault injection, checks that the controller refuses inject_fault then.
#include <gtest/gtest.h>

#include <time.h>
#include <unistd.h>

#include <cmath>
#include <random>

#include "daemon/controller.hpp"
#include "daemon/daemon_config.hpp"
#include "daemon/rig_model.hpp"
#include "hal/backends/virtual_hal.hpp"
#include "support/allocation_counter.hpp"
#include "support/property_args.hpp"

namespace stewart::daemon {
namespace {

std::int64_t now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

struct Rig {
  DeploymentConfig config = load_deployment_config(std::string(STEWART_SOURCE_DIR) + "/config/stewartd-virtual.yaml");
  DeploymentModel model{config};
  hal::VirtualHal hal{config.canopen, config.simulation};
  CommandQueue commands;
  AckQueue acks;
  Seqlock<Telemetry> telemetry;
  RtLog log;
  Recorder recorder;
  std::unique_ptr<Controller> controller;
  LoopTiming timing;
  std::int64_t deadline = 0;

  /// with_fault_injection = false: as on the canopen backend, the controller gets no FaultInjection.
  explicit Rig(bool with_fault_injection = true) {
    EXPECT_EQ(hal.configure(), hal::Result::kOk) << hal.last_error();
    EXPECT_EQ(hal.activate(), hal::Result::kOk) << hal.last_error();
    ControllerSettings s;
    s.period = config.daemon.period;
    s.stream_timeout = config.daemon.stream_timeout;
    s.neutral_pose = config.rig.geometry.neutral_pose;
    // Engage / park moves and a lost input that parks after 0.1 s (prepared off the loop, as main does).
    planner::MoveRequest neutral{config.motion.frame.neutral, 0.0, kNeutralMoveId};
    s.neutral_move = model.planner->validate_move(neutral, neutral.pose).value;
    planner::MoveRequest park{config.motion.park_pose, 0.0, kParkMoveId, config.motion.park_limit_fraction};
    s.park_move = model.planner->validate_move(park, park.pose).value;
    EXPECT_TRUE(s.neutral_move.valid() && s.park_move.valid());
    s.input_lost = InputLostAction::kPark;
    s.input_lost_hold = 0.1;
    controller = std::make_unique<Controller>(s, hal, *model.planner, commands, acks, telemetry, log, recorder);
    if (with_fault_injection) controller->set_fault_injection(&hal);
    timing.period_ns = 2'000'000;
    deadline = now_ns();
    timing.started_ns = deadline;
  }
  ~Rig() { hal.deactivate(); }

  /// Runs n cycles at the real period (sleeping to absolute deadlines like the loop thread).
  void run(int n) {
    for (int i = 0; i < n; ++i) {
      deadline += timing.period_ns;
      const timespec t{static_cast<time_t>(deadline / 1'000'000'000), static_cast<long>(deadline % 1'000'000'000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr);
      controller->cycle(now_ns(), timing);
      ++timing.cycles;
    }
  }
  void push(LoopCommand::Kind kind, std::uint64_t ticket = 0) {
    LoopCommand c;
    c.kind = kind;
    c.ticket = ticket;
    ASSERT_TRUE(commands.try_push(c));
  }
  Pose pose() const {
    Pose p;
    const auto& t = controller->telemetry();
    for (int i = 0; i < 6; ++i) p[i] = t.pose[static_cast<std::size_t>(i)];
    return p;
  }
};

TEST(LoopAllocation, CycleNeverAllocates) {
  Rig rig;
  std::mt19937_64 rng(test::property_args().seed);
  std::uniform_real_distribution<double> small(-0.04, 0.04);
  const Pose neutral = rig.config.rig.geometry.neutral_pose;

  // Targets are validated off the loop (this allocates, as it does on the server thread).
  auto prepare_move = [&](const Pose& from, double duration, std::uint64_t id) {
    Pose target = neutral;
    for (int i = 0; i < 3; ++i) target[i] += small(rng);
    for (int i = 3; i < 6; ++i) target[i] += small(rng) * 0.5;
    auto checked = rig.model.planner->validate_move({target, duration, id}, from);
    EXPECT_TRUE(checked.ok()) << checked.reason;
    return checked.value;
  };

  // Recording all along: the loop pushes a row per cycle (the sent targets included); the ring is
  // drained to the file between the guarded sections, off the loop as the drain thread does.
  const std::string csv = "/tmp/stewart-loop-alloc-" + std::to_string(::getpid()) + ".csv";
  rig.recorder.start(csv);
  std::size_t during = 0;
  auto guarded = [&](auto&& body) {
    {
      const test::AllocationGuard guard;
      body();
      during += guard.allocations();
    }
    rig.recorder.drain();
  };

  guarded([&] { rig.push(LoopCommand::Kind::kEnable, 1); rig.run(200); });
  ASSERT_EQ(rig.controller->telemetry().power, PowerState::kEnabled)
      << to_string(rig.controller->telemetry().fault) << " drive " << rig.controller->telemetry().fault_drive << ": "
      << rig.hal.last_error();

  const auto cases = std::max<std::uint64_t>(1, test::property_args().count / 100);
  for (std::uint64_t k = 0; k < cases; ++k) {
    LoopCommand move;
    move.kind = LoopCommand::Kind::kMove;
    move.ticket = 10 + k;
    move.move = prepare_move(rig.pose(), 0.6, 10 + k);
    guarded([&] { ASSERT_TRUE(rig.commands.try_push(move)); rig.run(150); });
    // A retarget while moving (blend path).
    move.move = prepare_move(rig.pose(), 0.0, 100 + k);
    guarded([&] { ASSERT_TRUE(rig.commands.try_push(move)); rig.run(300); });
  }

  // A stream starts at rest: let the last move finish.
  guarded([&] {
    for (int i = 0; i < 3000 && rig.controller->telemetry().planner_status != planner::Status::kFinished; ++i) {
      rig.run(1);
    }
  });
  ASSERT_EQ(rig.controller->telemetry().planner_status, planner::Status::kFinished);

  // A stream of 40 samples at 100 Hz from the current pose (heave), then silence: the time-out ends it.
  auto make_stream = [&](double t0, double heave) {
    std::vector<LoopCommand> out;
    const Pose start = rig.pose();
    for (int i = 0; i < 40; ++i) {
      Pose p = start;
      p[2] += heave * std::sin(0.05 * i);
      auto checked = rig.model.planner->validate_sample({t0 + 0.01 * i, p});
      EXPECT_TRUE(checked.ok()) << checked.reason;
      LoopCommand c;
      c.kind = LoopCommand::Kind::kStreamSample;
      c.sample = checked.value;
      out.push_back(c);
    }
    return out;
  };
  std::vector<LoopCommand> samples = make_stream(0.0, 0.01);
  guarded([&] {
    for (const auto& c : samples) {
      ASSERT_TRUE(rig.commands.try_push(c));
      rig.run(5);
    }
    rig.run(200);
  });
  EXPECT_EQ(rig.controller->telemetry().stream_timeouts, 1u);
  EXPECT_EQ(rig.controller->telemetry().stream_samples, samples.size());

  // Stop, a fault with quick stop, reset, shutdown.
  guarded([&] {
    rig.push(LoopCommand::Kind::kStop, 2);
    rig.run(50);
    LoopCommand fault;
    fault.kind = LoopCommand::Kind::kInjectFault;
    fault.drive = 3;
    fault.ticket = 3;
    ASSERT_TRUE(rig.commands.try_push(fault));
    rig.run(50);
  });
  EXPECT_EQ(rig.controller->telemetry().fault, FaultReason::kDriveFault);
  guarded([&] {
    rig.push(LoopCommand::Kind::kReset, 4);
    rig.run(100);
  });
  EXPECT_EQ(rig.controller->telemetry().motion, MotionState::kParked);

  // Engage, a stream that goes silent (input lost -> park by itself), engage, park on request.
  auto run_until = [&](MotionState state) {
    for (int i = 0; i < 10000 && rig.controller->telemetry().motion != state; ++i) rig.run(1);
  };
  guarded([&] {
    rig.push(LoopCommand::Kind::kEngage, 5);
    rig.run(10);
    run_until(MotionState::kEngaged);
  });
  ASSERT_EQ(rig.controller->telemetry().motion, MotionState::kEngaged);
  samples = make_stream(100.0, 0.005);
  guarded([&] {
    for (const auto& c : samples) {
      ASSERT_TRUE(rig.commands.try_push(c));
      rig.run(5);
    }
    run_until(MotionState::kParking);
    run_until(MotionState::kParked);
  });
  EXPECT_EQ(rig.controller->telemetry().motion, MotionState::kParked);
  // The first stream above went silent too (its park was cancelled by the stop): two actions.
  EXPECT_EQ(rig.controller->telemetry().input_lost_actions, 2u);
  guarded([&] {
    rig.push(LoopCommand::Kind::kEngage, 6);
    rig.run(10);
    run_until(MotionState::kEngaged);
    rig.push(LoopCommand::Kind::kPark, 7);
    rig.run(10);
    run_until(MotionState::kParked);
    rig.controller->request_shutdown();
    rig.run(100);
  });
  EXPECT_EQ(rig.controller->telemetry().power, PowerState::kDisabled);
  EXPECT_TRUE(rig.controller->telemetry().finished);

  EXPECT_EQ(during, 0u) << "the loop body allocated " << during << " times";
  EXPECT_GT(rig.recorder.stop(), 1000u) << "rows recorded";
  EXPECT_EQ(rig.recorder.dropped(), 0u);
  ::unlink(csv.c_str());
  // The guard itself works: an allocation in a guarded section is seen.
  std::size_t seen = 0;
  {
    const test::AllocationGuard guard;
    auto* p = new int(1);
    asm volatile("" : : "r"(p) : "memory");  // keep the allocation: the point is to see it
    delete p;
    seen = guard.allocations();
  }
  EXPECT_EQ(seen, 1u);
  LoopAck ack;
  std::size_t acks = 0;
  while (rig.acks.try_pop(ack)) ++acks;
  EXPECT_GE(acks, 4u);
}

// The fault-injection seam: a controller given no FaultInjection (the canopen backend: main.cpp passes
// the HAL only when it implements one) acknowledges inject_fault as unsupported, and the drives stay
// enabled with no fault latched.
TEST(ControllerFaultInjection, WithoutSimulatedDrivesInjectFaultIsRefusedAndNothingStops) {
  Rig rig(false);
  rig.push(LoopCommand::Kind::kEnable, 1);
  rig.run(200);
  ASSERT_EQ(rig.controller->telemetry().power, PowerState::kEnabled);
  LoopCommand fault;
  fault.kind = LoopCommand::Kind::kInjectFault;
  fault.drive = 3;
  fault.ticket = 2;
  ASSERT_TRUE(rig.commands.try_push(fault));
  rig.run(50);
  EXPECT_EQ(rig.controller->telemetry().power, PowerState::kEnabled);
  EXPECT_EQ(rig.controller->telemetry().fault, FaultReason::kNone);
  LoopAck ack;
  bool answered = false;
  while (rig.acks.try_pop(ack)) {
    if (ack.ticket != 2) continue;
    answered = true;
    EXPECT_EQ(ack.code, protocol::ErrorCode::kUnsupported) << ack.message;
  }
  EXPECT_TRUE(answered) << "no answer to the inject_fault command";
}

}  // namespace
}  // namespace stewart::daemon

STEWART_PROPERTY_MAIN()
