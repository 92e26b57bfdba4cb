// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The request parser: every valid command is accepted with its fields, and every kind of bad input gets
// its own error code and a message naming the field. Random garbage never crashes the parser.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "daemon/protocol.hpp"
#include "support/property_args.hpp"

namespace stewart::daemon::protocol {
namespace {

ErrorCode code_of(const std::string& line) {
  const ParseResult r = parse_request(line);
  EXPECT_EQ(r.request.has_value(), r.error.code == ErrorCode::kOk) << line;
  if (!r.request) {
    EXPECT_FALSE(r.error.message.empty()) << line;
  }
  return r.request ? ErrorCode::kOk : r.error.code;
}

TEST(Protocol, AcceptsEveryCommand) {
  for (const char* name : {"hello", "status", "enable", "disable", "reset", "home", "park", "engage", "stop"}) {
    const auto r = parse_request(std::string("{\"cmd\":\"") + name + "\",\"id\":7}");
    ASSERT_TRUE(r.request) << name << ": " << r.error.message;
    EXPECT_EQ(*r.request->id, 7);
  }
  EXPECT_EQ(parse_request(R"({"cmd":"park"})").request->command, Command::kPark);
  EXPECT_EQ(parse_request(R"({"cmd":"engage"})").request->command, Command::kEngage);

  auto move = parse_request(R"({"cmd":"move","pose":[0.1,-0.2,1.6,0.01,0.02,-0.03],"duration":2.5})");
  ASSERT_TRUE(move.request) << move.error.message;
  EXPECT_EQ(move.request->command, Command::kMove);
  EXPECT_DOUBLE_EQ(move.request->pose[2], 1.6);
  EXPECT_DOUBLE_EQ(move.request->pose[5], -0.03);
  EXPECT_DOUBLE_EQ(move.request->duration, 2.5);
  EXPECT_FALSE(move.request->id);

  auto stream = parse_request(R"({"cmd":"stream","t":12.5,"pose":[0,0,1.58,0,0,0]})");
  ASSERT_TRUE(stream.request);
  EXPECT_DOUBLE_EQ(stream.request->t, 12.5);

  auto record = parse_request(R"({"cmd":"record","action":"start","path":"/tmp/run.csv"})");
  ASSERT_TRUE(record.request);
  EXPECT_EQ(record.request->record, RecordAction::kStart);
  EXPECT_EQ(record.request->path, "/tmp/run.csv");
  EXPECT_EQ(parse_request(R"({"cmd":"record","action":"stop"})").request->record, RecordAction::kStop);

  auto fault = parse_request(R"({"cmd":"inject_fault","drive":3,"kind":"no_heartbeat"})");
  ASSERT_TRUE(fault.request);
  EXPECT_EQ(fault.request->drive, 3);
  EXPECT_EQ(fault.request->fault, InjectedFault::kNoHeartbeat);
}

TEST(Protocol, EachBadInputHasItsCode) {
  EXPECT_EQ(code_of("{\"cmd\":"), ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(""), ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[NaN,0,0,0,0,0]})"), ErrorCode::kNotFinite);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,-Infinity,0,0,0,0]})"), ErrorCode::kNotFinite);
  EXPECT_EQ(code_of("[1,2]"), ErrorCode::kNotAnObject);
  EXPECT_EQ(code_of("42"), ErrorCode::kNotAnObject);
  EXPECT_EQ(code_of(R"({"cmd":"fly"})"), ErrorCode::kUnknownCommand);
  EXPECT_EQ(code_of(R"({"id":1})"), ErrorCode::kMissingField);
  EXPECT_EQ(code_of(R"({"cmd":"move"})"), ErrorCode::kMissingField);
  EXPECT_EQ(code_of(R"({"cmd":"stream","pose":[0,0,1.6,0,0,0]})"), ErrorCode::kMissingField);
  EXPECT_EQ(code_of(R"({"cmd":7})"), ErrorCode::kWrongType);
  EXPECT_EQ(code_of(R"({"cmd":"status","id":"abc"})"), ErrorCode::kWrongType);
  EXPECT_EQ(code_of(R"({"cmd":"status","id":1.5})"), ErrorCode::kWrongType);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":"up"})"), ErrorCode::kWrongType);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,1.6]})"), ErrorCode::kWrongType);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,"1.6",0,0,0]})"), ErrorCode::kWrongType);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,1.6,0,0,0],"duration":"2"})"), ErrorCode::kWrongType);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,1e999,0,0,0]})"), ErrorCode::kNotFinite);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,1.6,0,0,4]})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,11,0,0,0]})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,1.6,0,0,0],"duration":-1})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"status","id":18446744073709551615})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"record","action":"start","path":"relative.csv"})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"record","action":"pause"})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"inject_fault","drive":6,"kind":"fault"})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"inject_fault","drive":1,"kind":"explode"})"), ErrorCode::kOutOfRange);
  EXPECT_EQ(code_of(R"({"cmd":"status","verbose":true})"), ErrorCode::kUnknownField);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,1.6,0,0,0],"durration":2})"), ErrorCode::kUnknownField);
  EXPECT_EQ(code_of(R"({"cmd":"record","action":"stop","path":"/tmp/x"})"), ErrorCode::kUnknownField);
}

TEST(Protocol, TheWholeLineIsOneJsonValueWithUniqueKeys) {
  // The JSON library stops at a NUL byte: what follows must not be ignored.
  EXPECT_EQ(code_of(std::string("{\"cmd\":\"hello\"}\0garbage", 23)), ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(std::string("{\"cmd\":\"hello\"}\0", 16)), ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(std::string("{\"cmd\":\"hel\0lo\"}", 16)), ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(R"({"cmd":"hello"} {"cmd":"status"})"), ErrorCode::kMalformedJson);
  // A repeated key is ambiguous (the library would keep the last): refused at any depth.
  EXPECT_EQ(code_of(R"({"cmd":"hello","cmd":"status"})"), ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(R"({"cmd":"status","id":1,"id":2})"), ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(R"({"cmd":"move","pose":[0,0,1.6,0,0,0],"duration":1,"duration":2})"),
            ErrorCode::kMalformedJson);
  EXPECT_EQ(code_of(R"({"cmd":"hello","x":[{"a":1,"a":2}]})"), ErrorCode::kMalformedJson);
  const auto twice = parse_request(R"({"cmd":"hello","cmd":"status"})");
  EXPECT_NE(twice.error.message.find("'cmd' appears twice"), std::string::npos) << twice.error.message;
  // The same key in different objects is fine; so is an object inside an array next to the key.
  EXPECT_EQ(code_of(R"({"cmd":"hello","x":[{"cmd":1},{"cmd":2}]})"), ErrorCode::kUnknownField);
  EXPECT_EQ(code_of(R"({"cmd":"hello","id":3})"), ErrorCode::kOk);
}

TEST(Protocol, MessagesNameTheField) {
  const auto r = parse_request(R"({"cmd":"move","pose":[0,0,1.6,0,0.5,9]})");
  ASSERT_FALSE(r.request);
  EXPECT_NE(r.error.message.find("pose[5] (yaw)"), std::string::npos) << r.error.message;
  const auto typo = parse_request(R"({"cmd":"move","pose":[0,0,1.6,0,0,0],"durration":2,"id":4})");
  EXPECT_NE(typo.error.message.find("durration"), std::string::npos) << typo.error.message;
  EXPECT_EQ(typo.id, 4);  // the id is echoed even when the request is rejected
  const auto bad_json = parse_request("{\"cmd\":\"status\",}");
  EXPECT_NE(bad_json.error.message.find("byte"), std::string::npos) << bad_json.error.message;
}

TEST(Protocol, ResponsesCarryCodeNumberAndId) {
  const auto line = to_line(error_response(9, ErrorCode::kNotEnabled, "enable first"));
  ASSERT_EQ(line.back(), '\n');
  const auto j = nlohmann::json::parse(line);
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["id"], 9);
  EXPECT_EQ(j["error"]["code"], "not_enabled");
  EXPECT_EQ(j["error"]["number"], -13);
  EXPECT_EQ(j["error"]["message"], "enable first");
  EXPECT_EQ(nlohmann::json::parse(to_line(ok_response(std::nullopt))).dump(), R"({"ok":true})");
  // Invalid UTF-8 in a message is replaced, not thrown.
  EXPECT_NO_THROW(to_line(error_response(std::nullopt, ErrorCode::kUnknownCommand, "\xff\xfe")));
}

TEST(Protocol, ClientRequestsParseBack) {
  for (Command c : {Command::kHello, Command::kStatus, Command::kEnable, Command::kDisable, Command::kReset,
                    Command::kHome, Command::kStop, Command::kEngage, Command::kPark}) {
    const auto r = parse_request(make_request(c, 3).dump());
    ASSERT_TRUE(r.request) << to_string(c);
    EXPECT_EQ(r.request->command, c);
  }
  auto move = make_request(Command::kMove, 5);
  move["pose"] = {0, 0, 1.6, 0, 0, 0};
  move["duration"] = 1.0;
  EXPECT_TRUE(parse_request(move.dump()).request);
}

// Random mutations of valid requests: the parser always answers (request xor error), never throws or
// crashes, and accepted poses are finite and inside the limits.
TEST(Protocol, RandomMutationsNeverBreakTheParser) {
  const auto& args = test::property_args();
  std::mt19937_64 rng(args.seed);
  const std::string seeds[] = {
      R"({"cmd":"move","id":1,"pose":[0.1,-0.2,1.6,0.01,0.02,-0.03],"duration":2.5})",
      R"({"cmd":"stream","t":0.002,"pose":[0,0,1.58,0,0,0]})",
      R"({"cmd":"record","action":"start","path":"/tmp/a.csv"})",
      R"({"cmd":"inject_fault","drive":2,"kind":"fault"})",
  };
  const std::string alphabet = "{}[]\":,0123456789.eE-+ abcdefghijklmnopqrstuvwxyz\\\x01\xff";
  for (std::uint64_t i = 0; i < args.count; ++i) {
    std::string line = seeds[rng() % 4];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !line.empty(); ++e) {
      const std::size_t pos = rng() % line.size();
      switch (rng() % 3) {
        case 0: line[pos] = alphabet[rng() % alphabet.size()]; break;
        case 1: line.erase(pos, 1 + rng() % 3); break;
        default: line.insert(pos, 1, alphabet[rng() % alphabet.size()]); break;
      }
    }
    const ParseResult r = parse_request(line);
    ASSERT_NE(r.request.has_value(), r.error.code != ErrorCode::kOk) << "case " << i << ": " << line;
    if (r.request) {
      for (int k = 0; k < 6; ++k) ASSERT_TRUE(std::isfinite(r.request->pose[k])) << line;
      ASSERT_LE(std::abs(r.request->pose[2]), Limits{}.max_abs_position);
      ASSERT_GE(r.request->duration, 0.0);
    } else {
      ASSERT_FALSE(r.error.message.empty());
    }
  }
}

// Move and stream take a frame: absolute (default) or neutral; a bad frame names the field and value.
TEST(Protocol, MoveAndStreamTakeAFrame) {
  auto move = parse_request(R"({"cmd":"move","pose":[0.01,0,0.02,0.1,0,0],"frame":"neutral"})");
  ASSERT_TRUE(move.request) << move.error.message;
  EXPECT_EQ(move.request->frame, Frame::kNeutral);
  EXPECT_DOUBLE_EQ(move.request->pose[3], 0.1);
  auto stream = parse_request(R"({"cmd":"stream","t":1,"pose":[0,0,1.58,0,0,0],"frame":"absolute"})");
  ASSERT_TRUE(stream.request) << stream.error.message;
  EXPECT_EQ(stream.request->frame, Frame::kAbsolute);
  EXPECT_EQ(parse_request(R"({"cmd":"move","pose":[0,0,1.58,0,0,0]})").request->frame, Frame::kAbsolute);

  const auto bad = parse_request(R"({"cmd":"stream","t":1,"pose":[0,0,0,0,0,0],"frame":"pivot"})");
  EXPECT_EQ(bad.error.code, ErrorCode::kOutOfRange);
  EXPECT_NE(bad.error.message.find("frame"), std::string::npos) << bad.error.message;
  EXPECT_NE(bad.error.message.find("pivot"), std::string::npos) << bad.error.message;
  const auto typed = parse_request(R"({"cmd":"move","pose":[0,0,0,0,0,0],"frame":1})");
  EXPECT_EQ(typed.error.code, ErrorCode::kWrongType);
  EXPECT_NE(typed.error.message.find("move: frame"), std::string::npos) << typed.error.message;
  // Neutral-frame errors name the neutral axes.
  const auto axis = parse_request(R"({"cmd":"move","pose":[0,0,"up",0,0,0],"frame":"neutral"})");
  EXPECT_EQ(axis.error.code, ErrorCode::kWrongType);
  EXPECT_NE(axis.error.message.find("pose[2] (heave)"), std::string::npos) << axis.error.message;
  EXPECT_EQ(code_of(R"({"cmd":"home","frame":"neutral"})"), ErrorCode::kUnknownField);
  EXPECT_EQ(code_of(R"({"cmd":"engage","pose":[0,0,0,0,0,0]})"), ErrorCode::kUnknownField);
}

}  // namespace
}  // namespace stewart::daemon::protocol

STEWART_PROPERTY_MAIN()
