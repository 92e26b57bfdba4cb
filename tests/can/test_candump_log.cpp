// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// candump log format: hand-written lines from `candump -l`, malformed lines, random round trips,
// compatibility with can-utils' own parser (canplayer / log2asc), and the logging bus decorator.
#include "hal/can/candump_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "hal/can/logging_bus.hpp"
#include "hal/can/virtual_bus.hpp"
#include "support/allocation_counter.hpp"
#include "support/property_args.hpp"

using stewart::can::CandumpError;
using stewart::can::CandumpRecord;
using stewart::can::CanFrame;
using stewart::can::format_candump_line;
using stewart::can::parse_candump_line;
using Clock = std::chrono::steady_clock;

namespace {

CanFrame make(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool ext = false) {
  CanFrame f;
  f.id = id;
  f.extended = ext;
  for (auto b : bytes) f.data[f.dlc++] = b;
  return f;
}

std::string error_of(std::string_view line) {
  try {
    parse_candump_line(line, "capture.log", 7);
  } catch (const CandumpError& e) {
    return e.what();
  }
  return "(no error)";
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("stewart-" + std::to_string(::getpid()) + "-" + name);
}

std::string run(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

bool tool_exists(const char* path) { return ::access(path, X_OK) == 0; }

CanFrame random_frame(std::mt19937_64& rng) {
  CanFrame f;
  const auto kind = rng() % 10;
  f.error = kind == 0;
  f.extended = !f.error && kind < 4;
  f.rtr = !f.error && kind == 4;
  f.id = static_cast<std::uint32_t>(rng() & (f.extended || f.error ? 0x1FFFFFFFU : 0x7FFU));
  f.dlc = static_cast<std::uint8_t>(rng() % 9);
  if (!f.rtr) {
    for (std::uint8_t i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(rng());
  }
  return f;
}

}  // namespace

TEST(CandumpLog, ParsesAndReproducesLinesAsCandumpWritesThem) {
  CanFrame rtr0 = make(0x123, {});
  rtr0.rtr = true;
  CanFrame rtr4 = rtr0;
  rtr4.dlc = 4;
  CanFrame busoff;
  busoff.error = true;
  busoff.id = 0x40;  // CAN_ERR_BUSOFF
  busoff.dlc = 8;
  const struct {
    const char* line;
    CandumpRecord record;
  } cases[] = {
      {"(1702461234.123456) vcan0 181#2700E8030000", {1702461234, 123456, "vcan0", make(0x181, {0x27, 0, 0xE8, 3, 0, 0})}},
      {"(0000000001.000001) can0 000#0100", {1, 1, "can0", make(0x000, {0x01, 0x00})}},
      {"(1702461234.000000) vcan0 080#", {1702461234, 0, "vcan0", make(0x080, {})}},
      {"(1702461234.500000) vcan0 12345678#DEADBEEF", {1702461234, 500000, "vcan0", make(0x12345678, {0xDE, 0xAD, 0xBE, 0xEF}, true)}},
      {"(1702461234.500000) vcan0 00000005#11", {1702461234, 500000, "vcan0", make(0x5, {0x11}, true)}},
      {"(1702461234.500000) vcan0 123#R", {1702461234, 500000, "vcan0", rtr0}},
      {"(1702461234.500000) vcan0 123#R4", {1702461234, 500000, "vcan0", rtr4}},
      {"(1702461234.999999) vcan0 20000040#0000000000000000", {1702461234, 999999, "vcan0", busoff}},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(parse_candump_line(c.line), c.record) << c.line;
    EXPECT_EQ(format_candump_line(c.record), c.line);
  }
}

TEST(CandumpLog, AcceptsWhatOtherWritersProduce) {
  // Lower-case hex, dotted data (cansend syntax), a direction marker from candump -x, CRLF.
  EXPECT_EQ(parse_candump_line("(1.000002) can1 7ff#de.ad.be.ef").frame, make(0x7FF, {0xDE, 0xAD, 0xBE, 0xEF}));
  EXPECT_EQ(parse_candump_line("(1.000002) can1 701#05 R").frame, make(0x701, {5}));
  EXPECT_EQ(parse_candump_line("(1.000002) can1 701#05\r").frame, make(0x701, {5}));
}

TEST(CandumpLog, MalformedLinesNameFileLineAndProblem) {
  EXPECT_EQ(error_of("1702461234.123456 vcan0 181#00"),
            "capture.log:7: expected '(' starting the timestamp in '1702461234.123456 vcan0 181#00'");
  EXPECT_EQ(error_of("(1702461234.1234) vcan0 181#00"),
            "capture.log:7: timestamp must be (seconds.microseconds) with 6 digits after the point in "
            "'(1702461234.1234) vcan0 181#00'");
  EXPECT_EQ(error_of("(17024x1234.123456) vcan0 181#00"),
            "capture.log:7: bad seconds in timestamp in '(17024x1234.123456) vcan0 181#00'");
  EXPECT_EQ(error_of("(1.000000) vcan0"), "capture.log:7: expected 'interface ID#DATA' after the timestamp in '(1.000000) vcan0'");
  EXPECT_EQ(error_of("(1.000000) vcan0 1810011"), "capture.log:7: frame must be ID#DATA in '(1.000000) vcan0 1810011'");
  EXPECT_EQ(error_of("(1.000000) vcan0 81#00"),
            "capture.log:7: identifier must have 3 (standard) or 8 (extended / error) hex digits in '(1.000000) vcan0 81#00'");
  EXPECT_EQ(error_of("(1.000000) vcan0 800#00"), "capture.log:7: standard identifier above 0x7FF in '(1.000000) vcan0 800#00'");
  EXPECT_EQ(error_of("(1.000000) vcan0 G81#00"), "capture.log:7: identifier must be hexadecimal in '(1.000000) vcan0 G81#00'");
  EXPECT_EQ(error_of("(1.000000) vcan0 181#001"), "capture.log:7: odd number of hex digits in the data in '(1.000000) vcan0 181#001'");
  EXPECT_EQ(error_of("(1.000000) vcan0 181#00112233445566778"),
            "capture.log:7: odd number of hex digits in the data in '(1.000000) vcan0 181#00112233445566778'");
  EXPECT_EQ(error_of("(1.000000) vcan0 181#001122334455667788"),
            "capture.log:7: more than 8 data bytes in '(1.000000) vcan0 181#001122334455667788'");
  EXPECT_EQ(error_of("(1.000000) vcan0 181#R9"), "capture.log:7: remote frame DLC must be 0..8 in '(1.000000) vcan0 181#R9'");
  EXPECT_EQ(error_of("(1.000000) vcan0 181##1AA"),
            "capture.log:7: CAN FD frames (ID##...) are not supported; stewartd uses classic CAN in '(1.000000) vcan0 181##1AA'");
  EXPECT_EQ(error_of("(1.000000) vcan0 181#00 X"), "capture.log:7: unexpected text after the frame in '(1.000000) vcan0 181#00 X'");
}

TEST(CandumpLog, LogTextSkipsBlankAndCommentLinesAndCountsLinesForErrors) {
  const auto records = stewart::can::parse_candump_log("# golden capture\n\n(1.000000) vcan0 080#\n(1.002000) vcan0 181#00\n",
                                                       "golden.log");
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].frame.id, 0x181u);
  try {
    stewart::can::parse_candump_log("(1.000000) vcan0 080#\n\n(1.0) vcan0 080#\n", "golden.log");
    FAIL() << "no error";
  } catch (const CandumpError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("golden.log:3: timestamp must be", 0), 0u) << e.what();
  }
  EXPECT_THROW(stewart::can::read_candump_log("/nonexistent/capture.log"), CandumpError);
}

TEST(CandumpLog, RandomFramesRoundTrip) {
  const auto& args = stewart::test::property_args();
  std::mt19937_64 rng(args.seed);
  for (std::uint64_t i = 0; i < args.count; ++i) {
    CandumpRecord r{static_cast<std::int64_t>(rng() % 4000000000ULL), static_cast<std::uint32_t>(rng() % 1000000),
                    "can" + std::to_string(rng() % 10), random_frame(rng)};
    const std::string line = format_candump_line(r);
    ASSERT_EQ(parse_candump_line(line), r) << "case " << i << " seed " << args.seed << ": " << line;
  }
}

TEST(CandumpLog, CanUtilsParsesOurLinesTheSameWay) {
  // canplayer's "stdout=<if>" assignment parses every line with can-utils' parser and prints it back
  // with its own formatter (timestamp, interface, frame): identical text means identical frames.
  if (!tool_exists(STEWART_CANPLAYER)) GTEST_SKIP() << "canplayer (can-utils) not installed";
  const auto& args = stewart::test::property_args();
  std::mt19937_64 rng(args.seed + 1);
  const auto path = temp_path("canplayer.log");
  std::string expected;
  {
    std::ofstream out(path);
    for (int i = 0; i < 300; ++i) {
      CandumpRecord r{1702461234 + i, static_cast<std::uint32_t>(rng() % 1000000), "vcan0", random_frame(rng)};
      const std::string line = format_candump_line(r);
      out << line << '\n';
      expected += line + '\n';
    }
  }
  const std::string printed = run(std::string(STEWART_CANPLAYER) + " -t -I " + path.string() + " stdout=vcan0 2>&1");
  std::filesystem::remove(path);
  // canplayer opens a CAN socket even when it only prints; the vcan harness runs this test on a real
  // kernel CAN stack.
  if (printed.find("Address family not supported") != std::string::npos) {
    GTEST_SKIP() << "canplayer needs kernel CAN support (AF_CAN) even for stdout=; run in tools/vcan-vm";
  }
  EXPECT_EQ(printed, expected);
}

TEST(CandumpLog, Log2ascConvertsEveryLine) {
  if (!tool_exists(STEWART_LOG2ASC)) GTEST_SKIP() << "log2asc (can-utils) not installed";
  const auto path = temp_path("log2asc.log");
  {
    std::ofstream out(path);
    out << "(1702461234.000000) vcan0 080#\n"
           "(1702461234.000100) vcan0 181#2700E8030000\n"
           "(1702461234.000200) vcan0 12345678#DEADBEEF\n"
           "(1702461234.000300) vcan0 123#R4\n";
  }
  const std::string asc = run(std::string(STEWART_LOG2ASC) + " -I " + path.string() + " vcan0");
  std::filesystem::remove(path);
  // One ASC line per frame, with the id as log2asc writes it (extended ids end in 'x').
  EXPECT_NE(asc.find(" 80 "), std::string::npos) << asc;
  EXPECT_NE(asc.find(" 181 "), std::string::npos) << asc;
  EXPECT_NE(asc.find("27 00 E8 03 00 00"), std::string::npos) << asc;
  EXPECT_NE(asc.find("12345678x"), std::string::npos) << asc;
  EXPECT_NE(asc.find(" 123 "), std::string::npos) << asc;
}

TEST(CandumpLoggingBus, RecordsEverySentAndReceivedFrameInOrder) {
  const auto path = temp_path("logging.log");
  stewart::can::VirtualBus bus;
  auto& master = bus.add_endpoint("master");
  auto& drive = bus.add_endpoint("drive");
  std::vector<CanFrame> expected;
  {
    stewart::can::CandumpLoggerOptions options;
    options.interface_name = "vcan0";
    stewart::can::CandumpLoggingBus logged(master, path.string(), options);
    for (std::uint8_t i = 0; i < 50; ++i) {
      const CanFrame out = make(0x201, {i, 1, 2, 3, 4, 5});
      ASSERT_FALSE(logged.send(out));
      expected.push_back(out);
      CanFrame seen;
      ASSERT_FALSE(drive.receive(seen, Clock::now() + std::chrono::seconds(5)));
      const CanFrame reply = make(0x181, {i, 0x27});
      ASSERT_FALSE(drive.send(reply));
      CanFrame in;
      ASSERT_FALSE(logged.receive(in, Clock::now() + std::chrono::seconds(5)));
      EXPECT_EQ(in, reply);
      expected.push_back(reply);
    }
    logged.flush();
    EXPECT_EQ(logged.written(), expected.size());
    EXPECT_EQ(stewart::can::read_candump_log(path.string()).size(), expected.size());  // complete before close
    EXPECT_EQ(logged.dropped(), 0u);
  }
  const auto records = stewart::can::read_candump_log(path.string());
  std::filesystem::remove(path);
  ASSERT_EQ(records.size(), expected.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    EXPECT_EQ(records[i].frame, expected[i]) << "record " << i;
    EXPECT_EQ(records[i].interface, "vcan0");
    if (i > 0) {
      const auto us = [](const CandumpRecord& r) { return r.seconds * 1000000 + r.microseconds; };
      EXPECT_GE(us(records[i]), us(records[i - 1])) << "timestamps go backwards at " << i;
    }
  }
}

TEST(CandumpLoggingBus, FullRingLosesRecordsButNeverBlocksAndCountsThem) {
  const auto path = temp_path("tiny.log");
  stewart::can::VirtualBus bus;
  auto& a = bus.add_endpoint();
  bus.add_endpoint();
  std::uint64_t written = 0, dropped = 0;
  {
    stewart::can::CandumpLoggerOptions options;
    options.ring_capacity = 4;
    stewart::can::CandumpLoggingBus logged(a, path.string(), options);
    for (int i = 0; i < 1000; ++i) ASSERT_FALSE(logged.send(make(0x100, {1})));
    logged.flush();
    written = logged.written();
    dropped = logged.dropped();
  }
  EXPECT_EQ(written + dropped, 1000u);
  EXPECT_GT(dropped, 0u);  // 1000 sends cannot fit a 4-record ring drained every 5 ms
  EXPECT_EQ(stewart::can::read_candump_log(path.string()).size(), written);
  std::filesystem::remove(path);
}

TEST(CandumpLoggingBus, RtSideDoesNotAllocate) {
  const auto path = temp_path("alloc.log");
  stewart::can::VirtualBus bus;
  auto& a = bus.add_endpoint();
  auto& b = bus.add_endpoint();
  stewart::can::CandumpLoggingBus logged(a, path.string());
  CanFrame f;
  stewart::test::AllocationGuard guard;
  for (std::uint8_t i = 0; i < 100; ++i) {
    (void)logged.send(make(0x100, {i}));
    (void)b.send(make(0x180, {i}));
    (void)logged.receive(f, Clock::now() + std::chrono::seconds(1));
  }
  EXPECT_EQ(guard.allocations(), 0u);
  std::filesystem::remove(path);
}

TEST(CandumpLoggingBus, UnwritablePathIsAClearError) {
  stewart::can::VirtualBus bus;
  auto& a = bus.add_endpoint();
  try {
    stewart::can::CandumpLoggingBus logged(a, "/nonexistent-dir/x.log");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "candump logger: cannot open '/nonexistent-dir/x.log' for writing: No such file or directory");
  }
}

STEWART_PROPERTY_MAIN()
