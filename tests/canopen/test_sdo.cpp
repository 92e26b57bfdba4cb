// The SDO client (late answers, retries, aborts) against a scripted link, and the simulated drive's
// SDO server: the right abort for everything it does not support.
#include <gtest/gtest.h>

#include <deque>

#include "hal/canopen/sdo.hpp"
#include "hal/canopen/sdo_client.hpp"
#include "rig.hpp"

using namespace stewart;
using namespace stewart::canopen;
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
  link.answers.push_back({encode_sdo_download_response(4, 0x6060, 0), encode_sdo_download_response(3, 0x6060, 0)});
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

TEST(SdoClient, AbortIsFinalAndSegmentedOffersAreRefused) {
  ScriptedLink link;
  SdoClient client(link, milliseconds{50}, 2);
  link.answers.push_back({encode_sdo_abort(1, 0x2000, 0, 0x06020000, false)});
  try {
    client.upload(1, 0x2000, 0);
    FAIL();
  } catch (const CanopenError& e) {
    EXPECT_EQ(e.failure().kind, FailureKind::kSdoAbort);
    EXPECT_EQ(e.failure().code, 0x06020000u);
    EXPECT_STREQ(e.what(), "node 1: SDO abort 0x06020000 (object does not exist in the object dictionary) on 0x2000:00");
  }
  EXPECT_EQ(link.sent.size(), 1u);  // not retried
  can::CanFrame segmented = encode_sdo_upload_response(1, 0x1008, 0, 20, 4);
  segmented.data[0] = 0x41;
  link.answers.push_back({segmented});
  EXPECT_THROW(client.upload(1, 0x1008, 0), CanopenError);
  EXPECT_EQ(link.sent.back(), encode_sdo_abort(1, 0x1008, 0, 0x05040001, true));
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

std::uint32_t abort_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const CanopenError& e) {
    return e.failure().kind == FailureKind::kSdoAbort ? e.failure().code : 1;
  }
  return 0;
}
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
  EXPECT_EQ(abort_of([&] { c.upload(1, 0x2000, 0); }), 0x06020000u);        // no object
  EXPECT_EQ(abort_of([&] { c.upload(1, 0x1017, 5); }), 0x06090011u);        // no sub-index
  EXPECT_EQ(abort_of([&] { c.download(1, 0x6060, 0, 3, 1); }), 0x06090030u);  // profile velocity: not offered
  EXPECT_EQ(abort_of([&] { c.download(1, 0x60C2, 2, 0x05, 1); }), 0x06090030u);  // exponent +5
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1000, 0, 0x192, 4); }), 0x06010002u);  // read-only
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1017, 0, 50, 4); }), 0x06070010u);   // wrong length
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1600, 1, 0x60400010, 4); }), 0x08000022u);  // PDO still valid
  c.download(1, 0x1400, 1, 0x80000201, 4);
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1600, 1, 0x60400010, 4); }), 0x08000022u);  // sub 0 not yet 0
  c.download(1, 0x1600, 0, 0, 1);
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1600, 1, 0x60640020, 4); }), 0x06040041u);  // not mappable in an RPDO
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1401, 1, 0x00000301, 4); }), 0x06090030u);  // only PDO 1 carries data

  // In Operational: the PDO configuration is locked, and the mode cannot change while enabled.
  rig.boot();
  EXPECT_EQ(abort_of([&] { c.download(1, 0x1A00, 0, 0, 1); }), 0x08000022u);
  ASSERT_TRUE(rig.enable_all());
  EXPECT_EQ(abort_of([&] { c.download(1, 0x6060, 0, 0, 1); }), 0x08000022u);
  EXPECT_EQ(c.upload(1, 0x6061, 0), 8u);
}
