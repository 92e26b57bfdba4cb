// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The allow-list's networks: parsing with reasons, membership of IPv4, IPv6 and IPv4-mapped sources.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>

#include "stewart/inputs/ip_network.hpp"

namespace stewart::inputs {
namespace {

sockaddr_storage v4(const char* address) {
  sockaddr_storage s{};
  auto* a = reinterpret_cast<sockaddr_in*>(&s);
  a->sin_family = AF_INET;
  inet_pton(AF_INET, address, &a->sin_addr);
  return s;
}
sockaddr_storage v6(const char* address) {
  sockaddr_storage s{};
  auto* a = reinterpret_cast<sockaddr_in6*>(&s);
  a->sin6_family = AF_INET6;
  inet_pton(AF_INET6, address, &a->sin6_addr);
  return s;
}
bool contains(const char* network, const sockaddr_storage& source) {
  std::string error;
  const auto n = IpNetwork::parse(network, error);
  EXPECT_TRUE(n.has_value()) << network << ": " << error;
  return n && n->contains(reinterpret_cast<const sockaddr*>(&source));
}

TEST(IpNetwork, Membership) {
  EXPECT_TRUE(contains("127.0.0.1", v4("127.0.0.1")));
  EXPECT_FALSE(contains("127.0.0.1", v4("127.0.0.2")));
  EXPECT_TRUE(contains("192.168.1.0/24", v4("192.168.1.77")));
  EXPECT_FALSE(contains("192.168.1.0/24", v4("192.168.2.77")));
  EXPECT_TRUE(contains("10.0.0.0/9", v4("10.127.255.255")));
  EXPECT_FALSE(contains("10.0.0.0/9", v4("10.128.0.0")));
  EXPECT_TRUE(contains("0.0.0.0/0", v4("8.8.8.8")));
  EXPECT_TRUE(contains("::1", v6("::1")));
  EXPECT_FALSE(contains("::1", v4("127.0.0.1")));
  EXPECT_TRUE(contains("fd00::/8", v6("fd12:3456::1")));
  EXPECT_FALSE(contains("fd00::/8", v6("fe80::1")));
  EXPECT_TRUE(contains("192.168.1.0/24", v6("::ffff:192.168.1.5")));  // dual-stack socket
  EXPECT_FALSE(contains("192.168.1.0/24", v6("::ffff:192.168.3.5")));
  sockaddr_storage unix_address{};
  unix_address.ss_family = AF_UNIX;
  EXPECT_FALSE(contains("0.0.0.0/0", unix_address));
}

TEST(IpNetwork, ParseErrorsSayWhatIsWrong) {
  std::string error;
  EXPECT_FALSE(IpNetwork::parse("localhost", error));
  EXPECT_EQ(error, "'localhost' is not an IPv4 or IPv6 address");
  EXPECT_FALSE(IpNetwork::parse("10.0.0.0/33", error));
  EXPECT_EQ(error, "'10.0.0.0/33': the prefix length must be 0..32");
  EXPECT_FALSE(IpNetwork::parse("10.0.0.0/x", error));
  EXPECT_FALSE(IpNetwork::parse("192.168.1.5/24", error));
  EXPECT_EQ(error, "'192.168.1.5/24': host bits are set after the /24 prefix (did you mean 192.168.1.0/24?)");
  const auto n = IpNetwork::parse("fd00::/8", error);
  ASSERT_TRUE(n);
  EXPECT_EQ(n->to_string(), "fd00::/8");
}

}  // namespace
}  // namespace stewart::inputs
