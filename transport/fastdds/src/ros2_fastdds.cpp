// ROS 2 endpoints on Fast DDS 2.9 (ros2.hpp): sensor_msgs/msg/JointState out, trajectory_msgs/
// msg/JointTrajectory in, with the types generated from idl/ros2/ (docs/ros2.md).
//
// On the wire this is what rmw_fastrtps does for a ROS 2 publisher or subscription: DDS topic
// "rt/<ros topic>", type name `<pkg>::msg::dds_::<Msg>_`, no key, XCDR1 (Fast DDS 2.x announces
// no data representation, which means XCDR1), no partition. The QoS is rmw_qos_profile_default
// (reliable, volatile, keep last 10; liveliness automatic with an infinite lease; no deadline),
// so a ROS 2 node with default QoS matches, and a best-effort one (sensor data QoS) too; USER_DATA
// carries the type hash as Iron and later do ("typehash=RIHS01_...;").
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include <chrono>
#include <cstring>
#include <stdexcept>

#include "participant.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "rmw_dds_common/msg/ParticipantEntitiesInfoPubSubTypes.h"
#include "robosync/transport/ros2.hpp"
#include "robosync/transport/ros2_fastdds.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "std_msgs/msg/Float64MultiArrayPubSubTypes.h"
#include "std_msgs/msg/String.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "trajectory_msgs/msg/JointTrajectory.h"
#include "trajectory_msgs/msg/JointTrajectoryPubSubTypes.h"

namespace robosync::transport::ros2 {

namespace {

namespace dds = eprosima::fastdds::dds;
using fastdds_detail::Participant;

/// The sizes fastddsgen preallocates for unbounded sequences and strings (its generated
/// getMaxCdrSerializedSize): a larger sample does not fit the writer's payload.
constexpr std::size_t kMaxSequence = 100;
constexpr std::size_t kMaxString = 255;

/// rmw_qos_profile_default, on a writer or a reader of ROS 2 type `type` (its type hash goes in
/// USER_DATA, as Iron and later announce it).
template <class Qos>
Qos ros2_default_qos(Qos q, const DdsConfig& c, int depth, const char* type) {
  const std::string user_data = type_hash_user_data(type);
  q.user_data().setValue(std::vector<eprosima::fastrtps::rtps::octet>(user_data.begin(), user_data.end()));
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  // Liveliness automatic with an infinite lease and no deadline are the DDS defaults, as in ROS 2.
  if (c.transports == DdsTransports::Udp) q.data_sharing().off();  // else unkeyed types bypass UDP
  return q;
}

Gid gid_of(const eprosima::fastrtps::rtps::GUID_t& g) {
  Gid out{};
  std::memcpy(out.data(), g.guidPrefix.value, 12);
  std::memcpy(out.data() + 12, g.entityId.value, 4);
  return out;
}

/// Announces `e` on ros_discovery_info as rmw_fastrtps does: reliable, transient local (a ROS 2
/// tool started later reads it too), keep last 1. Once: robosync's nodes never change.
void announce(Participant& dds, const DdsConfig& c, const ParticipantEntities& e) {
  using namespace rmw_dds_common::msg::dds_;  // NOLINT: the generated types
  dds::Topic* t = dds.topic<ParticipantEntitiesInfo_PubSubType>(kDiscoveryInfoTopic);
  auto q = ros2_default_qos(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT), c, 1, "rmw_dds_common/msg/ParticipantEntitiesInfo");
  q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  dds::DataWriter* w = dds.writer(t, q);
  auto gid = [](const Gid& g) {
    Gid_ out;
    std::copy(g.begin(), g.end(), out.data().begin());
    return out;
  };
  ParticipantEntitiesInfo_ sample;
  sample.gid(gid(e.participant));
  NodeEntitiesInfo_ node;
  node.node_namespace(e.node.ns);
  node.node_name(e.node.name);
  for (const auto& r : e.readers) node.reader_gid_seq().push_back(gid(r));
  for (const auto& x : e.writers) node.writer_gid_seq().push_back(gid(x));
  sample.node_entities_info_seq().push_back(node);
  w->write(&sample);
}

/// A writer whose samples are as large as their content: the preallocating default sizes each
/// payload for the generated type's maximum (255-character strings), which a URDF exceeds, and a
/// /tf history of 100 would hold 100 of those maxima.
dds::DataWriterQos sized_by_content(dds::DataWriterQos q) {
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return q;
}

/// What tf2's broadcasters and robot_state_publisher offer: /tf reliable, volatile, keep last 100
/// (tf2_ros::DynamicBroadcasterQoS); /tf_static and robot_description reliable, transient local,
/// keep last 1 (StaticBroadcasterQoS, robot_state_publisher's description publisher).
dds::DataWriterQos tf_qos(const DdsConfig& c, bool latched, const char* type) {
  auto q = sized_by_content(ros2_default_qos(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT), c, latched ? 1 : 100, type));
  if (latched) q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  return q;
}

void set_pose(geometry_msgs::msg::dds_::Transform_& t, const Pose& p) {
  t.translation().x(p.x);
  t.translation().y(p.y);
  t.translation().z(p.z);
  t.rotation().x(p.qx);
  t.rotation().y(p.qy);
  t.rotation().z(p.qz);
  t.rotation().w(p.qw);
}

void copy_vector(const Vector& in, std::vector<double>& out) {
  // Same size as last time (the joints do not change): no allocation.
  out.resize(static_cast<std::size_t>(in.size()));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = in[static_cast<Eigen::Index>(i)];
}

void copy_vector(const std::vector<double>& in, Vector& out) {
  out.resize(static_cast<Eigen::Index>(in.size()));
  for (std::size_t i = 0; i < in.size(); ++i) out[static_cast<Eigen::Index>(i)] = in[i];
}

class FastDdsJointStateWriter final : public JointStateWriter {
 public:
  FastDdsJointStateWriter(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic,
                          std::vector<std::string> names, const MirrorScene& scene)
      : dds_(ros2_participant_config(c), participant_name) {
    if (names.size() > kMaxSequence) throw std::invalid_argument("a JointState carries at most 100 joints here");
    for (const auto& n : names) {
      if (n.size() > kMaxString) throw std::invalid_argument("joint name '" + n + "' is over 255 characters");
    }
    sample_.name(std::move(names));
    dds::Topic* t = dds_.topic<sensor_msgs::msg::dds_::JointState_PubSubType>(topic.c_str());
    writer_ = dds_.writer(t, ros2_default_qos(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT), c, kHistoryDepth,
                                              "sensor_msgs/msg/JointState"));
    std::vector<Gid> writers{gid_of(writer_->guid())};
    show(scene, c, writers);
    announce(dds_, c, {gid_of(dds_.guid()), node, {}, writers});
  }

  void publish(TimeNs stamp, const Vector& position, const Vector& velocity, const Vector& effort) noexcept override {
    const Stamp s = to_stamp(stamp);
    auto& header = sample_.header();
    header.stamp().sec(s.sec);
    header.stamp().nanosec(s.nanosec);
    copy_vector(position, sample_.position());
    copy_vector(velocity, sample_.velocity());
    copy_vector(effort, sample_.effort());
    writer_->write(&sample_);
  }

  void publish_tf(TimeNs stamp, const Pose* poses, std::size_t n) noexcept override {
    auto& transforms = tf_sample_.transforms();
    if (tf_ == nullptr || n != transforms.size()) return;
    const Stamp s = to_stamp(stamp);
    for (std::size_t i = 0; i < n; ++i) {
      transforms[i].header().stamp().sec(s.sec);
      transforms[i].header().stamp().nanosec(s.nanosec);
      set_pose(transforms[i].transform(), poses[i]);
    }
    tf_->write(&tf_sample_);
  }

  [[nodiscard]] int matched() const override {
    dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }

  bool flush(std::chrono::milliseconds timeout) noexcept override {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    const eprosima::fastrtps::Duration_t d(static_cast<std::int32_t>(ns / 1'000'000'000),
                                           static_cast<std::uint32_t>(ns % 1'000'000'000));
    const bool tf_acked = tf_ == nullptr || tf_->wait_for_acknowledgments(d) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
    return writer_->wait_for_acknowledgments(d) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK && tf_acked;
  }

 private:
  /// The scene's writers (ros2.hpp, MirrorScene): the latched samples written once here, the
  /// /tf sample's frame names set once so that publish_tf() only fills in numbers.
  void show(const MirrorScene& scene, const DdsConfig& c, std::vector<Gid>& writers) {
    using geometry_msgs::msg::dds_::TransformStamped_;
    auto frame = [](const std::string& parent, const std::string& child) {
      if (parent.size() > kMaxString || child.size() > kMaxString) throw std::invalid_argument("a frame id is over 255 characters");
      TransformStamped_ t;
      t.header().frame_id(parent);
      t.child_frame_id(child);
      return t;
    };
    if (!scene.description_topic.empty()) {
      dds::Topic* t = dds_.topic<std_msgs::msg::dds_::String_PubSubType>(scene.description_topic.c_str());
      dds::DataWriter* w = dds_.writer(t, tf_qos(c, true, "std_msgs/msg/String"));
      std_msgs::msg::dds_::String_ urdf;
      urdf.data(scene.robot_description);
      w->write(&urdf);
      writers.push_back(gid_of(w->guid()));
    }
    if (!scene.fixed.empty()) {
      dds::Topic* t = dds_.topic<tf2_msgs::msg::dds_::TFMessage_PubSubType>(dds_topic(kTfStaticTopic).c_str());
      dds::DataWriter* w = dds_.writer(t, tf_qos(c, true, "tf2_msgs/msg/TFMessage"));
      tf2_msgs::msg::dds_::TFMessage_ fixed;
      const Stamp now = to_stamp(scene.fixed_stamp);
      for (const auto& f : scene.fixed) {
        fixed.transforms().push_back(frame(f.parent, f.child));
        fixed.transforms().back().header().stamp().sec(now.sec);
        fixed.transforms().back().header().stamp().nanosec(now.nanosec);
        set_pose(fixed.transforms().back().transform(), f.pose);
      }
      w->write(&fixed);
      writers.push_back(gid_of(w->guid()));
    }
    if (!scene.moving.empty()) {
      if (scene.moving.size() > kMaxSequence) throw std::invalid_argument("a TFMessage carries at most 100 transforms here");
      dds::Topic* t = dds_.topic<tf2_msgs::msg::dds_::TFMessage_PubSubType>(dds_topic(kTfTopic).c_str());
      tf_ = dds_.writer(t, tf_qos(c, false, "tf2_msgs/msg/TFMessage"));
      for (const auto& [parent, child] : scene.moving) tf_sample_.transforms().push_back(frame(parent, child));
      writers.push_back(gid_of(tf_->guid()));
    }
  }

  Participant dds_;
  dds::DataWriter* writer_ = nullptr;
  dds::DataWriter* tf_ = nullptr;
  sensor_msgs::msg::dds_::JointState_ sample_;
  tf2_msgs::msg::dds_::TFMessage_ tf_sample_;
};

class FastDdsJointTrajectoryReader final : public JointTrajectoryReader {
 public:
  FastDdsJointTrajectoryReader(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic)
      : dds_(ros2_participant_config(c), participant_name) {
    dds::Topic* t = dds_.topic<trajectory_msgs::msg::dds_::JointTrajectory_PubSubType>(topic.c_str());
    reader_ = dds_.reader(t, ros2_default_qos(dds::DataReaderQos(dds::DATAREADER_QOS_DEFAULT), c, kHistoryDepth,
                                                 "trajectory_msgs/msg/JointTrajectory"), nullptr);
    announce(dds_, c, {gid_of(dds_.guid()), node, {gid_of(reader_->guid())}, {}});
  }

  bool take(JointTrajectoryMessage& out) override {
    dds::SampleInfo info;
    while (reader_->take_next_sample(&sample_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      out.stamp = {sample_.header().stamp().sec(), sample_.header().stamp().nanosec()};
      out.frame_id = sample_.header().frame_id();
      out.joint_names = sample_.joint_names();
      out.points.resize(sample_.points().size());
      for (std::size_t i = 0; i < out.points.size(); ++i) {
        const auto& w = sample_.points()[i];
        auto& p = out.points[i];
        copy_vector(w.positions(), p.positions);
        copy_vector(w.velocities(), p.velocities);
        copy_vector(w.accelerations(), p.accelerations);
        copy_vector(w.effort(), p.effort);
        p.time_from_start = from_stamp({w.time_from_start().sec(), w.time_from_start().nanosec()});
      }
      return true;
    }
    return false;
  }

  [[nodiscard]] int matched() const override {
    dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }

 private:
  Participant dds_;
  dds::DataReader* reader_ = nullptr;
  trajectory_msgs::msg::dds_::JointTrajectory_ sample_;
};

TimeNs steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A ROS 2 reader whose listener keeps the newest sample (ros2.hpp, NewestSample): `Wire` the
/// generated type, `convert` the sample into `Message`.
template <class PubSubType, class Wire, class Message, class Base>
class NewestReader : public Base, private dds::DataReaderListener {
 public:
  using Convert = void (*)(const Wire&, Message&);
  NewestReader(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic,
               const char* ros_type, Convert convert)
      : dds_(ros2_participant_config(c), participant_name), convert_(convert) {
    dds::Topic* t = dds_.topic<PubSubType>(topic.c_str());
    reader_ = dds_.reader(t, ros2_default_qos(dds::DataReaderQos(dds::DATAREADER_QOS_DEFAULT), c, Base::kHistoryDepth, ros_type),
                          this);
    announce(dds_, c, {gid_of(dds_.guid()), node, {gid_of(reader_->guid())}, {}});
  }
  ~NewestReader() override { reader_->set_listener(nullptr); }
  NewestReader(const NewestReader&) = delete;
  NewestReader& operator=(const NewestReader&) = delete;

  bool latest(Message& out) noexcept override { return newest_.take(out); }
  [[nodiscard]] int matched() const override { return newest_.matched(); }

 private:
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&wire_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      convert_(wire_, plain_);
      newest_.put(plain_, steady_ns());
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& st) override {
    newest_.set_matched(st.current_count);
  }

  // Declared before the participant, so they outlive it: deleting it stops the listener.
  Wire wire_;
  Message plain_;
  NewestSample<Message> newest_;
  Participant dds_;
  Convert convert_;
  dds::DataReader* reader_ = nullptr;
};

void joint_state_from_wire(const sensor_msgs::msg::dds_::JointState_& w, JointStateMessage& m) {
  m.stamp = {w.header().stamp().sec(), w.header().stamp().nanosec()};
  m.name = w.name();
  copy_vector(w.position(), m.position);
  copy_vector(w.velocity(), m.velocity);
  copy_vector(w.effort(), m.effort);
}

void float64_array_from_wire(const std_msgs::msg::dds_::Float64MultiArray_& w, Float64ArrayMessage& m) {
  copy_vector(w.data(), m.data);
}

using FastDdsJointStateReader = NewestReader<sensor_msgs::msg::dds_::JointState_PubSubType, sensor_msgs::msg::dds_::JointState_,
                                             JointStateMessage, JointStateReader>;
using FastDdsFloat64ArrayReader =
    NewestReader<std_msgs::msg::dds_::Float64MultiArray_PubSubType, std_msgs::msg::dds_::Float64MultiArray_,
                 Float64ArrayMessage, Float64ArrayReader>;

class FastDdsFloat64ArrayWriter final : public Float64ArrayWriter {
 public:
  FastDdsFloat64ArrayWriter(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic)
      : dds_(ros2_participant_config(c), participant_name) {
    dds::Topic* t = dds_.topic<std_msgs::msg::dds_::Float64MultiArray_PubSubType>(topic.c_str());
    writer_ = dds_.writer(t, ros2_default_qos(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT), c, kHistoryDepth,
                                              "std_msgs/msg/Float64MultiArray"));
    announce(dds_, c, {gid_of(dds_.guid()), node, {}, {gid_of(writer_->guid())}});
  }

  void publish(const Vector& data) noexcept override {
    if (static_cast<std::size_t>(data.size()) > kMaxSequence) return;  // refused at creation (the joint count)
    copy_vector(data, sample_.data());
    writer_->write(&sample_);
  }

  [[nodiscard]] int matched() const override {
    dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }

 private:
  Participant dds_;
  dds::DataWriter* writer_ = nullptr;
  std_msgs::msg::dds_::Float64MultiArray_ sample_;
};

}  // namespace

std::unique_ptr<JointStateReader> make_fastdds_joint_state_reader(const DdsConfig& config, const std::string& participant_name,
                                                                  const NodeName& node, const std::string& topic) {
  return std::make_unique<FastDdsJointStateReader>(config, participant_name, node, topic, "sensor_msgs/msg/JointState",
                                                   joint_state_from_wire);
}

std::unique_ptr<Float64ArrayWriter> make_fastdds_float64_array_writer(const DdsConfig& config, const std::string& participant_name,
                                                                      const NodeName& node, const std::string& topic) {
  return std::make_unique<FastDdsFloat64ArrayWriter>(config, participant_name, node, topic);
}

std::unique_ptr<Float64ArrayReader> make_fastdds_float64_array_reader(const DdsConfig& config, const std::string& participant_name,
                                                                      const NodeName& node, const std::string& topic) {
  return std::make_unique<FastDdsFloat64ArrayReader>(config, participant_name, node, topic, "std_msgs/msg/Float64MultiArray",
                                                     float64_array_from_wire);
}

std::unique_ptr<JointStateWriter> make_fastdds_joint_state_writer(const DdsConfig& config, const std::string& participant_name,
                                                                  const NodeName& node,
                                                                  const std::string& topic, std::vector<std::string> joint_names,
                                                                  const MirrorScene& scene) {
  return std::make_unique<FastDdsJointStateWriter>(config, participant_name, node, topic, std::move(joint_names), scene);
}

std::unique_ptr<JointTrajectoryReader> make_fastdds_joint_trajectory_reader(const DdsConfig& config,
                                                                            const std::string& participant_name,
                                                                            const NodeName& node,
                                                                            const std::string& topic) {
  return std::make_unique<FastDdsJointTrajectoryReader>(config, participant_name, node, topic);
}

}  // namespace robosync::transport::ros2
