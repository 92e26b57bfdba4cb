// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The in-process virtual bus: broadcast, deadlines, fault injection by count, overflow, bus states.
#include "hal/can/virtual_bus.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "hal/can/can_error.hpp"
#include "support/allocation_counter.hpp"

using namespace std::chrono_literals;
using stewart::can::BusState;
using stewart::can::CanFrame;
using stewart::can::VirtualBus;
using Clock = std::chrono::steady_clock;

namespace {

CanFrame frame(std::uint32_t id, std::uint8_t b0 = 0, std::uint8_t dlc = 1) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.data[0] = b0;
  return f;
}

// Receives without waiting; returns the frames that are there now.
std::vector<CanFrame> drain(VirtualBus::Endpoint& ep) {
  std::vector<CanFrame> out;
  CanFrame f;
  while (!ep.receive(f, Clock::now())) out.push_back(f);
  return out;
}

}  // namespace

TEST(VirtualBus, EveryFrameReachesAllOtherEndpointsButNotTheSender) {
  VirtualBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  auto& c = bus.add_endpoint("drive-3");
  EXPECT_STREQ(a.name(), "virtual:0");
  EXPECT_STREQ(c.name(), "drive-3");

  ASSERT_FALSE(a.send(frame(0x181, 1)));
  ASSERT_FALSE(b.send(frame(0x182, 2)));
  const auto at_a = drain(a), at_b = drain(b), at_c = drain(c);
  ASSERT_EQ(at_a.size(), 1u);
  EXPECT_EQ(at_a[0], frame(0x182, 2));
  ASSERT_EQ(at_b.size(), 1u);
  EXPECT_EQ(at_b[0], frame(0x181, 1));
  ASSERT_EQ(at_c.size(), 2u);
  EXPECT_EQ(at_c[0], frame(0x181, 1));
  EXPECT_EQ(at_c[1], frame(0x182, 2));
  EXPECT_EQ(bus.frames_on_bus(), 2u);
  EXPECT_EQ(a.counters().tx_frames, 1u);
  EXPECT_EQ(c.counters().rx_frames, 2u);
}

TEST(VirtualBus, RejectsInvalidFrames) {
  VirtualBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  EXPECT_EQ(a.send(frame(0x800)), std::errc::invalid_argument);  // 12-bit id in a standard frame
  CanFrame long_frame = frame(0x100);
  long_frame.dlc = 9;
  EXPECT_EQ(a.send(long_frame), std::errc::invalid_argument);
  CanFrame ext = frame(0x1FFFFFFF);
  ext.extended = true;
  EXPECT_FALSE(a.send(ext));
  EXPECT_EQ(drain(b).size(), 1u);
  EXPECT_EQ(a.counters().tx_errors, 2u);
}

TEST(VirtualBus, ReceiveTimesOutAtTheDeadlineAndNotBefore) {
  VirtualBus bus;
  auto& a = bus.add_endpoint();
  bus.add_endpoint();
  CanFrame f;
  EXPECT_EQ(a.receive(f, Clock::now() - 1s), std::errc::timed_out);  // past deadline: pure poll
  const auto deadline = Clock::now() + 20ms;
  EXPECT_EQ(a.receive(f, deadline), std::errc::timed_out);
  EXPECT_GE(Clock::now(), deadline);
}

TEST(VirtualBus, ReceiveWakesUpWhenAnotherThreadSends) {
  VirtualBus bus;
  auto& rx = bus.add_endpoint();
  auto& tx = bus.add_endpoint();
  std::thread sender([&] {
    std::this_thread::sleep_for(10ms);
    for (std::uint8_t i = 0; i < 50; ++i) ASSERT_FALSE(tx.send(frame(0x200, i)));
  });
  for (std::uint8_t i = 0; i < 50; ++i) {
    CanFrame f;
    ASSERT_FALSE(rx.receive(f, Clock::now() + 10s)) << "frame " << int{i};
    EXPECT_EQ(f.data[0], i);
  }
  sender.join();
}

TEST(VirtualBus, ConcurrentSendersKeepPerSenderOrderAndLoseNothing) {
  constexpr int kSenders = 4, kFrames = 5000;
  VirtualBus bus;
  stewart::can::VirtualEndpointOptions big;
  big.rx_capacity = 1024;
  auto& rx = bus.add_endpoint("rx", big);
  std::vector<VirtualBus::Endpoint*> senders;
  for (int s = 0; s < kSenders; ++s) senders.push_back(&bus.add_endpoint());
  std::vector<std::thread> threads;
  for (int s = 0; s < kSenders; ++s) {
    threads.emplace_back([&, s] {
      for (int i = 0; i < kFrames; ++i) {
        CanFrame f = frame(0x100U + static_cast<std::uint32_t>(s), 0, 4);
        f.data[0] = static_cast<std::uint8_t>(i & 0xFF);
        f.data[1] = static_cast<std::uint8_t>(i >> 8);
        // Back off while the receiver's ring is full, so that nothing overflows.
        while (rx.pending() > 900) std::this_thread::yield();
        ASSERT_FALSE(senders[static_cast<std::size_t>(s)]->send(f));
      }
    });
  }
  std::vector<int> next(kSenders, 0);
  for (int n = 0; n < kSenders * kFrames; ++n) {
    CanFrame f;
    ASSERT_FALSE(rx.receive(f, Clock::now() + 10s)) << "after " << n << " frames";
    const auto s = static_cast<std::size_t>(f.id - 0x100U);
    ASSERT_LT(s, static_cast<std::size_t>(kSenders));
    EXPECT_EQ(f.data[0] | (f.data[1] << 8), next[s]) << "sender " << s;
    ++next[s];
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(rx.overflows(), 0u);
}

TEST(VirtualBus, FullRingDropsNewFramesAndCountsOverflows) {
  VirtualBus bus;
  stewart::can::VirtualEndpointOptions small;
  small.rx_capacity = 8;
  auto& rx = bus.add_endpoint("rx", small);
  auto& tx = bus.add_endpoint();
  for (std::uint8_t i = 0; i < 20; ++i) ASSERT_FALSE(tx.send(frame(0x300, i)));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 8u);
  for (std::uint8_t i = 0; i < 8; ++i) EXPECT_EQ(got[i].data[0], i);  // the oldest are kept
  EXPECT_EQ(rx.overflows(), 12u);
  EXPECT_EQ(rx.counters().rx_errors, 12u);
  ASSERT_FALSE(tx.send(frame(0x300, 99)));  // room again
  ASSERT_EQ(drain(rx).size(), 1u);
}

TEST(VirtualBus, DropsTheNthFrameCountedFromTheCall) {
  VirtualBus bus;
  auto& rx = bus.add_endpoint();
  auto& tx = bus.add_endpoint();
  ASSERT_FALSE(tx.send(frame(0x1, 100)));  // before the call: does not count
  tx.tx_faults().drop_nth(3, 2);           // drop the 3rd and 4th frame sent from now
  for (std::uint8_t i = 1; i <= 6; ++i) ASSERT_FALSE(tx.send(frame(0x1, i)));
  std::vector<int> seen;
  for (const auto& f : drain(rx)) seen.push_back(f.data[0]);
  EXPECT_EQ(seen, (std::vector<int>{100, 1, 2, 5, 6}));
  EXPECT_EQ(tx.tx_faults().dropped(), 2u);
  EXPECT_EQ(tx.counters().tx_errors, 2u);
}

TEST(VirtualBus, BusWideDropCountsFramesOfAllSenders) {
  VirtualBus bus;
  auto& rx = bus.add_endpoint();
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  bus.faults().drop_nth(2);
  ASSERT_FALSE(a.send(frame(0xA)));
  ASSERT_FALSE(b.send(frame(0xB)));  // the 2nd frame on the bus
  ASSERT_FALSE(a.send(frame(0xA)));
  const auto got = drain(rx);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0xAu);
  EXPECT_EQ(got[1].id, 0xAu);
  EXPECT_TRUE(drain(a).empty());  // b's frame reached nobody
}

TEST(VirtualBus, DropsFramesMatchingIdAndMaskForACount) {
  VirtualBus bus;
  auto& rx = bus.add_endpoint();
  auto& tx = bus.add_endpoint();
  tx.tx_faults().drop_matching(0x580, 0x780, 3);  // SDO responses of every node, three of them
  const std::uint32_t ids[] = {0x581, 0x181, 0x585, 0x5FF, 0x582, 0x581};
  for (auto id : ids) ASSERT_FALSE(tx.send(frame(id)));
  std::vector<std::uint32_t> seen;
  for (const auto& f : drain(rx)) seen.push_back(f.id);
  EXPECT_EQ(seen, (std::vector<std::uint32_t>{0x181, 0x582, 0x581}));
  EXPECT_EQ(tx.tx_faults().dropped(), 3u);
}

TEST(VirtualBus, RuleTableIsBoundedAndClearable) {
  VirtualBus bus;
  auto& tx = bus.add_endpoint();
  for (std::size_t i = 0; i < stewart::can::FaultInjector::kMaxRules; ++i) tx.tx_faults().drop_matching(0x700, 0x7FF);
  EXPECT_THROW(tx.tx_faults().drop_matching(0x700, 0x7FF), std::length_error);
  EXPECT_THROW(tx.tx_faults().delay_matching(0x700, 0x7FF, 0us), std::invalid_argument);
  tx.tx_faults().clear();
  EXPECT_NO_THROW(tx.tx_faults().drop_matching(0x700, 0x7FF));
}

TEST(VirtualBus, DelayedFrameArrivesNoSoonerThanItsDelayAndOthersOvertakeIt) {
  VirtualBus bus;
  auto& rx = bus.add_endpoint();
  auto& tx = bus.add_endpoint();
  tx.tx_faults().delay_matching(0x581, 0x7FF, 30ms);
  const auto sent = Clock::now();
  ASSERT_FALSE(tx.send(frame(0x581)));
  ASSERT_FALSE(tx.send(frame(0x181)));
  CanFrame f;
  ASSERT_FALSE(rx.receive(f, Clock::now() + 10s));
  EXPECT_EQ(f.id, 0x181u);  // the undelayed frame is not held up behind the delayed one
  ASSERT_FALSE(rx.receive(f, Clock::now() + 10s));
  EXPECT_EQ(f.id, 0x581u);
  EXPECT_GE(Clock::now() - sent, 30ms);
  EXPECT_EQ(tx.tx_faults().delayed(), 1u);
}

TEST(VirtualBus, BusOffStopsTrafficUntilRecovered) {
  VirtualBus bus;
  auto& rx = bus.add_endpoint();
  auto& tx = bus.add_endpoint();
  tx.inject_state(BusState::kBusOff);
  EXPECT_EQ(tx.state(), BusState::kBusOff);
  EXPECT_EQ(tx.counters().tec, 256);
  EXPECT_EQ(tx.send(frame(0x181)), std::errc::network_down);
  ASSERT_FALSE(rx.send(frame(0x201)));  // a bus-off node hears nothing either
  CanFrame f;
  EXPECT_EQ(tx.receive(f, Clock::now() + 1s), std::errc::network_down);
  EXPECT_TRUE(drain(rx).empty());
  tx.recover();
  EXPECT_EQ(tx.state(), BusState::kErrorActive);
  EXPECT_EQ(tx.counters().tec, 0);
  ASSERT_FALSE(tx.send(frame(0x181)));
  EXPECT_EQ(drain(rx).size(), 1u);
}

TEST(VirtualBus, BusOffWithTimedRecoveryComesBackByItself) {
  VirtualBus bus;
  auto& tx = bus.add_endpoint();
  bus.add_endpoint();
  const auto start = Clock::now();
  tx.inject_state(BusState::kBusOff, 20ms);
  while (tx.state() == BusState::kBusOff) std::this_thread::sleep_for(1ms);
  EXPECT_GE(Clock::now() - start, 20ms);
  EXPECT_EQ(tx.state(), BusState::kErrorActive);
  EXPECT_FALSE(tx.send(frame(0x181)));
}

TEST(VirtualBus, ErrorPassiveStillCarriesTrafficAndAnnouncesItselfByErrorFrames) {
  VirtualBus bus;
  stewart::can::VirtualEndpointOptions with_errors;
  with_errors.receive_error_frames = true;
  auto& node = bus.add_endpoint("node", with_errors);
  auto& other = bus.add_endpoint();
  node.inject_state(BusState::kErrorPassive);
  EXPECT_EQ(node.state(), BusState::kErrorPassive);
  EXPECT_EQ(node.counters().tec, 128);
  ASSERT_FALSE(node.send(frame(0x181)));
  EXPECT_EQ(drain(other).size(), 1u);  // error frames stay local to the controller
  node.inject_state(BusState::kBusOff);
  node.recover();
  const auto got = drain(node);
  ASSERT_EQ(got.size(), 3u);
  const BusState expected[] = {BusState::kErrorPassive, BusState::kBusOff, BusState::kErrorActive};
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(got[i].error);
    const auto info = stewart::can::decode_error_frame(got[i]);
    EXPECT_TRUE(info.state_changed);
    EXPECT_EQ(info.state, expected[i]) << stewart::can::to_string(info.state);
  }
}

TEST(VirtualBus, SendAndReceiveDoNotAllocate) {
  VirtualBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  a.tx_faults().drop_matching(0x7FF, 0x7FF);
  a.tx_faults().delay_matching(0x600, 0x7FF, 1us);
  CanFrame f;
  stewart::test::AllocationGuard guard;
  for (std::uint8_t i = 0; i < 100; ++i) {
    (void)a.send(frame(0x181, i));
    (void)a.send(frame(0x7FF, i));
    (void)a.send(frame(0x600, i));
    while (!b.receive(f, Clock::now() + 5ms)) {
    }
    (void)b.receive(f, Clock::now() - 1s);
    (void)a.state();
    (void)a.counters();
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(b.counters().rx_frames, 200u);
}
