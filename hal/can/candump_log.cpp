// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
#include "hal/can/candump_log.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>

namespace stewart::can {
namespace {

constexpr std::uint32_t kErrFlag = 0x20000000U;  // CAN_ERR_FLAG as candump prints it
constexpr char kHex[] = "0123456789ABCDEF";

char* put_hex(char* p, std::uint32_t value, int digits) noexcept {
  for (int i = digits - 1; i >= 0; --i) {
    p[i] = kHex[value & 0xFU];
    value >>= 4;
  }
  return p + digits;
}

char* put_decimal(char* p, std::uint64_t value, int min_digits) noexcept {
  char tmp[24];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  while (n < min_digits) tmp[n++] = '0';
  while (n > 0) *p++ = tmp[--n];
  return p;
}

int hex_digit(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

[[noreturn]] void fail(std::string_view source, std::size_t line, const std::string& what, std::string_view text) {
  std::ostringstream os;
  os << source << ':' << line << ": " << what << " in '" << text << "'";
  throw CandumpError(os.str());
}

}  // namespace

std::size_t format_candump_line(std::int64_t seconds, std::uint32_t microseconds, std::string_view interface,
                                const CanFrame& frame, char* out) noexcept {
  char* p = out;
  *p++ = '(';
  p = put_decimal(p, seconds < 0 ? 0U : static_cast<std::uint64_t>(seconds), 10);
  *p++ = '.';
  p = put_decimal(p, std::min<std::uint32_t>(microseconds, 999999), 6);
  *p++ = ')';
  *p++ = ' ';
  const std::size_t name_len = std::min<std::size_t>(interface.size(), 16);
  std::memcpy(p, interface.data(), name_len);
  p += name_len;
  *p++ = ' ';
  if (frame.error) {
    p = put_hex(p, (frame.id & 0x1FFFFFFFU) | kErrFlag, 8);
  } else if (frame.extended) {
    p = put_hex(p, frame.id & 0x1FFFFFFFU, 8);
  } else {
    p = put_hex(p, frame.id & 0x7FFU, 3);
  }
  *p++ = '#';
  const std::uint8_t dlc = std::min<std::uint8_t>(frame.dlc, 8);
  if (frame.rtr && !frame.error) {
    *p++ = 'R';
    if (dlc != 0) *p++ = kHex[dlc];
  } else {
    for (std::uint8_t i = 0; i < dlc; ++i) p = put_hex(p, frame.data[i], 2);
  }
  *p++ = '\n';
  *p = '\0';
  return static_cast<std::size_t>(p - out);
}

std::string format_candump_line(const CandumpRecord& record) {
  char buf[kCandumpLineMax + 1];
  const std::size_t n = format_candump_line(record.seconds, record.microseconds, record.interface, record.frame, buf);
  return std::string(buf, n - 1);
}

CandumpRecord parse_candump_line(std::string_view line, std::string_view source, std::size_t line_number) {
  const std::string_view text = line;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  CandumpRecord r;

  // (seconds.micros)
  if (line.empty() || line.front() != '(') fail(source, line_number, "expected '(' starting the timestamp", text);
  const std::size_t close = line.find(')');
  if (close == std::string_view::npos) fail(source, line_number, "timestamp has no closing ')'", text);
  const std::string_view stamp = line.substr(1, close - 1);
  const std::size_t dot = stamp.find('.');
  if (dot == std::string_view::npos || dot == 0 || stamp.size() - dot - 1 != 6) {
    fail(source, line_number, "timestamp must be (seconds.microseconds) with 6 digits after the point", text);
  }
  const auto sec_end = stamp.data() + dot;
  auto [p1, e1] = std::from_chars(stamp.data(), sec_end, r.seconds);
  if (e1 != std::errc{} || p1 != sec_end || r.seconds < 0) fail(source, line_number, "bad seconds in timestamp", text);
  const auto us_end = stamp.data() + stamp.size();
  auto [p2, e2] = std::from_chars(sec_end + 1, us_end, r.microseconds);
  if (e2 != std::errc{} || p2 != us_end) fail(source, line_number, "bad microseconds in timestamp", text);

  // interface
  std::string_view rest = line.substr(close + 1);
  if (rest.empty() || rest.front() != ' ') fail(source, line_number, "expected a space after the timestamp", text);
  rest.remove_prefix(1);
  const std::size_t sp = rest.find(' ');
  if (sp == 0 || sp == std::string_view::npos) fail(source, line_number, "expected 'interface ID#DATA' after the timestamp", text);
  r.interface = std::string(rest.substr(0, sp));
  rest.remove_prefix(sp + 1);

  // frame, then an optional direction marker
  std::string_view frame = rest;
  const std::size_t sp2 = rest.find(' ');
  if (sp2 != std::string_view::npos) {
    frame = rest.substr(0, sp2);
    const std::string_view extra = rest.substr(sp2 + 1);
    if (extra != "R" && extra != "T") fail(source, line_number, "unexpected text after the frame", text);
  }
  const std::size_t hash = frame.find('#');
  if (hash == std::string_view::npos) fail(source, line_number, "frame must be ID#DATA", text);
  const std::string_view id_text = frame.substr(0, hash);
  std::string_view data = frame.substr(hash + 1);
  if (!data.empty() && data.front() == '#') {
    fail(source, line_number, "CAN FD frames (ID##...) are not supported; stewartd uses classic CAN", text);
  }
  std::uint32_t id = 0;
  for (char c : id_text) {
    const int d = hex_digit(c);
    if (d < 0) fail(source, line_number, "identifier must be hexadecimal", text);
    id = (id << 4) | static_cast<std::uint32_t>(d);
  }
  if (id_text.size() == 3) {
    if (id > 0x7FFU) fail(source, line_number, "standard identifier above 0x7FF", text);
  } else if (id_text.size() == 8) {
    if ((id & kErrFlag) != 0U) {
      r.frame.error = true;
      id &= ~kErrFlag;
    } else {
      r.frame.extended = true;
    }
    if (id > 0x1FFFFFFFU) fail(source, line_number, "identifier above 29 bits", text);
  } else {
    fail(source, line_number, "identifier must have 3 (standard) or 8 (extended / error) hex digits", text);
  }
  r.frame.id = id;

  if (!data.empty() && (data.front() == 'R' || data.front() == 'r')) {
    if (r.frame.error) fail(source, line_number, "an error frame cannot be a remote frame", text);
    r.frame.rtr = true;
    data.remove_prefix(1);
    if (data.size() > 1) fail(source, line_number, "remote frame takes at most one DLC digit after R", text);
    if (data.size() == 1) {
      const int d = hex_digit(data.front());
      if (d < 0 || d > 8) fail(source, line_number, "remote frame DLC must be 0..8", text);
      r.frame.dlc = static_cast<std::uint8_t>(d);
    }
    return r;
  }
  std::size_t n = 0;
  for (std::size_t i = 0; i < data.size();) {
    if (data[i] == '.') {  // candump -l never writes separators, but cansend syntax allows them
      ++i;
      continue;
    }
    if (i + 1 >= data.size()) fail(source, line_number, "odd number of hex digits in the data", text);
    const int hi = hex_digit(data[i]), lo = hex_digit(data[i + 1]);
    if (hi < 0 || lo < 0) fail(source, line_number, "data must be hexadecimal bytes", text);
    if (n == 8) fail(source, line_number, "more than 8 data bytes", text);
    r.frame.data[n++] = static_cast<std::uint8_t>(hi * 16 + lo);
    i += 2;
  }
  r.frame.dlc = static_cast<std::uint8_t>(n);
  return r;
}

std::vector<CandumpRecord> parse_candump_log(std::string_view text, std::string_view source) {
  std::vector<CandumpRecord> records;
  std::size_t line_number = 0;
  while (!text.empty()) {
    ++line_number;
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;
    records.push_back(parse_candump_line(line, source, line_number));
  }
  return records;
}

std::vector<CandumpRecord> read_candump_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CandumpError(path + ": cannot open candump log: " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw CandumpError(path + ": read error");
  return parse_candump_log(buffer.str(), path);
}

}  // namespace stewart::can
