// The Cyclone DDS side of robosync's ROS 2 endpoints, read and written by plain Fast DDS (the
// other vendor) with the ROS 2 types from idl/ros2/ as fastddsgen generates them and ROS 2's
// default QoS: a real agent on Cyclone mirroring its joint state, and the Cyclone
// JointTrajectory reader the coordinator uses. Domains 103-104 (of this feature's 101-110).

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>

#include "robosync/transport/ros2.hpp"
#include "robosync/transport/dds_factory.hpp"
#include "ros2_wire_util.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"

namespace robosync::testing {
namespace {

namespace dds = eprosima::fastdds::dds;
const auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

/// What discovery said about the writers it saw (as a ROS 2 graph would read it).
struct SeenWriter {
  std::string topic, type;
  bool reliable = false;
  bool volatile_ = false;
  std::size_t partitions = 0;
  std::string user_data;
};

class Discovery : public dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(dds::DomainParticipant*, eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard lock(mutex_);
    const auto& qos = info.info.m_qos;
    std::size_t partitions = 0;
    for (auto it = qos.m_partition.begin(); it != qos.m_partition.end(); ++it) partitions += it->size() > 0 ? 1 : 0;
    const auto& ud = qos.m_userData.getValue();
    seen_.push_back({info.info.topicName().to_string(), info.info.typeName().to_string(),
                     qos.m_reliability.kind == dds::RELIABLE_RELIABILITY_QOS, qos.m_durability.kind == dds::VOLATILE_DURABILITY_QOS,
                     partitions, std::string(ud.begin(), ud.end())});
  }
  std::optional<SeenWriter> writer_on(const std::string& topic) {
    std::lock_guard lock(mutex_);
    for (const auto& w : seen_) {
      if (w.topic == topic) return w;
    }
    return std::nullopt;
  }

 private:
  std::mutex mutex_;
  std::vector<SeenWriter> seen_;
};

/// A plain Fast DDS participant on loopback (as robosync's udp transport is), default partition.
class FastDdsParticipant {
 public:
  explicit FastDdsParticipant(int domain) {
    dds::DomainParticipantQos pqos = dds::PARTICIPANT_QOS_DEFAULT;
    pqos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    pqos.transport().user_transports.push_back(udp);
    p_ = dds::DomainParticipantFactory::get_instance()->create_participant(domain, pqos, &discovery, dds::StatusMask::none());
    if (p_ != nullptr) {
      sub_ = p_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
      pub_ = p_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    }
  }
  ~FastDdsParticipant() {
    if (p_ == nullptr) return;
    p_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(p_);
  }
  FastDdsParticipant(const FastDdsParticipant&) = delete;
  FastDdsParticipant& operator=(const FastDdsParticipant&) = delete;

  template <class PubSubType>
  dds::Topic* topic(const std::string& name, const std::string& expect_type) {
    dds::TypeSupport type(new PubSubType());
    EXPECT_EQ(type.get_type_name(), expect_type) << "the generated type is named as ROS 2 names it";
    type.register_type(p_);
    return p_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  }
  /// rmw_qos_profile_default: reliable, volatile, keep last 10.
  template <class Qos>
  static Qos ros2_default(Qos q) {
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 10;
    q.data_sharing().off();
    return q;
  }
  dds::DataReader* reader(dds::Topic* t) {
    return sub_->create_datareader(t, ros2_default(dds::DataReaderQos(dds::DATAREADER_QOS_DEFAULT)));
  }
  dds::DataWriter* writer(dds::Topic* t) {
    return pub_->create_datawriter(t, ros2_default(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT)));
  }
  [[nodiscard]] bool ok() const { return p_ != nullptr && sub_ != nullptr && pub_ != nullptr; }
  [[nodiscard]] dds::Subscriber* subscriber() const { return sub_; }

  Discovery discovery;  // before p_: it outlives the participant

 private:
  dds::DomainParticipant* p_ = nullptr;
  dds::Subscriber* sub_ = nullptr;
  dds::Publisher* pub_ = nullptr;
};

int matched(dds::DataReader* r) {
  dds::SubscriptionMatchedStatus st;
  r->get_subscription_matched_status(st);
  return st.current_count;
}

void take_joint_states(dds::DataReader* r, std::vector<JointStateSample>& out) {
  sensor_msgs::msg::dds_::JointState_ w;
  dds::SampleInfo info;
  while (r->take_next_sample(&w, &info) == kOk) {
    if (!info.valid_data) continue;
    out.push_back({w.header().stamp().sec(), w.header().stamp().nanosec(), w.header().frame_id(), w.name(), w.position(),
                   w.velocity(), w.effort()});
  }
}

void take_tf(dds::DataReader* r, std::vector<TfSample>& out) {
  tf2_msgs::msg::dds_::TFMessage_ m;
  dds::SampleInfo info;
  while (r->take_next_sample(&m, &info) == kOk) {
    if (!info.valid_data) continue;
    for (const auto& t : m.transforms()) {
      const auto& tr = t.transform().translation();
      const auto& q = t.transform().rotation();
      out.push_back({static_cast<std::int64_t>(t.header().stamp().sec()) * 1'000'000'000 + t.header().stamp().nanosec(),
                     t.header().frame_id(), t.child_frame_id(), {tr.x(), tr.y(), tr.z(), q.x(), q.y(), q.z(), q.w()}});
    }
  }
}

// The JointState, and (ros2.tf) the /tf, robot_description and /tf_static writers beside it.
TEST(Ros2MirrorOnCyclone, APlainFastDdsReaderWithRos2DefaultQosDecodesAnAgentsJointStateFieldByField) {
  const auto out = fresh_dir("ros2-mirror-cyclone");
  const int domain = 103;
  const auto file = ros2_swarm(out, "ros2-cyclone", domain, 3.0,
                               "ros2: {mirror: true, joint_names: [shoulder, elbow], period: 0.01}\n");
  {
    std::string text = slurp(file);  // arm1's agent on Cyclone; the rest as they were
    text.replace(text.find("  - id: arm1\n"), 13, "  - id: arm1\n    middleware: cyclonedds\n");
    std::ofstream(file) << text;
  }
  const std::string ros_topic = transport::ros2::joint_states_topic(unique_name("ros2-cyclone"), "arm1");
  FastDdsParticipant dp(domain);
  ASSERT_TRUE(dp.ok());
  dds::Topic* topic = dp.topic<sensor_msgs::msg::dds_::JointState_PubSubType>(transport::ros2::dds_topic(ros_topic),
                                                                            "sensor_msgs::msg::dds_::JointState_");
  ASSERT_NE(topic, nullptr);
  dds::DataReader* reader = dp.reader(topic);
  ASSERT_NE(reader, nullptr);
  // /tf reliable and volatile as tf2's listener takes it, but keep all (not its last 100): three
  // writers fill 100 samples in 0.33 s, longer than a loaded machine may stall this reader.
  dds::Topic* tf_topic = dp.topic<tf2_msgs::msg::dds_::TFMessage_PubSubType>("rt/tf", "tf2_msgs::msg::dds_::TFMessage_");
  ASSERT_NE(tf_topic, nullptr);
  auto tf_qos = FastDdsParticipant::ros2_default(dds::DataReaderQos(dds::DATAREADER_QOS_DEFAULT));
  tf_qos.history().kind = dds::KEEP_ALL_HISTORY_QOS;
  dds::DataReader* tf_reader = dp.subscriber()->create_datareader(tf_topic, tf_qos);
  ASSERT_NE(tf_reader, nullptr);

  const auto agents = start_agents(file, out);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (matched(reader) == 0 && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(matched(reader), 1) << agents[0]->output();
  // Matched here is not yet matched at the writer (discovery is per side): the first sample at
  // rest says the writer sends to this reader, so nothing of the run can go before it.
  std::vector<JointStateSample> got;
  while (got.empty() && std::chrono::steady_clock::now() < give_up) {
    take_joint_states(reader, got);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // The run starts once the reader is matched (discovery across vendors takes up to ~1 s; a
  // volatile reader gets nothing written before): from here on nothing may be missed.
  Process coordinator(ROBOSYNC_COORDINATOR_BIN, {"--swarm", file.string()}, out / "coordinator.log");
  ASSERT_NE(agents[0]->output().find("on cyclonedds"), std::string::npos) << agents[0]->output();
  const auto seen = dp.discovery.writer_on("rt" + ros_topic);
  ASSERT_TRUE(seen.has_value());
  EXPECT_EQ(seen->type, "sensor_msgs::msg::dds_::JointState_");
  EXPECT_TRUE(seen->reliable);
  EXPECT_TRUE(seen->volatile_);
  EXPECT_EQ(seen->partitions, 0U) << "the default partition, where ROS 2 nodes are";
  EXPECT_EQ(seen->user_data, transport::ros2::type_hash_user_data("sensor_msgs/msg/JointState"));

  std::vector<TfSample> moving;
  while (agents[0]->running()) {
    take_joint_states(reader, got);
    take_tf(tf_reader, moving);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  take_joint_states(reader, got);
  take_tf(tf_reader, moving);
  for (auto& a : agents) ASSERT_EQ(a->wait(30), 0) << a->output();
  EXPECT_EQ(coordinator.wait(30), 0) << coordinator.output();
  expect_mirror_is_the_log(got, out, "arm1", ros_topic, {"shoulder", "elbow"});
  const auto links = swarm::load_swarm_file(file).robots[0].plant.links;
  expect_tf_is_the_log(moving, out, "arm1", links[0].length, links[1].length);
  // What discovery said about the latched writers (read after the run: the samples above come first).
  const std::string swarm = unique_name("ros2-cyclone");
  for (const auto& [t, type] : std::vector<std::pair<std::string, std::string>>{
           {"rt/tf_static", "tf2_msgs/msg/TFMessage"},
           {"rt" + transport::ros2::robot_description_topic(swarm, "arm1"), "std_msgs/msg/String"}}) {
    auto latched = dp.discovery.writer_on(t);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);  // discovery goes on
    while (!latched && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      latched = dp.discovery.writer_on(t);
    }
    ASSERT_TRUE(latched.has_value()) << "no writer on " << t;
    EXPECT_TRUE(latched->reliable) << t;
    EXPECT_FALSE(latched->volatile_) << t << ": transient local, as tf2 and robot_state_publisher latch it";
    EXPECT_EQ(latched->user_data, transport::ros2::type_hash_user_data(type)) << t;
  }
}

TEST(Ros2TrajectoryOnCyclone, TheCycloneReaderDecodesAPlainFastDdsJointTrajectoryFieldByField) {
  const int domain = 104;
  transport::DdsConfig c;
  c.domain_id = domain;
  c.partition = "ignored-" + std::to_string(::getpid());  // ROS 2 endpoints use no partition
  const std::string name = "rt/ros2_cyclone_reader_" + std::to_string(::getpid()) + "/desired_trajectory";
  auto sut = transport::ros2::make_joint_trajectory_reader(transport::Middleware::CycloneDds, c, "test", {"/", "test"}, name);
  FastDdsParticipant dp(domain);
  ASSERT_TRUE(dp.ok());
  dds::Topic* topic = dp.topic<trajectory_msgs::msg::dds_::JointTrajectory_PubSubType>(
      name, "trajectory_msgs::msg::dds_::JointTrajectory_");
  dds::DataWriter* writer = dp.writer(topic);
  ASSERT_NE(writer, nullptr);
  // Both sides must have matched: the reader can see the writer before the writer sees the
  // reader, and a volatile writer gives a reader it has not matched yet nothing of what it wrote.
  auto writer_matched = [&] {
    dds::PublicationMatchedStatus st;
    writer->get_publication_matched_status(st);
    return st.current_count;
  };
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while ((sut->matched() == 0 || writer_matched() == 0) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(sut->matched(), 1);
  ASSERT_EQ(writer_matched(), 1);

  trajectory_msgs::msg::dds_::JointTrajectory_ m;
  m.header().stamp().sec(-2);
  m.header().stamp().nanosec(300'000'000);
  m.header().frame_id("world");
  m.joint_names({"elbow", "shoulder"});
  trajectory_msgs::msg::dds_::JointTrajectoryPoint_ p1, p2;
  p1.positions({1.0 / 3.0, -0.0});
  p1.velocities({1e-300, 2.5});
  p1.time_from_start().sec(1);
  p1.time_from_start().nanosec(5);
  p2.positions({0.25, 0.5});
  p2.accelerations({-1.0, 1.0});
  p2.effort({7.0, 8.0});
  p2.time_from_start().sec(2);
  m.points({p1, p2});
  transport::ros2::JointTrajectoryMessage got;
  bool received = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  ASSERT_TRUE(writer->write(&m));
  while (!(received = sut->take(got)) && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(got.stamp.sec, -2);
  EXPECT_EQ(got.stamp.nanosec, 300'000'000U);
  EXPECT_EQ(got.frame_id, "world");
  EXPECT_EQ(got.joint_names, (std::vector<std::string>{"elbow", "shoulder"}));
  ASSERT_EQ(got.points.size(), 2U);
  EXPECT_TRUE(same_bits(got.points[0].positions[0], 1.0 / 3.0));
  EXPECT_TRUE(same_bits(got.points[0].positions[1], -0.0));
  EXPECT_TRUE(same_bits(got.points[0].velocities[0], 1e-300));
  EXPECT_EQ(got.points[0].accelerations.size(), 0);
  EXPECT_EQ(got.points[0].time_from_start, 1'000'000'005);
  EXPECT_EQ(got.points[1].accelerations[1], 1.0);
  EXPECT_EQ(got.points[1].effort[0], 7.0);
  EXPECT_EQ(got.points[1].velocities.size(), 0);
  EXPECT_EQ(got.points[1].time_from_start, 2'000'000'000);
  EXPECT_FALSE(sut->take(got)) << "one message, taken once";
}

}  // namespace
}  // namespace robosync::testing
