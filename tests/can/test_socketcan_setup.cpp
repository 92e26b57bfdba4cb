// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// SocketCanBus set-up errors that can be checked on any kernel: the message must say what is missing
// and how to get it, not just print errno. On a kernel without CAN (these build machines) that is the
// "no CAN support" message; on one with CAN, the missing / non-CAN interface messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <linux/can.h>

#include "hal/can/socketcan_bus.hpp"

using stewart::can::SocketCanBus;
using stewart::can::SocketCanError;
using testing::HasSubstr;

namespace {

bool kernel_has_can() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

std::string error_of(const std::string& iface) {
  try {
    SocketCanBus bus(iface);
  } catch (const SocketCanError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(SocketCanSetup, KernelWithoutCanIsNamedWithTheWayOut) {
  if (kernel_has_can()) GTEST_SKIP() << "this kernel has CAN; the message for a kernel without it cannot be seen here";
  const std::string msg = error_of("vcan0");
  EXPECT_THAT(msg, HasSubstr("cannot open a raw CAN socket for 'vcan0'"));
  EXPECT_THAT(msg, HasSubstr("Address family not supported"));
  EXPECT_THAT(msg, HasSubstr("The running kernel has no CAN support"));
  EXPECT_THAT(msg, HasSubstr("CONFIG_CAN"));
  EXPECT_THAT(msg, HasSubstr("modprobe can-raw vcan"));
  EXPECT_THAT(msg, HasSubstr("tools/vcan-vm/run-vcan-tests.sh"));
  EXPECT_EQ(SocketCanBus::probe("vcan0"), msg);
}

TEST(SocketCanSetup, MissingInterfaceIsNamedWithHowToCreateIt) {
  if (!kernel_has_can()) GTEST_SKIP() << "kernel has no CAN (AF_CAN): interface look-up is never reached";
  EXPECT_EQ(error_of("nosuch0"),
            "SocketCAN: interface 'nosuch0' does not exist (see `ip link show`); create or bring it up with: "
            "sudo ip link set nosuch0 up type can bitrate 1000000");
  EXPECT_THAT(error_of("vcan7"), HasSubstr("sudo ip link add dev vcan7 type vcan && sudo ip link set up vcan7"));
}

TEST(SocketCanSetup, NonCanInterfaceIsRejected) {
  if (!kernel_has_can()) GTEST_SKIP() << "kernel has no CAN (AF_CAN): interface look-up is never reached";
  EXPECT_THAT(error_of("lo"), HasSubstr("SocketCAN: interface 'lo' is not a CAN interface"));
}

TEST(SocketCanSetup, BadInterfaceNamesAreRejectedBeforeAnySyscall) {
  EXPECT_EQ(error_of(""), "SocketCAN: interface name '' must be 1..15 characters");
  EXPECT_EQ(error_of("a-very-long-interface-name"),
            "SocketCAN: interface name 'a-very-long-interface-name' must be 1..15 characters");
}
