// Copyright 2026 The stewartd Authors
// SPDX-License-Identifier: Apache-2.0
// The SDO client (late answers, retries, aborts) against a scripted link, and the simulated drive's
// SDO server: the right abort for everything it does not support.
#include <gtest/gtest.h>

#include <deque>
#include <functional>
#include <string>

#include "hal/canopen/sdo.hpp"
#include "hal/canopen/sdo_client.hpp"
#include "rig.hpp"

using namespace stewart;
using namespace stewart::canopen;
using can::CanFrame;
using std::chrono::milliseconds;

namespace {
/// Replays scripted answers: each request sent pops the next batch of frames to "receive".
class ScriptedLink : public SdoLink {
 public:
  std::deque<std::vector<can::CanFrame>> answers;
  std::vector<can::CanFrame> sent;
  std::deque<can::CanFrame> pending;
  TimePoint clock{std::chrono::seconds{10}};

  void sdo_send(const can::CanFrame& f) override {
    sent.push_back(f);
    if (f.data[0] == 0x80) return;  // abort from the client: no answer
    if (!answers.empty()) {
      for (const auto& a : answers.front()) pending.push_back(a);
      answers.pop_front();
    }
  }
  bool sdo_wait(can::CanFrame& f, TimePoint deadline) override {
    if (!pending.empty()) {
      f = pending.front();
      pending.pop_front();
      return true;
    }
    clock = deadline;  // nothing comes: the whole time-out passes
    return false;
  }
  TimePoint sdo_now() override { return clock; }
};
}  // namespace

TEST(SdoClient, IgnoresLateAnswersToEarlierRequestsAndRetriesAfterATimeOut) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 2);
  // attempt 1: only a stale answer for another object arrives -> time-out; attempt 2: the real answer
  link.answers.push_back({encode_sdo_download_response(3, 0x1017, 0)});
  link.answers.push_back({encode_sdo_upload_response(3, 0x1000, 0, 0x00020192, 4)});
  EXPECT_EQ(client.upload(3, 0x1000, 0), 0x00020192u);
  EXPECT_EQ(link.sent.size(), 2u);
  EXPECT_EQ(client.timeouts(), 1u);
  // an answer from another node with the same index is not ours either
  link.answers.push_back(
      {encode_sdo_download_response(4, 0x6060, 0), encode_sdo_download_response(3, 0x6060, 0)});
  client.download(3, 0x6060, 0, 8, 1);
}

TEST(SdoClient, TimeOutAfterAllRetriesAbortsTheTransfer) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 2);
  try {
    client.download(2, 0x1017, 0, 20, 2);
    FAIL();
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kSdoTimeout);
    EXPECT_EQ(e.failure().code, 3u);
  }
  ASSERT_EQ(link.sent.size(), 4u);  // three attempts and a time-out abort to the server
  EXPECT_EQ(link.sent.back(), encode_sdo_abort(2, 0x1017, 0, 0x05040000, true));
}

TEST(SdoClient, AbortIsFinal) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 2);
  link.answers.push_back({encode_sdo_abort(1, 0x2000, 0, 0x06020000, false)});
  try {
    client.upload(1, 0x2000, 0);
    FAIL();
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kSdoAbort);
    EXPECT_EQ(e.failure().code, 0x06020000u);
    EXPECT_STREQ(
        e.what(),
        "node 1: SDO abort 0x06020000 (object does not exist in the object dictionary) on 0x2000:00");
  }
  EXPECT_EQ(link.sent.size(), 1u);  // not retried
}

namespace {
/// The abort code a call ends with (0: none, 1: another failure).
std::uint32_t abort_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CanopenError& e) {
    return e.failure().kind == FailureKind::kSdoAbort ? e.failure().code : 1;
  }
  return 0;
}

CanFrame raw(std::uint32_t id, std::initializer_list<int> bytes) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  std::size_t i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  return f;
}

}  // namespace

// The server side written out by hand (CiA 301 byte layout): 0x1008 = "stewart drive" in two segments.
TEST(SdoClient, SegmentedUploadOfAString) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 0);
  link.answers.push_back({raw(0x585, {0x41, 0x08, 0x10, 0x00, 13, 0, 0, 0})});
  link.answers.push_back({raw(0x585, {0x00, 's', 't', 'e', 'w', 'a', 'r', 't'})});
  link.answers.push_back({raw(0x585, {0x13, ' ', 'd', 'r', 'i', 'v', 'e', 0})});
  const auto bytes = client.upload_bytes(5, 0x1008, 0);
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), "stewart drive");
  ASSERT_EQ(link.sent.size(), 3u);
  EXPECT_EQ(link.sent[0], raw(0x605, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(link.sent[1], raw(0x605, {0x60, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(link.sent[2], raw(0x605, {0x70, 0, 0, 0, 0, 0, 0, 0}));
  // a 4-byte number offered segmented is read as well
  link.answers.push_back({raw(0x585, {0x41, 0x18, 0x10, 0x04, 4, 0, 0, 0})});
  link.answers.push_back({raw(0x585, {0x07, 0x78, 0x56, 0x34, 0x12, 0, 0, 0})});
  EXPECT_EQ(client.upload(5, 0x1018, 4), 0x12345678u);
}

TEST(SdoClient, SegmentedUploadErrorsAreAbortedWithTheStandardCode) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 0);
  // the second segment repeats toggle 0
  link.answers.push_back({raw(0x585, {0x41, 0x08, 0x10, 0x00, 13, 0, 0, 0})});
  link.answers.push_back({raw(0x585, {0x00, 's', 't', 'e', 'w', 'a', 'r', 't'})});
  link.answers.push_back({raw(0x585, {0x03, ' ', 'd', 'r', 'i', 'v', 'e', 0})});
  EXPECT_EQ(abort_of([&] { client.upload_bytes(5, 0x1008, 0); }), 0x05030000u);
  EXPECT_EQ(link.sent.back(), encode_sdo_abort(5, 0x1008, 0, 0x05030000, true));
  // 13 bytes announced, 10 sent
  link.answers.push_back({raw(0x585, {0x41, 0x08, 0x10, 0x00, 13, 0, 0, 0})});
  link.answers.push_back({raw(0x585, {0x00, 's', 't', 'e', 'w', 'a', 'r', 't'})});
  link.answers.push_back({raw(0x585, {0x19, ' ', 'd', 'r', 0, 0, 0, 0})});
  EXPECT_EQ(abort_of([&] { client.upload_bytes(5, 0x1008, 0); }), 0x06070013u);
  EXPECT_EQ(link.sent.back(), encode_sdo_abort(5, 0x1008, 0, 0x06070013, true));
  // more than kMaxBytes announced
  link.answers.push_back({raw(0x585, {0x41, 0x08, 0x10, 0x00, 0x00, 0x00, 0x01, 0x00})});
  EXPECT_EQ(abort_of([&] { client.upload_bytes(5, 0x1008, 0); }), 0x05040005u);
  // the server aborts in the middle
  link.answers.push_back({raw(0x585, {0x41, 0x08, 0x10, 0x00, 13, 0, 0, 0})});
  link.answers.push_back({encode_sdo_abort(5, 0x1008, 0, 0x08000020, false)});
  EXPECT_EQ(abort_of([&] { client.upload_bytes(5, 0x1008, 0); }), 0x08000020u);
  // a string where a number of 1..4 bytes is expected
  link.answers.push_back({raw(0x585, {0x41, 0x08, 0x10, 0x00, 5, 0, 0, 0})});
  link.answers.push_back({raw(0x585, {0x05, 'a', 'b', 'c', 'd', 'e', 0, 0})});
  EXPECT_EQ(abort_of([&] { client.upload(5, 0x1008, 0); }), 0x06070012u);
}

TEST(SdoClient, SegmentedDownloadOfTenBytes) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 0);
  link.answers.push_back({raw(0x582, {0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0})});
  link.answers.push_back({raw(0x582, {0x20, 0, 0, 0, 0, 0, 0, 0})});
  link.answers.push_back({raw(0x582, {0x30, 0, 0, 0, 0, 0, 0, 0})});
  const std::string text = "0123456789";
  client.download_bytes(2, 0x2000, 0, std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_EQ(link.sent.size(), 3u);
  EXPECT_EQ(link.sent[0], raw(0x602, {0x21, 0x00, 0x20, 0x00, 10, 0, 0, 0}));
  EXPECT_EQ(link.sent[1], raw(0x602, {0x00, '0', '1', '2', '3', '4', '5', '6'}));
  EXPECT_EQ(link.sent[2], raw(0x602, {0x19, '7', '8', '9', 0, 0, 0, 0}));
  // the confirmation of the second segment comes with the wrong toggle bit
  link.answers.push_back({raw(0x582, {0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0})});
  link.answers.push_back({raw(0x582, {0x20, 0, 0, 0, 0, 0, 0, 0})});
  link.answers.push_back({raw(0x582, {0x20, 0, 0, 0, 0, 0, 0, 0})});
  EXPECT_EQ(abort_of([&] {
              client.download_bytes(2, 0x2000, 0, std::vector<std::uint8_t>(text.begin(), text.end()));
            }),
            0x05030000u);
  EXPECT_EQ(link.sent.back(), encode_sdo_abort(2, 0x2000, 0, 0x05030000, true));
  // 1..4 bytes go expedited
  link.answers.push_back({encode_sdo_download_response(2, 0x2001, 2)});
  client.download_bytes(2, 0x2001, 2, {0x34, 0x12});
  EXPECT_EQ(link.sent.back(), encode_sdo_download(2, 0x2001, 2, 0x1234, 2));
}

TEST(SdoClient, SegmentedTransferThatStallsIsAbortedThenRetriedFromTheStart) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 1);
  link.answers.push_back({raw(0x582, {0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0})});
  link.answers.push_back({});  // the first segment is never confirmed
  link.answers.push_back({raw(0x582, {0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0})});
  link.answers.push_back({raw(0x582, {0x20, 0, 0, 0, 0, 0, 0, 0})});
  link.answers.push_back({raw(0x582, {0x30, 0, 0, 0, 0, 0, 0, 0})});
  const std::string text = "0123456789";
  client.download_bytes(2, 0x2000, 0, std::vector<std::uint8_t>(text.begin(), text.end()));
  ASSERT_EQ(link.sent.size(), 6u);
  EXPECT_EQ(link.sent[2], encode_sdo_abort(2, 0x2000, 0, 0x05040000, true));
  EXPECT_EQ(link.sent[3], raw(0x602, {0x21, 0x00, 0x20, 0x00, 10, 0, 0, 0}));
  EXPECT_EQ(client.timeouts(), 1u);
}

namespace {
/// An SDO client on its own endpoint of the rig's bus, stepping the drives while it waits.
class RigLink : public SdoLink {
 public:
  RigLink(can::VirtualBus& bus, test::CanopenRig& rig) : ep_(bus.add_endpoint("tester")), rig_(rig) {}
  void sdo_send(const can::CanFrame& f) override {
    can::CanFrame old;
    while (!ep_.receive(old, TimePoint{})) {
    }  // forget the master's traffic seen meanwhile
    ASSERT_FALSE(ep_.send(f));
  }
  bool sdo_wait(can::CanFrame& f, TimePoint deadline) override {
    while (rig_.now() < deadline) {
      if (!ep_.receive(f, TimePoint{})) return true;
      rig_.advance(std::chrono::microseconds{200});
    }
    return false;
  }
  TimePoint sdo_now() override { return rig_.now(); }

 private:
  can::VirtualBus::Endpoint& ep_;
  test::CanopenRig& rig_;
};

}  // namespace

TEST(SimulatedDriveSdo, AnswersTheConfiguredObjectsAndAbortsTheRest) {
  test::CanopenRig rig;
  rig.power_on();
  RigLink link(rig.bus(), rig);
  SdoClient c(link, milliseconds{20}, 0);
  EXPECT_EQ(c.upload(1, 0x1000, 0) & 0xFFFF, 402u);
  EXPECT_EQ(c.upload(1, 0x60C2, 0), 2u);
  c.download(1, 0x1017, 0, 50, 2);
  EXPECT_EQ(c.upload(1, 0x1017, 0), 50u);
  EXPECT_EQ(abort_of([&] { c.upload(1, 0x2FFF, 0); }), 0x06020000u);          // no object
  EXPECT_EQ(abort_of([&] { c.upload(1, 0x1017, 5); }), 0x06090011u);          // no sub-index
  EXPECT_EQ(abort_of([&] { c.download(1, 0x6060, 0, 3, 1); }), 0x06090030u);  // profile velocity: not offered
  EXPECT_EQ(abort_of([&] { c.download(1, 0x60C2, 2, 0x05, 1); }), 0x06090030u);        // exponent +5
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1000, 0, 0x192, 4); }), 0x06010002u);       // read-only
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1017, 0, 50, 4); }), 0x06070010u);          // wrong length
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1600, 1, 0x60400010, 4); }), 0x08000022u);  // PDO still valid
  c.download(1, 0x1400, 1, 0x80000201, 4);
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1600, 1, 0x60400010, 4); }), 0x08000022u);  // sub 0 not yet 0
  c.download(1, 0x1600, 0, 0, 1);
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1600, 1, 0x60640020, 4); }),
            0x06040041u);  // not mappable in an RPDO
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1401, 1, 0x00000301, 4); }),
            0x06090030u);  // only PDO 1 carries data

  // In Operational: the PDO configuration is locked, and the mode cannot change while enabled.
  rig.boot();
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1A00, 0, 0, 1); }), 0x08000022u);
  ASSERT_TRUE(rig.enable_all());
  EXPECT_EQ(abort_of([&] { c.download(1, 0x6060, 0, 0, 1); }), 0x08000022u);
  EXPECT_EQ(c.upload(1, 0x6061, 0), 8u);
}
