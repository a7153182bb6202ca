// The RAII layer over Cyclone: error mapping, configuration precedence, the loopback-only
// configuration, non-blocking take, the deadline-missed counter, listener and waitset set-up.
// Domains 184, 200..209.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "vigil/test/source_dir.hpp"
#include "vigil/wire/codec.hpp"
#include "vigil/wire/dds.hpp"

using namespace vigil;
using namespace vigil::wire;

namespace {

/// Every test here runs on the shipped loopback configuration, whatever the environment says.
class DdsLayer : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const char* e = std::getenv("CYCLONEDDS_URI")) saved_ = e, had_ = true;
    unsetenv("CYCLONEDDS_URI");
  }
  void TearDown() override {
    if (had_) setenv("CYCLONEDDS_URI", saved_.c_str(), 1);
  }
  static DdsConfig loopback() {
    auto c = resolve_config("");
    EXPECT_TRUE(c.ok());
    return *c;
  }

 private:
  std::string saved_;
  bool had_ = false;
};

/// UDP ports bound in this network namespace (/proc/net/udp), local side.
std::vector<unsigned> bound_udp_ports() {
  std::vector<unsigned> ports;
  std::ifstream in("/proc/net/udp");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string slot, local;
    ls >> slot >> local;
    const auto colon = local.find(':');
    if (colon != std::string::npos)
      ports.push_back(std::stoul(local.substr(colon + 1), nullptr, 16));
  }
  return ports;
}

bool contains(const std::vector<unsigned>& v, unsigned x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

}  // namespace

TEST_F(DdsLayer, ReturnCodesMapToVigilErrorsWithCycloneText) {
  const struct {
    dds_return_t rc;
    DdsError e;
  } cases[] = {
      {DDS_RETCODE_ERROR, DdsError::Error},
      {DDS_RETCODE_UNSUPPORTED, DdsError::Unsupported},
      {DDS_RETCODE_BAD_PARAMETER, DdsError::BadParameter},
      {DDS_RETCODE_PRECONDITION_NOT_MET, DdsError::PreconditionNotMet},
      {DDS_RETCODE_OUT_OF_RESOURCES, DdsError::OutOfResources},
      {DDS_RETCODE_NOT_ENABLED, DdsError::NotEnabled},
      {DDS_RETCODE_IMMUTABLE_POLICY, DdsError::ImmutablePolicy},
      {DDS_RETCODE_INCONSISTENT_POLICY, DdsError::InconsistentPolicy},
      {DDS_RETCODE_ALREADY_DELETED, DdsError::AlreadyDeleted},
      {DDS_RETCODE_TIMEOUT, DdsError::Timeout},
      {DDS_RETCODE_NO_DATA, DdsError::NoData},
      {DDS_RETCODE_ILLEGAL_OPERATION, DdsError::IllegalOperation},
      {DDS_RETCODE_NOT_ALLOWED_BY_SECURITY, DdsError::NotAllowedBySecurity},
      {-1000, DdsError::Unknown},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(from_retcode(c.rc), c.e) << c.rc;
    EXPECT_STRNE(to_string(c.e), "invalid");
    const DdsStatus st{c.rc};
    EXPECT_FALSE(st.ok());
    EXPECT_EQ(st.error(), c.e);
    EXPECT_STREQ(st.text(), dds_strretcode(c.rc));
    const auto err = make_dds_error("doing x", c.rc);
    EXPECT_EQ(err.code, c.e);
    EXPECT_EQ(err.message, std::string("doing x: ") + dds_strretcode(c.rc));
  }
  EXPECT_TRUE(DdsStatus{0}.ok());
  EXPECT_STREQ(to_string(DdsError::ConfigFile), "config_file");
}

TEST_F(DdsLayer, ConfigPrecedenceFileThenEnvironmentThenLoopback) {
  auto missing = resolve_config("/nonexistent/cyclone.xml");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, DdsError::ConfigFile);
  EXPECT_NE(missing.error().message.find("/nonexistent/cyclone.xml"), std::string::npos);

  const std::string not_cyclone = ::testing::TempDir() + "/vigil_not_cyclone.xml";
  std::ofstream(not_cyclone) << "<foo/>\n";
  auto bad = resolve_config(not_cyclone);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("no <CycloneDDS> element"), std::string::npos);

  auto lb = resolve_config("");
  ASSERT_TRUE(lb.ok());
  EXPECT_EQ(lb->source, DdsConfigSource::Loopback);
  EXPECT_EQ(lb->xml, loopback_config_xml());

  setenv("CYCLONEDDS_URI", "file:///somewhere/cyclone.xml", 1);
  auto env = resolve_config("");
  ASSERT_TRUE(env.ok());
  EXPECT_EQ(env->source, DdsConfigSource::Environment);
  EXPECT_EQ(env->xml, "file:///somewhere/cyclone.xml");
  auto file =
      resolve_config((vigil::test::source_dir() / "common/wire/cyclonedds-loopback.xml").string());
  ASSERT_TRUE(file.ok());
  EXPECT_EQ(file->source, DdsConfigSource::File) << "--dds-config wins over CYCLONEDDS_URI";
  unsetenv("CYCLONEDDS_URI");
}

TEST_F(DdsLayer, ShippedConfigIsLoopbackOnlyWithoutMulticast) {
  const std::string xml = loopback_config_xml();
  EXPECT_NE(xml.find("<NetworkInterface name=\"lo\""), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\""), std::string::npos);
  EXPECT_NE(xml.find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos);
  // The compiled-in copy is the file in the tree.
  std::ifstream in(vigil::test::source_dir() / "common/wire/cyclonedds-loopback.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), xml);
}

TEST_F(DdsLayer, LoopbackParticipantOpensNoMulticastDiscoverySocket) {
  constexpr std::uint32_t d = 200;
  auto p = Participant::create(d, loopback());
  ASSERT_TRUE(p.ok()) << p.error().message;
  const auto ports = bound_udp_ports();
  // DDSI port mapping: 7400 + 250 d is the multicast discovery port; with participant index
  // i the unicast discovery port is 7410 + 250 d + 2 i.
  EXPECT_FALSE(contains(ports, 7400 + 250 * d)) << "multicast discovery socket open";
  bool unicast = false;
  for (unsigned i = 0; i < 30; ++i) unicast = unicast || contains(ports, 7410 + 250 * d + 2 * i);
  EXPECT_TRUE(unicast) << "no unicast discovery socket: participant index not automatic?";
}

TEST_F(DdsLayer, DomainErrorsAreVigilErrors) {
  auto out_of_range = Participant::create(231, loopback());
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_EQ(out_of_range.error().code, DdsError::BadParameter);
  EXPECT_NE(out_of_range.error().message.find("231"), std::string::npos);

  auto first = Participant::create(201, loopback());
  ASSERT_TRUE(first.ok()) << first.error().message;
  auto shared = Participant::create(201, loopback());
  ASSERT_TRUE(shared.ok()) << "a second participant on the same domain shares it";
  DdsConfig other{DdsConfigSource::File, "other.xml",
                  "<CycloneDDS><Domain id=\"any\"/></CycloneDDS>"};
  auto clash = Participant::create(201, other);
  ASSERT_FALSE(clash.ok());
  EXPECT_EQ(clash.error().code, DdsError::PreconditionNotMet);
  EXPECT_NE(clash.error().message.find("creating DDS domain 201 with other.xml"),
            std::string::npos);
  first->close();
  // The domain lives on with its last participant: topics can still be created.
  auto t = Topic::create(*shared, &vigil_wire_Ack_desc, kAckTopic);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);

  DdsConfig broken{DdsConfigSource::File, "broken.xml",
                   "<CycloneDDS><Domain><General><Bogus>1</Bogus></General></Domain></CycloneDDS>"};
  auto b = Participant::create(202, broken);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("broken.xml"), std::string::npos);
}

TEST_F(DdsLayer, EntityErrorsAreReturnedNotFatal) {
  auto p = Participant::create(203, loopback());
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto t = Topic::create(*p, &vigil_wire_Heartbeat_desc, kHeartbeatTopic);
  ASSERT_TRUE(t.ok());
  auto bad_history = Writer<vigil_wire_Heartbeat>::create(*p, *t, TopicQos{false, 0, 0});
  ASSERT_FALSE(bad_history.ok());
  EXPECT_EQ(bad_history.error().code, DdsError::BadParameter);
  auto bad_name = Topic::create(*p, &vigil_wire_Heartbeat_desc, "no spaces allowed");
  ASSERT_FALSE(bad_name.ok());
  EXPECT_EQ(bad_name.error().code, DdsError::BadParameter);
  EXPECT_NE(bad_name.error().message.find("creating topic no spaces allowed"), std::string::npos);

  auto w = Writer<vigil_wire_Heartbeat>::create(*p, *t, TopicQos{});
  ASSERT_TRUE(w.ok());
  auto r = Reader<vigil_wire_Heartbeat>::create(*p, *t, TopicQos{});
  ASSERT_TRUE(r.ok());
  p->close();  // deletes the writer and reader under it
  vigil_wire_Heartbeat hb{};
  const DdsStatus ws = w->write(hb);
  EXPECT_FALSE(ws.ok());
  EXPECT_STRNE(ws.text(), "");
  dds_sample_info_t info[1];
  const DdsStatus rs = r->take(&hb, info, 1);
  EXPECT_FALSE(rs.ok());
}

namespace {
void on_data_for_test(dds_entity_t, void*) {}
}  // namespace

// Listener and waitset set-up check every return code: a refused call is an error, not ignored.
TEST_F(DdsLayer, ListenerAndWaitsetErrorsAreReturned) {
  int arg = 0;
  auto l = Listener::create(&arg);
  ASSERT_TRUE(l.ok()) << l.error().message;
  EXPECT_TRUE(l->on_data_available(&on_data_for_test).ok());
  EXPECT_NE(l->get(), nullptr);
  Listener none;  // no listener behind it: Cyclone refuses every setter
  const auto refused = none.on_data_available(&on_data_for_test);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, DdsError::BadParameter);
  EXPECT_NE(refused.error().message.find("data_available"), std::string::npos)
      << refused.error().message;

  auto p = Participant::create(184, loopback());
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto t = Topic::create(*p, &vigil_wire_Heartbeat_desc, kHeartbeatTopic);
  ASSERT_TRUE(t.ok());
  auto r = Reader<vigil_wire_Heartbeat>::create(*p, *t, TopicQos{}, l->get());
  ASSERT_TRUE(r.ok()) << r.error().message;
  const dds_entity_t gc = dds_create_guardcondition(p->handle());
  ASSERT_GT(gc, 0);
  auto ws = create_waitset(*p, {gc});
  ASSERT_TRUE(ws.ok()) << ws.error().message;
  auto bad = create_waitset(*p, {gc, r->handle() + 12345});  // no such condition
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("attaching a condition to the waitset"), std::string::npos)
      << bad.error().message;
}

TEST_F(DdsLayer, TakeIsNonBlockingAndDeliversTheSample) {
  auto p = Participant::create(204, loopback());
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto t = Topic::create(*p, &vigil_wire_RobotState_desc, kStateTopic);
  ASSERT_TRUE(t.ok());
  auto r = Reader<vigil_wire_RobotState>::create(*p, *t, TopicQos{false, 1, 0});
  auto w = Writer<vigil_wire_RobotState>::create(*p, *t, TopicQos{false, 1, 0});
  ASSERT_TRUE(r.ok() && w.ok());
  vigil_wire_RobotState buf[4]{};
  dds_sample_info_t infos[4];
  DdsStatus st = r->take(buf, infos, 4);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st.rc, 0) << "nothing written yet: take returns at once with 0";

  RobotState s;
  s.seq = 77;
  s.q_meas_rad[1] = 0.5;
  vigil_wire_RobotState c{};
  encode(s, c);
  ASSERT_TRUE(w->write(c).ok());
  int got = 0;
  for (int i = 0; i < 200 && got == 0; ++i) {  // local delivery is synchronous; bounded anyway
    st = r->take(buf, infos, 4);
    ASSERT_TRUE(st.ok());
    got = st.rc;
    if (got == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(got, 1);
  EXPECT_TRUE(infos[0].valid_data);
  RobotState back;
  ASSERT_TRUE(decode(buf[0], back));
  EXPECT_EQ(back.seq, 77u);
  EXPECT_EQ(back.q_meas_rad[1], 0.5);
}

TEST_F(DdsLayer, MissedHeartbeatDeadlinesAreCounted) {
  auto p = Participant::create(205, loopback());
  ASSERT_TRUE(p.ok()) << p.error().message;
  auto t = Topic::create(*p, &vigil_wire_Heartbeat_desc, kHeartbeatTopic);
  ASSERT_TRUE(t.ok());
  const TopicQos qos{false, 1, 20'000'000};
  auto r = Reader<vigil_wire_Heartbeat>::create(*p, *t, qos);
  auto w = Writer<vigil_wire_Heartbeat>::create(*p, *t, qos);
  ASSERT_TRUE(r.ok() && w.ok());
  vigil_wire_Heartbeat hb{};
  hb.seq = 1;
  ASSERT_TRUE(w->write(hb).ok());
  EXPECT_EQ(r->matched_writers(), 1);
  // No more heartbeats: every 20 ms the reader misses its deadline.
  std::uint64_t missed = 0;
  for (int i = 0; i < 100 && missed < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    missed = r->deadline_missed_total();
  }
  EXPECT_GE(missed, 3u);
}
