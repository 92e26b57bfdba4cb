// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "stewart/inputs/ip_network.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <charconv>
#include <cstring>

#include <fmt/format.h>

namespace stewart::inputs {

std::optional<IpNetwork> IpNetwork::parse(std::string_view text, std::string& error) {
  IpNetwork net;
  const auto slash = text.find('/');
  const std::string address(text.substr(0, slash));
  if (inet_pton(AF_INET, address.c_str(), net.bytes.data()) == 1) {
    net.family = AF_INET;
    net.prefix = 32;
  } else if (inet_pton(AF_INET6, address.c_str(), net.bytes.data()) == 1) {
    net.family = AF_INET6;
    net.prefix = 128;
  } else {
    error = fmt::format("'{}' is not an IPv4 or IPv6 address", address);
    return std::nullopt;
  }
  if (slash != std::string_view::npos) {
    const std::string_view bits = text.substr(slash + 1);
    int prefix = -1;
    const auto [end, ec] = std::from_chars(bits.data(), bits.data() + bits.size(), prefix);
    const int max = net.family == AF_INET ? 32 : 128;
    if (ec != std::errc{} || end != bits.data() + bits.size() || prefix < 0 || prefix > max) {
      error = fmt::format("'{}': the prefix length must be 0..{}", text, max);
      return std::nullopt;
    }
    net.prefix = prefix;
  }
  const std::size_t size = net.family == AF_INET ? 4 : 16;
  for (std::size_t bit = static_cast<std::size_t>(net.prefix); bit < size * 8; ++bit) {
    if (net.bytes[bit / 8] & (0x80 >> (bit % 8))) {
      error = fmt::format("'{}': host bits are set after the /{} prefix (did you mean {}?)", text, net.prefix,
                          [&] {
                            IpNetwork n = net;
                            for (std::size_t b = static_cast<std::size_t>(n.prefix); b < size * 8; ++b) {
                              n.bytes[b / 8] = static_cast<std::uint8_t>(n.bytes[b / 8] & ~(0x80 >> (b % 8)));
                            }
                            return n.to_string();
                          }());
      return std::nullopt;
    }
  }
  return net;
}

bool IpNetwork::contains(const sockaddr* address) const noexcept {
  if (address == nullptr) return false;
  const std::uint8_t* source = nullptr;
  int source_family = AF_UNSPEC;
  if (address->sa_family == AF_INET) {
    source = reinterpret_cast<const std::uint8_t*>(&reinterpret_cast<const sockaddr_in*>(address)->sin_addr);
    source_family = AF_INET;
  } else if (address->sa_family == AF_INET6) {
    const auto* a6 = &reinterpret_cast<const sockaddr_in6*>(address)->sin6_addr;
    source = reinterpret_cast<const std::uint8_t*>(a6);
    source_family = AF_INET6;
    if (family == AF_INET && IN6_IS_ADDR_V4MAPPED(a6)) {
      source += 12;
      source_family = AF_INET;
    }
  }
  if (source == nullptr || source_family != family) return false;
  const int whole = prefix / 8;
  if (std::memcmp(source, bytes.data(), static_cast<std::size_t>(whole)) != 0) return false;
  const int rest = prefix % 8;
  if (rest == 0) return true;
  const auto mask = static_cast<std::uint8_t>(0xff << (8 - rest));
  return (source[whole] & mask) == (bytes[static_cast<std::size_t>(whole)] & mask);
}

std::string IpNetwork::to_string() const {
  char text[INET6_ADDRSTRLEN] = {};
  inet_ntop(family, bytes.data(), text, sizeof(text));
  return fmt::format("{}/{}", text, prefix);
}

}  // namespace stewart::inputs
