// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// SocketCanBus on a real kernel CAN stack (vcan0; vcan1 present but down for the "down" test). Runs
// where vcan0 exists (tools/vcan-vm/run-vcan-tests.sh creates it, in a VM when the host cannot) and
// skips with the reason elsewhere. ctest label "vcan".
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "hal/can/can_error.hpp"
#include "hal/can/candump_log.hpp"
#include "hal/can/socketcan_bus.hpp"
#include "support/allocation_counter.hpp"

using namespace std::chrono_literals;
using stewart::can::BusState;
using stewart::can::CanFilter;
using stewart::can::CanFrame;
using stewart::can::SocketCanBus;
using stewart::can::SocketCanOptions;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kIf = "vcan0";

// Skips with the reason where vcan0 is missing, except under the vcan harness (it sets
// STEWART_REQUIRE_VCAN=1): there a missing vcan0 is a failure, never a silent skip.
#define REQUIRE_VCAN0()                                                                 \
  do {                                                                                  \
    const std::string why = SocketCanBus::probe(kIf);                                   \
    if (!why.empty()) {                                                                 \
      const char* required = std::getenv("STEWART_REQUIRE_VCAN");                       \
      if (required != nullptr && std::string(required) == "1") FAIL() << "vcan0: " << why; \
      GTEST_SKIP() << "vcan0 is not usable here: " << why;                              \
    }                                                                                   \
  } while (0)

CanFrame make(std::uint32_t id, std::uint8_t dlc, bool ext = false, bool rtr = false) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.extended = ext;
  f.rtr = rtr;
  if (!rtr) {
    for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(0xA0 + i);
  }
  return f;
}

// Reads every frame that arrives within `quiet` of the previous one.
std::vector<CanFrame> drain(SocketCanBus& bus, std::chrono::milliseconds quiet = 50ms) {
  std::vector<CanFrame> out;
  CanFrame f;
  while (!bus.receive(f, Clock::now() + quiet)) out.push_back(f);
  return out;
}

// Receivers without a filter on vcan0 (raw sockets: ours and candump's), from /proc/net/can/rcvlist_all.
int unfiltered_receivers() {
  std::ifstream in("/proc/net/can/rcvlist_all");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string dev;
    if (words >> dev && dev == kIf) ++n;
  }
  return n;
}

std::vector<CanFrame> random_frames(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<CanFrame> out;
  for (std::size_t i = 0; i < n; ++i) {
    const bool ext = rng() % 3 == 0;
    const bool rtr = rng() % 8 == 0;
    CanFrame f = make(static_cast<std::uint32_t>(rng() & (ext ? 0x1FFFFFFFU : 0x7FFU)),
                      static_cast<std::uint8_t>(rng() % 9), ext, rtr);
    if (!rtr) {
      for (std::uint8_t b = 0; b < f.dlc; ++b) f.data[b] = static_cast<std::uint8_t>(rng());
    }
    out.push_back(f);
  }
  return out;
}

bool have_tool(const char* name) { return std::system((std::string("command -v ") + name + " >/dev/null").c_str()) == 0; }

}  // namespace

TEST(SocketCanVcan, SendsAndReceivesEveryKindOfClassicFrame) {
  REQUIRE_VCAN0();
  SocketCanBus a(kIf), b(kIf);
  EXPECT_STREQ(a.name(), "vcan0");
  EXPECT_EQ(a.state(), BusState::kErrorActive);
  const CanFrame frames[] = {make(0x000, 2),      make(0x080, 0),        make(0x181, 6),
                             make(0x7FF, 8),      make(0x1ABCDEF0, 8, true), make(0x5, 1, true),
                             make(0x123, 4, false, true), make(0x1FFFFFFF, 0, true, true)};
  for (const auto& f : frames) ASSERT_FALSE(a.send(f));
  const auto got = drain(b);
  ASSERT_EQ(got.size(), std::size(frames));
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], frames[i]) << "frame " << i;
  EXPECT_TRUE(drain(a, 10ms).empty()) << "own frames are not received by default";
  EXPECT_EQ(a.counters().tx_frames, std::size(frames));
  EXPECT_EQ(b.counters().rx_frames, std::size(frames));
}

TEST(SocketCanVcan, OwnFramesOnRequest) {
  REQUIRE_VCAN0();
  SocketCanOptions own;
  own.receive_own_frames = true;
  SocketCanBus a(kIf, own);
  ASSERT_FALSE(a.send(make(0x321, 3)));
  const auto got = drain(a);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0], make(0x321, 3));
}

TEST(SocketCanVcan, ReceiveHonoursTheDeadline) {
  REQUIRE_VCAN0();
  SocketCanBus a(kIf);
  CanFrame f;
  EXPECT_EQ(a.receive(f, Clock::now() - 1s), std::errc::timed_out);
  const auto deadline = Clock::now() + 30ms;
  EXPECT_EQ(a.receive(f, deadline), std::errc::timed_out);
  EXPECT_GE(Clock::now(), deadline);

  SocketCanBus b(kIf);  // a frame sent from another thread ends the wait early
  std::thread sender([&] {
    std::this_thread::sleep_for(20ms);
    (void)b.send(make(0x111, 1));
  });
  EXPECT_FALSE(a.receive(f, Clock::now() + 30s));
  EXPECT_EQ(f, make(0x111, 1));
  sender.join();
}

TEST(SocketCanVcan, FiltersSelectByIdMaskFormatAndInversion) {
  REQUIRE_VCAN0();
  SocketCanBus tx(kIf);
  SocketCanOptions tpdo_only;
  tpdo_only.filters = {CanFilter{0x180, 0x780, false, false}};  // TPDO1 of every node
  SocketCanBus rx1(kIf, tpdo_only);
  SocketCanOptions not_sync;
  not_sync.filters = {CanFilter{0x080, 0x7FF, false, true}};  // everything except SYNC
  SocketCanBus rx2(kIf, not_sync);
  SocketCanOptions ext_only;
  ext_only.filters = {CanFilter{0x181, 0x1FFFFFFF, true, false}};  // extended 0x181 only
  SocketCanBus rx3(kIf, ext_only);

  const CanFrame sent[] = {make(0x181, 6), make(0x080, 0), make(0x201, 6), make(0x185, 6), make(0x181, 2, true)};
  for (const auto& f : sent) ASSERT_FALSE(tx.send(f));
  const auto got1 = drain(rx1), got2 = drain(rx2), got3 = drain(rx3);
  ASSERT_EQ(got1.size(), 2u);
  EXPECT_EQ(got1[0], sent[0]);
  EXPECT_EQ(got1[1], sent[3]);
  ASSERT_EQ(got2.size(), 4u);
  for (const auto& f : got2) EXPECT_NE(f.id, 0x080u);
  ASSERT_EQ(got3.size(), 1u);
  EXPECT_EQ(got3[0], sent[4]);

  rx1.set_filters({});  // back to everything
  ASSERT_FALSE(tx.send(make(0x201, 1)));
  EXPECT_EQ(drain(rx1).size(), 1u);
  EXPECT_THROW(rx1.set_filters(std::vector<CanFilter>{CanFilter{0x800, 0x7FF, false, false}}),
               stewart::can::SocketCanError);
}

TEST(SocketCanVcan, ErrorFramesDriveBusStateAndCounters) {
  REQUIRE_VCAN0();
  SocketCanBus injector(kIf);
  SocketCanBus node(kIf);  // error frames update state but are not handed out
  SocketCanOptions see_errors;
  see_errors.receive_error_frames = true;
  SocketCanBus watcher(kIf, see_errors);

  const CanFrame passive = stewart::can::make_state_error_frame(BusState::kErrorPassive, 130, 7);
  const auto ec = injector.send(passive);
  if (ec) GTEST_SKIP() << "this kernel refuses to send error frames on vcan: " << ec.message();
  ASSERT_FALSE(injector.send(make(0x181, 1)));
  ASSERT_FALSE(injector.send(stewart::can::make_state_error_frame(BusState::kBusOff, 256, 0)));

  const auto at_node = drain(node);
  ASSERT_EQ(at_node.size(), 1u);  // only the data frame
  EXPECT_EQ(at_node[0].id, 0x181u);
  EXPECT_EQ(node.state(), BusState::kBusOff);
  EXPECT_EQ(node.counters().rx_errors, 2u);

  const auto at_watcher = drain(watcher);
  ASSERT_EQ(at_watcher.size(), 3u);
  ASSERT_TRUE(at_watcher[0].error);
  EXPECT_EQ(stewart::can::decode_error_frame(at_watcher[0]).state, BusState::kErrorPassive);
  EXPECT_FALSE(at_watcher[1].error);
  ASSERT_TRUE(at_watcher[2].error);
  EXPECT_EQ(watcher.state(), BusState::kBusOff);
  EXPECT_EQ(watcher.counters().tec, 255u);  // the bus-off frame's counter byte (clamped to 8 bits)
  EXPECT_EQ(watcher.counters().rec, 0u);

  ASSERT_FALSE(injector.send(stewart::can::make_state_error_frame(BusState::kErrorActive, 0, 0)));
  (void)drain(node);
  EXPECT_EQ(node.state(), BusState::kErrorActive);
}

TEST(SocketCanVcan, FloodingReportsNoBufferSpaceAndNothingElse) {
  REQUIRE_VCAN0();
  SocketCanOptions small;
  small.send_buffer_bytes = 1024;
  SocketCanBus tx(kIf, small);
  constexpr int kAttempts = 20000;
  int ok = 0, full = 0;
  for (int i = 0; i < kAttempts; ++i) {
    const auto ec = tx.send(make(0x100, 8));
    if (!ec) {
      ++ok;
    } else {
      ASSERT_EQ(ec, std::errc::no_buffer_space) << ec.message();
      ++full;
    }
  }
  EXPECT_EQ(tx.counters().tx_frames, static_cast<std::uint64_t>(ok));
  EXPECT_EQ(tx.counters().tx_errors, static_cast<std::uint64_t>(full));
}

TEST(SocketCanVcan, MissingInterfaceIsAClearError) {
  REQUIRE_VCAN0();
  try {
    SocketCanBus bus("nosuch0");
    FAIL() << "no error";
  } catch (const stewart::can::SocketCanError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("interface 'nosuch0' does not exist"));
  }
}

TEST(SocketCanVcan, InterfaceDownIsAClearErrorAtOpenAndNetworkDownLater) {
  REQUIRE_VCAN0();
  const std::string why = SocketCanBus::probe("vcan1");
  if (why.find("does not exist") != std::string::npos) GTEST_SKIP() << "vcan1 (kept down by the harness) is missing";
  if (why.empty()) GTEST_SKIP() << "vcan1 is up; the harness keeps it down for this test";
  EXPECT_EQ(why, "SocketCAN: interface 'vcan1' is down; bring it up with: sudo ip link set up vcan1");
  EXPECT_THROW(SocketCanBus bus("vcan1"), stewart::can::SocketCanError);

  if (::geteuid() != 0 || std::system("/sbin/ip link set up vcan1") != 0) {
    GTEST_SKIP() << "cannot bring vcan1 up and down here (needs root and /sbin/ip)";
  }
  {
    SocketCanBus bus("vcan1");
    ASSERT_FALSE(bus.send(make(0x181, 1)));
    ASSERT_EQ(std::system("/sbin/ip link set down vcan1"), 0);
    EXPECT_EQ(bus.send(make(0x181, 1)), std::errc::network_down);
    CanFrame f;
    EXPECT_EQ(bus.receive(f, Clock::now() + 20ms), std::errc::network_down);
  }
}

TEST(SocketCanVcan, SendAndReceiveDoNotAllocate) {
  REQUIRE_VCAN0();
  SocketCanBus a(kIf), b(kIf);
  CanFrame f;
  stewart::test::AllocationGuard guard;
  int received = 0;
  for (int i = 0; i < 200; ++i) {
    (void)a.send(make(0x181, 6));
    if (!b.receive(f, Clock::now() + 1s)) ++received;
    (void)b.state();
    (void)b.counters();
  }
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_EQ(received, 200);
}

TEST(SocketCanVcan, CandumpCaptureOfOurFramesReadsBackIdentically) {
  REQUIRE_VCAN0();
  if (!have_tool("candump")) GTEST_SKIP() << "candump (can-utils) not installed";
  const auto frames = random_frames(40, 11);
  const auto path = std::filesystem::temp_directory_path() / "stewart-candump-capture.log";
  SocketCanBus tx(kIf);
  const int before = unfiltered_receivers();
  const std::string cmd = "candump -L -n " + std::to_string(frames.size()) + " vcan0 > " + path.string() + " &";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const auto give_up = Clock::now() + 20s;  // candump has opened its socket when the receiver list grows
  while (unfiltered_receivers() <= before && Clock::now() < give_up) std::this_thread::sleep_for(10ms);
  ASSERT_GT(unfiltered_receivers(), before) << "candump did not start";
  for (const auto& f : frames) ASSERT_FALSE(tx.send(f));
  while (unfiltered_receivers() > before && Clock::now() < give_up) std::this_thread::sleep_for(10ms);  // exits after -n
  const auto records = stewart::can::read_candump_log(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(records.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(records[i].frame, frames[i]) << "frame " << i;
    EXPECT_EQ(records[i].interface, "vcan0");
  }
}

TEST(SocketCanVcan, CanplayerReplaysOurLogOntoTheBus) {
  REQUIRE_VCAN0();
  if (!have_tool("canplayer")) GTEST_SKIP() << "canplayer (can-utils) not installed";
  const auto frames = random_frames(40, 12);
  const auto path = std::filesystem::temp_directory_path() / "stewart-replay.log";
  {
    std::ofstream out(path);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      out << stewart::can::format_candump_line({1702461234, static_cast<std::uint32_t>(i * 1000), "can7", frames[i]}) << '\n';
    }
  }
  SocketCanBus rx(kIf);
  // Recorded on "can7", replayed onto vcan0 (interface assignment), 1 ms apart as logged.
  ASSERT_EQ(std::system(("canplayer -I " + path.string() + " vcan0=can7").c_str()), 0);
  const auto got = drain(rx, 200ms);
  std::filesystem::remove(path);
  ASSERT_EQ(got.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(got[i], frames[i]) << "frame " << i;
}
