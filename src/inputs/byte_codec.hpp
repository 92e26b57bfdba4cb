// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#pragma once
// Unsigned integers of 1..4 bytes and float32 in either byte order, from and to byte spans. Internal to
// the decoders: noexcept, no allocation; callers check the lengths.

#include <bit>
#include <cstddef>
#include <cstdint>

namespace stewart::inputs::detail {

inline std::uint32_t read_unsigned(const std::uint8_t* p, std::size_t bytes, bool big_endian) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) {
    const std::size_t k = big_endian ? i : bytes - 1 - i;
    v = (v << 8) | p[k];
  }
  return v;
}

inline void write_unsigned(std::uint8_t* p, std::uint32_t v, std::size_t bytes, bool big_endian) noexcept {
  for (std::size_t i = 0; i < bytes; ++i) {
    const std::size_t k = big_endian ? bytes - 1 - i : i;
    p[k] = static_cast<std::uint8_t>(v & 0xff);
    v >>= 8;
  }
}

inline float read_float32(const std::uint8_t* p, bool big_endian) noexcept {
  return std::bit_cast<float>(read_unsigned(p, 4, big_endian));
}

inline void write_float32(std::uint8_t* p, float v, bool big_endian) noexcept {
  write_unsigned(p, std::bit_cast<std::uint32_t>(v), 4, big_endian);
}

}  // namespace stewart::inputs::detail
