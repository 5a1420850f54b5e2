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

#include <stdexcept>

#include "participant.hpp"
#include "robosync/transport/ros2.hpp"
#include "robosync/transport/ros2_fastdds.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "sensor_msgs/msg/JointStatePubSubTypes.h"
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

/// The participant's configuration without the swarm's partition: ROS 2 uses none.
DdsConfig without_partition(DdsConfig c) {
  c.partition.clear();
  return c;
}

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
  FastDdsJointStateWriter(const DdsConfig& c, const std::string& participant_name, const std::string& topic,
                          std::vector<std::string> names)
      : dds_(without_partition(c), participant_name) {
    if (names.size() > kMaxSequence) throw std::invalid_argument("a JointState carries at most 100 joints here");
    for (const auto& n : names) {
      if (n.size() > kMaxString) throw std::invalid_argument("joint name '" + n + "' is over 255 characters");
    }
    sample_.name(std::move(names));
    dds::Topic* t = dds_.topic<sensor_msgs::msg::dds_::JointState_PubSubType>(topic.c_str());
    writer_ = dds_.writer(t, ros2_default_qos(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT), c, kHistoryDepth,
                                              "sensor_msgs/msg/JointState"));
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

  [[nodiscard]] int matched() const override {
    dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }

  bool flush(std::chrono::milliseconds timeout) noexcept override {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    const eprosima::fastrtps::Duration_t d(static_cast<std::int32_t>(ns / 1'000'000'000),
                                           static_cast<std::uint32_t>(ns % 1'000'000'000));
    return writer_->wait_for_acknowledgments(d) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

 private:
  Participant dds_;
  dds::DataWriter* writer_ = nullptr;
  sensor_msgs::msg::dds_::JointState_ sample_;
};

class FastDdsJointTrajectoryReader final : public JointTrajectoryReader {
 public:
  FastDdsJointTrajectoryReader(const DdsConfig& c, const std::string& participant_name, const std::string& topic)
      : dds_(without_partition(c), participant_name) {
    dds::Topic* t = dds_.topic<trajectory_msgs::msg::dds_::JointTrajectory_PubSubType>(topic.c_str());
    reader_ = dds_.reader(t, ros2_default_qos(dds::DataReaderQos(dds::DATAREADER_QOS_DEFAULT), c, kHistoryDepth,
                                                 "trajectory_msgs/msg/JointTrajectory"), nullptr);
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

}  // namespace

std::unique_ptr<JointStateWriter> make_fastdds_joint_state_writer(const DdsConfig& config, const std::string& participant_name,
                                                                  const std::string& topic, std::vector<std::string> joint_names) {
  return std::make_unique<FastDdsJointStateWriter>(config, participant_name, topic, std::move(joint_names));
}

std::unique_ptr<JointTrajectoryReader> make_fastdds_joint_trajectory_reader(const DdsConfig& config,
                                                                            const std::string& participant_name,
                                                                            const std::string& topic) {
  return std::make_unique<FastDdsJointTrajectoryReader>(config, participant_name, topic);
}

}  // namespace robosync::transport::ros2
