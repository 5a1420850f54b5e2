// ROS 2 endpoints on Cyclone DDS 0.10 (ros2.hpp), with the types idlc generates from idl/ros2/:
// the same topic names, type names, XCDR1, default partition and rmw_qos_profile_default as the
// Fast DDS side (ros2_fastdds.cpp; docs/ros2.md).
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "participant.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "robosync/transport/ros2.hpp"
#include "robosync/transport/ros2_cyclonedds.hpp"
#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "trajectory_msgs/msg/JointTrajectory.h"

namespace robosync::transport::ros2 {

namespace {

using cyclonedds_detail::check;
using cyclonedds_detail::Participant;
using cyclonedds_detail::Qos;

/// rmw_qos_profile_default: reliable (ROS 2's max blocking time 100 ms), volatile, keep last N;
/// USER_DATA the type hash of ROS 2 type `type`, as Iron and later announce it.
void ros2_default_qos(dds_qos_t* q, int depth, const char* type) {
  const std::string user_data = type_hash_user_data(type);
  dds_qset_userdata(q, user_data.data(), user_data.size());
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
}

Gid gid_of(dds_entity_t e) {
  dds_guid_t g{};
  check(dds_get_guid(e, &g), "the GUID of an entity");
  Gid out{};
  std::memcpy(out.data(), g.v, 16);
  return out;
}

/// Announces `e` on ros_discovery_info as rmw_cyclonedds does: reliable, transient local (a ROS 2
/// tool started later reads it too), keep last 1. Once: robosync's nodes never change.
void announce(Participant& dds, const ParticipantEntities& e) {
  const dds_entity_t t = dds.topic(rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, kDiscoveryInfoTopic);
  Qos q;
  ros2_default_qos(q.q, 1, "rmw_dds_common/msg/ParticipantEntitiesInfo");
  dds_qset_durability(q.q, DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t w = dds.writer(t, q.q, kDiscoveryInfoTopic);
  std::vector<rmw_dds_common_msg_dds__Gid_> readers(e.readers.size()), writers(e.writers.size());
  for (std::size_t i = 0; i < e.readers.size(); ++i) std::memcpy(readers[i].data, e.readers[i].data(), 16);
  for (std::size_t i = 0; i < e.writers.size(); ++i) std::memcpy(writers[i].data, e.writers[i].data(), 16);
  rmw_dds_common_msg_dds__NodeEntitiesInfo_ node{};  // bounded strings: char[257], zero-filled
  std::strncpy(node.node_namespace, e.node.ns.c_str(), sizeof node.node_namespace - 1);
  std::strncpy(node.node_name, e.node.name.c_str(), sizeof node.node_name - 1);
  node.reader_gid_seq = {static_cast<std::uint32_t>(readers.size()), static_cast<std::uint32_t>(readers.size()), readers.data(), false};
  node.writer_gid_seq = {static_cast<std::uint32_t>(writers.size()), static_cast<std::uint32_t>(writers.size()), writers.data(), false};
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ sample{};
  std::memcpy(sample.gid.data, e.participant.data(), 16);
  sample.node_entities_info_seq = {1, 1, &node, false};
  check(dds_write(w, &sample), "the ROS graph sample on ros_discovery_info");
}

/// What tf2's broadcasters and robot_state_publisher offer: /tf reliable, volatile, keep last 100
/// (tf2_ros::DynamicBroadcasterQoS); /tf_static and robot_description reliable, transient local,
/// keep last 1 (StaticBroadcasterQoS, robot_state_publisher's description publisher).
void tf_qos(dds_qos_t* q, bool latched, const char* type) {
  ros2_default_qos(q, latched ? 1 : 100, type);
  if (latched) dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
}

void set_pose(geometry_msgs_msg_dds__Transform_& t, const Pose& p) {
  t.translation = {p.x, p.y, p.z};
  t.rotation = {p.qx, p.qy, p.qz, p.qw};
}

/// Points the wire sequence at the vector's storage: dds_write serializes from it, no copy.
dds_sequence_double view(const Vector& v) {
  return {static_cast<std::uint32_t>(v.size()), static_cast<std::uint32_t>(v.size()), const_cast<double*>(v.data()), false};
}

void copy(const dds_sequence_double& in, Vector& out) {
  out.resize(static_cast<Eigen::Index>(in._length));
  for (std::uint32_t i = 0; i < in._length; ++i) out[static_cast<Eigen::Index>(i)] = in._buffer[i];
}

class CycloneJointStateWriter final : public JointStateWriter {
 public:
  CycloneJointStateWriter(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic,
                          std::vector<std::string> names, const MirrorScene& scene)
      : names_(std::move(names)), dds_(ros2_participant_config(c), participant_name) {
    for (auto& n : names_) name_ptrs_.push_back(n.data());
    const dds_entity_t t = dds_.topic(sensor_msgs_msg_dds__JointState__desc, topic.c_str());
    Qos q;
    ros2_default_qos(q.q, kHistoryDepth, "sensor_msgs/msg/JointState");
    writer_ = dds_.writer(t, q.q, topic.c_str());
    std::vector<Gid> writers{gid_of(writer_)};
    show(scene, writers);
    announce(dds_, {gid_of(dds_.entity()), node, {}, writers});
  }

  void publish(TimeNs stamp, const Vector& position, const Vector& velocity, const Vector& effort) noexcept override {
    sensor_msgs_msg_dds__JointState_ w{};
    const Stamp s = to_stamp(stamp);
    w.header.stamp.sec = s.sec;
    w.header.stamp.nanosec = s.nanosec;
    w.header.frame_id = empty_;
    w.name = {static_cast<std::uint32_t>(name_ptrs_.size()), static_cast<std::uint32_t>(name_ptrs_.size()), name_ptrs_.data(), false};
    w.position = view(position);
    w.velocity = view(velocity);
    w.effort = view(effort);
    dds_write(writer_, &w);
  }

  void publish_tf(TimeNs stamp, const Pose* poses, std::size_t n) noexcept override {
    if (tf_ == 0 || n != tf_transforms_.size()) return;
    const Stamp s = to_stamp(stamp);
    for (std::size_t i = 0; i < n; ++i) {
      tf_transforms_[i].header.stamp = {s.sec, s.nanosec};
      set_pose(tf_transforms_[i].transform, poses[i]);
    }
    const tf2_msgs_msg_dds__TFMessage_ m{{static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n), tf_transforms_.data(), false}};
    dds_write(tf_, &m);
  }

  [[nodiscard]] int matched() const override {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer_, &st);
    return static_cast<int>(st.current_count);
  }

  bool flush(std::chrono::milliseconds timeout) noexcept override {
    const bool tf_acked = tf_ == 0 || dds_wait_for_acks(tf_, DDS_MSECS(timeout.count())) == DDS_RETCODE_OK;
    return dds_wait_for_acks(writer_, DDS_MSECS(timeout.count())) == DDS_RETCODE_OK && tf_acked;
  }

 private:
  /// The scene's writers (ros2.hpp, MirrorScene): the latched samples written once here, the
  /// /tf sample's frame names pointed at once so that publish_tf() only fills in numbers.
  void show(const MirrorScene& scene, std::vector<Gid>& writers) {
    for (const auto& f : scene.fixed) frames_.push_back(f.parent), frames_.push_back(f.child);
    for (const auto& [parent, child] : scene.moving) frames_.push_back(parent), frames_.push_back(child);
    auto stamped = [&](std::size_t frame, Stamp s) {
      geometry_msgs_msg_dds__TransformStamped_ t{};
      t.header.stamp = {s.sec, s.nanosec};
      t.header.frame_id = frames_[2 * frame].data();
      t.child_frame_id = frames_[2 * frame + 1].data();
      return t;
    };
    // A writer of ROS 2 type `type` on DDS topic `name`, latched (transient local) or not; its GID joins the node's.
    auto writer = [&](const dds_topic_descriptor_t& desc, const std::string& name, bool latched, const char* type) {
      const dds_entity_t t = dds_.topic(desc, name.c_str());
      Qos q;
      tf_qos(q.q, latched, type);
      const dds_entity_t w = dds_.writer(t, q.q, name.c_str());
      writers.push_back(gid_of(w));
      return w;
    };
    if (!scene.description_topic.empty()) {
      const dds_entity_t w = writer(std_msgs_msg_dds__String__desc, scene.description_topic, true, "std_msgs/msg/String");
      std::string urdf = scene.robot_description;
      const std_msgs_msg_dds__String_ sample{urdf.data()};
      check(dds_write(w, &sample), "robot_description");
    }
    if (!scene.fixed.empty()) {
      const dds_entity_t w = writer(tf2_msgs_msg_dds__TFMessage__desc, dds_topic(kTfStaticTopic), true, "tf2_msgs/msg/TFMessage");
      std::vector<geometry_msgs_msg_dds__TransformStamped_> fixed;
      for (std::size_t i = 0; i < scene.fixed.size(); ++i) {
        fixed.push_back(stamped(i, to_stamp(scene.fixed_stamp)));
        set_pose(fixed.back().transform, scene.fixed[i].pose);
      }
      const tf2_msgs_msg_dds__TFMessage_ m{{static_cast<std::uint32_t>(fixed.size()), static_cast<std::uint32_t>(fixed.size()), fixed.data(), false}};
      check(dds_write(w, &m), "/tf_static");
    }
    if (!scene.moving.empty()) {
      tf_ = writer(tf2_msgs_msg_dds__TFMessage__desc, dds_topic(kTfTopic), false, "tf2_msgs/msg/TFMessage");
      for (std::size_t i = 0; i < scene.moving.size(); ++i) tf_transforms_.push_back(stamped(scene.fixed.size() + i, {}));
    }
  }

  std::vector<std::string> names_;
  std::vector<char*> name_ptrs_;  // into names_, which never changes
  std::vector<std::string> frames_;  // (parent, child) of every transform, fixed first; never changes once built
  std::vector<geometry_msgs_msg_dds__TransformStamped_> tf_transforms_;  // frame ids point into frames_
  char empty_[1] = {'\0'};
  Participant dds_;
  dds_entity_t writer_ = 0;
  dds_entity_t tf_ = 0;
};

class CycloneJointTrajectoryReader final : public JointTrajectoryReader {
 public:
  CycloneJointTrajectoryReader(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic)
      : dds_(ros2_participant_config(c), participant_name) {
    const dds_entity_t t = dds_.topic(trajectory_msgs_msg_dds__JointTrajectory__desc, topic.c_str());
    Qos q;
    ros2_default_qos(q.q, kHistoryDepth, "trajectory_msgs/msg/JointTrajectory");
    reader_ = dds_.reader(t, q.q, nullptr, topic.c_str());
    announce(dds_, {gid_of(dds_.entity()), node, {gid_of(reader_)}, {}});
  }

  bool take(JointTrajectoryMessage& out) override {
    void* buf[1] = {nullptr};
    dds_sample_info_t info[1];
    while (dds_take(reader_, buf, info, 1, 1) > 0) {
      const auto* w = static_cast<const trajectory_msgs_msg_dds__JointTrajectory_*>(buf[0]);
      const bool valid = info[0].valid_data;
      if (valid) {
        out.stamp = {w->header.stamp.sec, w->header.stamp.nanosec};
        out.frame_id = w->header.frame_id != nullptr ? w->header.frame_id : "";
        out.joint_names.assign(w->joint_names._buffer, w->joint_names._buffer + w->joint_names._length);
        out.points.resize(w->points._length);
        for (std::uint32_t i = 0; i < w->points._length; ++i) {
          const auto& p = w->points._buffer[i];
          copy(p.positions, out.points[i].positions);
          copy(p.velocities, out.points[i].velocities);
          copy(p.accelerations, out.points[i].accelerations);
          copy(p.effort, out.points[i].effort);
          out.points[i].time_from_start = from_stamp({p.time_from_start.sec, p.time_from_start.nanosec});
        }
      }
      dds_return_loan(reader_, buf, 1);
      buf[0] = nullptr;
      if (valid) return true;
    }
    return false;
  }

  [[nodiscard]] int matched() const override {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(reader_, &st);
    return static_cast<int>(st.current_count);
  }

 private:
  Participant dds_;
  dds_entity_t reader_ = 0;
};

TimeNs steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A ROS 2 reader whose listener keeps the newest sample (ros2.hpp, NewestSample): `Wire` the
/// type idlc generated, `convert` the sample into `Message`.
template <class Wire, class Message, class Base>
class NewestReader final : public Base {
 public:
  using Convert = void (*)(const Wire&, Message&);
  NewestReader(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic,
               const dds_topic_descriptor_t& desc, const char* ros_type, Convert convert)
      : dds_(ros2_participant_config(c), participant_name), convert_(convert) {
    const dds_entity_t t = dds_.topic(desc, topic.c_str());
    Qos q;
    ros2_default_qos(q.q, Base::kHistoryDepth, ros_type);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, [](dds_entity_t rd, void* arg) {
      auto* self = static_cast<NewestReader*>(arg);
      void* buf[1] = {nullptr};
      dds_sample_info_t info[1];
      while (dds_take(rd, buf, info, 1, 1) > 0) {
        if (info[0].valid_data) {
          self->convert_(*static_cast<const Wire*>(buf[0]), self->plain_);
          self->newest_.put(self->plain_, steady_ns());
        }
        dds_return_loan(rd, buf, 1);
        buf[0] = nullptr;
      }
    });
    dds_lset_subscription_matched(l, [](dds_entity_t, const dds_subscription_matched_status_t st, void* arg) {
      static_cast<NewestReader*>(arg)->newest_.set_matched(static_cast<int>(st.current_count));
    });
    reader_ = dds_.reader(t, q.q, l, topic.c_str());
    announce(dds_, {gid_of(dds_.entity()), node, {gid_of(reader_)}, {}});
  }

  bool latest(Message& out) noexcept override { return newest_.take(out); }
  [[nodiscard]] int matched() const override { return newest_.matched(); }

 private:
  // Declared before the participant, so they outlive it: deleting it waits for the listener.
  Message plain_;
  NewestSample<Message> newest_;
  Participant dds_;
  Convert convert_;
  dds_entity_t reader_ = 0;
};

void joint_state_from_wire(const sensor_msgs_msg_dds__JointState_& w, JointStateMessage& m) {
  m.stamp = {w.header.stamp.sec, w.header.stamp.nanosec};
  m.name.resize(w.name._length);
  for (std::uint32_t i = 0; i < w.name._length; ++i) m.name[i] = w.name._buffer[i] != nullptr ? w.name._buffer[i] : "";
  copy(w.position, m.position);
  copy(w.velocity, m.velocity);
  copy(w.effort, m.effort);
}

void float64_array_from_wire(const std_msgs_msg_dds__Float64MultiArray_& w, Float64ArrayMessage& m) { copy(w.data, m.data); }

class CycloneFloat64ArrayWriter final : public Float64ArrayWriter {
 public:
  CycloneFloat64ArrayWriter(const DdsConfig& c, const std::string& participant_name, const NodeName& node, const std::string& topic)
      : dds_(ros2_participant_config(c), participant_name) {
    const dds_entity_t t = dds_.topic(std_msgs_msg_dds__Float64MultiArray__desc, topic.c_str());
    Qos q;
    ros2_default_qos(q.q, kHistoryDepth, "std_msgs/msg/Float64MultiArray");
    writer_ = dds_.writer(t, q.q, topic.c_str());
    announce(dds_, {gid_of(dds_.entity()), node, {}, {gid_of(writer_)}});
  }

  void publish(const Vector& data) noexcept override {
    std_msgs_msg_dds__Float64MultiArray_ w{};  // an empty layout: dim empty, data_offset 0
    w.data = view(data);
    dds_write(writer_, &w);
  }

  [[nodiscard]] int matched() const override {
    dds_publication_matched_status_t st{};
    dds_get_publication_matched_status(writer_, &st);
    return static_cast<int>(st.current_count);
  }

 private:
  Participant dds_;
  dds_entity_t writer_ = 0;
};

}  // namespace

std::unique_ptr<JointStateReader> make_cyclonedds_joint_state_reader(const DdsConfig& config, const std::string& participant_name,
                                                                     const NodeName& node, const std::string& topic) {
  return std::make_unique<NewestReader<sensor_msgs_msg_dds__JointState_, JointStateMessage, JointStateReader>>(
      config, participant_name, node, topic, sensor_msgs_msg_dds__JointState__desc, "sensor_msgs/msg/JointState",
      joint_state_from_wire);
}

std::unique_ptr<Float64ArrayWriter> make_cyclonedds_float64_array_writer(const DdsConfig& config, const std::string& participant_name,
                                                                         const NodeName& node, const std::string& topic) {
  return std::make_unique<CycloneFloat64ArrayWriter>(config, participant_name, node, topic);
}

std::unique_ptr<Float64ArrayReader> make_cyclonedds_float64_array_reader(const DdsConfig& config, const std::string& participant_name,
                                                                         const NodeName& node, const std::string& topic) {
  return std::make_unique<NewestReader<std_msgs_msg_dds__Float64MultiArray_, Float64ArrayMessage, Float64ArrayReader>>(
      config, participant_name, node, topic, std_msgs_msg_dds__Float64MultiArray__desc, "std_msgs/msg/Float64MultiArray",
      float64_array_from_wire);
}

std::unique_ptr<JointStateWriter> make_cyclonedds_joint_state_writer(const DdsConfig& config, const std::string& participant_name,
                                                                     const NodeName& node,
                                                                     const std::string& topic, std::vector<std::string> joint_names,
                                                                     const MirrorScene& scene) {
  return std::make_unique<CycloneJointStateWriter>(config, participant_name, node, topic, std::move(joint_names), scene);
}

std::unique_ptr<JointTrajectoryReader> make_cyclonedds_joint_trajectory_reader(const DdsConfig& config,
                                                                               const std::string& participant_name,
                                                                               const NodeName& node,
                                                                               const std::string& topic) {
  return std::make_unique<CycloneJointTrajectoryReader>(config, participant_name, node, topic);
}

}  // namespace robosync::transport::ros2
