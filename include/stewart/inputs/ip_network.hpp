// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// An IPv4 or IPv6 network ("192.168.1.0/24", "127.0.0.1", "::1", "fd00::/8") and the test whether a
// source address belongs to it: the UDP input's allow-list. IPv4-mapped IPv6 sources (::ffff:a.b.c.d,
// seen on a dual-stack socket) match the IPv4 networks.

#include <sys/socket.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace stewart::inputs {

struct IpNetwork {
  int family = AF_INET;                  ///< AF_INET or AF_INET6
  std::array<std::uint8_t, 16> bytes{};  ///< network address (4 bytes used for IPv4)
  int prefix = 32;                       ///< prefix length in bits

  /// Parses "address" or "address/prefix"; host bits must be zero. nullopt with `error` set otherwise.
  static std::optional<IpNetwork> parse(std::string_view text, std::string& error);
  /// True when the source `address` (sockaddr_in or sockaddr_in6) lies in this network. noexcept, no
  /// allocation.
  bool contains(const sockaddr* address) const noexcept;
  std::string to_string() const;
};

}  // namespace stewart::inputs
