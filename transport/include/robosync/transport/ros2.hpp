#pragma once

// Speaking ROS 2 on the wire without ROS 2: the topic and type names ROS 2's DDS layers use
// (rmw_fastrtps, rmw_cyclonedds), and endpoints for the two ROS 2 messages robosync exchanges,
// sensor_msgs/msg/JointState (an agent's mirror) and trajectory_msgs/msg/JointTrajectory (a
// desired trajectory into the coordinator). The wire types are generated from idl/ros2/ at
// build time; no vendor header and no ROS 2 header leaks through here (docs/ros2.md).

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robosync/transport/dds.hpp"
#include "robosync/transport/messages.hpp"

namespace robosync::transport::ros2 {

// The type names rosidl's DDS type supports register: `<package>::msg::dds_::<Message>_`.
inline constexpr const char* kJointStateType = "sensor_msgs::msg::dds_::JointState_";
inline constexpr const char* kJointTrajectoryType = "trajectory_msgs::msg::dds_::JointTrajectory_";
inline constexpr const char* kStringType = "std_msgs::msg::dds_::String_";
inline constexpr const char* kTfMessageType = "tf2_msgs::msg::dds_::TFMessage_";
inline constexpr const char* kFloat64MultiArrayType = "std_msgs::msg::dds_::Float64MultiArray_";
/// tf2's topics: absolute, one for the whole ROS graph (every robot's frames go on them).
inline constexpr const char* kTfTopic = "/tf";
inline constexpr const char* kTfStaticTopic = "/tf_static";

/// robosync name (swarm name, robot id: a letter, then letters, digits, '_' or '-') as a ROS 2
/// name token: '-' becomes '_', nothing else changes.
[[nodiscard]] std::string ros_token(std::string_view robosync_name);
/// Why `token` is not a valid ROS 2 name token (the rules of the ROS 2 design article "Topic and
/// Service names": letters, digits and '_', no leading digit, no repeated '_', no trailing '_');
/// nullopt when it is valid.
[[nodiscard]] std::optional<std::string> token_problem(std::string_view token);
/// The ROS 2 topic of robot `robot`'s mirror: /<swarm>/<robot>/joint_states (mapped tokens).
[[nodiscard]] std::string joint_states_topic(std::string_view swarm, std::string_view robot);
/// The ROS 2 topic of robot `robot`'s URDF: /<swarm>/<robot>/robot_description, where
/// robot_state_publisher in node /<swarm>/<robot> would publish it.
[[nodiscard]] std::string robot_description_topic(std::string_view swarm, std::string_view robot);
/// The ROS 2 topic the coordinator takes a desired trajectory from: /<swarm>/desired_trajectory.
[[nodiscard]] std::string desired_trajectory_topic(std::string_view swarm);
/// The DDS topic of ROS 2 topic `ros_topic` (absolute): "rt" + ros_topic, as every ROS 2 rmw names it.
[[nodiscard]] std::string dds_topic(std::string_view ros_topic);

/// A ROS 2 node as ROS 2's graph holds it: `ros2 node list` prints `ns` + "/" + `name`.
struct NodeName {
  std::string ns;  ///< absolute
  std::string name;
};
/// The node of swarm `swarm`'s participant `participant` (a robot id, or "coordinator"):
/// /<swarm>/<participant>, mapped tokens.
[[nodiscard]] NodeName swarm_node(std::string_view swarm, std::string_view participant);

/// The ROS graph (rmw_dds_common, ros2/design "Node to Participant mapping"): every ROS 2
/// participant says in its USER_DATA which security enclave it is in ("/" without SROS2), and
/// publishes on `ros_discovery_info` (no "rt" prefix: not a ROS topic) the nodes it holds with
/// the GIDs of their readers and writers: a DDS GUID, 12 bytes of prefix then 4 of entity id.
inline constexpr const char* kEnclaveUserData = "enclave=/;";
inline constexpr const char* kDiscoveryInfoTopic = "ros_discovery_info";
inline constexpr const char* kParticipantEntitiesInfoType = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";
using Gid = std::array<std::uint8_t, 16>;
/// The one sample a robosync ROS 2 participant publishes on ros_discovery_info.
struct ParticipantEntities {
  Gid participant{};
  NodeName node;
  std::vector<Gid> readers, writers;
};

/// The configuration of a ROS 2 endpoint's participant: the swarm's domain and transports, no
/// partition (ROS 2 uses none), the enclave in USER_DATA as rmw announces it.
inline DdsConfig ros2_participant_config(DdsConfig c) {
  c.partition.clear();
  c.participant_user_data = kEnclaveUserData;
  return c;
}

/// The RIHS01 type hash ROS 2 Iron and later compute for `type_name` ("sensor_msgs/msg/JointState",
/// any type in idl/ros2/): "RIHS01_" and 64 hex digits. Throws std::invalid_argument for another type.
[[nodiscard]] std::string type_hash(const std::string& type_name);
/// What a ROS 2 endpoint of that type carries in its USER_DATA QoS: "typehash=<hash>;". Humble
/// ignores it; Iron and later show it in the graph (`ros2 topic info -v`).
[[nodiscard]] std::string type_hash_user_data(const std::string& type_name);

/// builtin_interfaces/msg/Time of a nanosecond count (nanosec in [0, 1e9), also for negative
/// times, as Time.msg specifies). Saturates at the int32 range of `sec`.
struct Stamp {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
[[nodiscard]] Stamp to_stamp(TimeNs t) noexcept;
[[nodiscard]] TimeNs from_stamp(Stamp s) noexcept;

/// A rigid transform as geometry_msgs/msg/Transform holds it: translation, then rotation as a
/// unit quaternion (x, y, z, w).
struct Pose {
  double x = 0.0, y = 0.0, z = 0.0;
  double qx = 0.0, qy = 0.0, qz = 0.0, qw = 1.0;
};
/// One frame of a tf tree: `child` in `parent` is at `pose` (tf2's parent → child transform).
struct FrameTransform {
  std::string parent, child;
  Pose pose;
};

/// What a mirror shows of its robot besides the joint state, as robot_state_publisher would
/// (issue 17; docs/ros2.md, "The arms in RViz"): the URDF once on `description_topic`, the fixed
/// frames once on /tf_static (both reliable, transient local, keep last 1: a tool started later
/// still gets them), and the moving frames on /tf with every publish_tf(). Empty: none of these.
struct MirrorScene {
  std::string description_topic;  ///< DDS topic ("rt/..."); empty: no robot_description
  std::string robot_description;  ///< the URDF
  std::vector<FrameTransform> fixed;
  TimeNs fixed_stamp = 0;  ///< the fixed frames' stamp (tf2 holds a static transform for all times)
  /// The moving frames, in publish_tf()'s order: (parent, child).
  std::vector<std::pair<std::string, std::string>> moving;
};

/// Publishes sensor_msgs/msg/JointState on one DDS topic, in the default partition (ROS 2 uses
/// none), with QoS a default ROS 2 subscription matches: reliable, volatile, keep last
/// `kHistoryDepth`, automatic liveliness with an infinite lease, no deadline.
class JointStateWriter {
 public:
  static constexpr int kHistoryDepth = 10;  ///< rmw_qos_profile_default's depth
  virtual ~JointStateWriter() = default;
  /// One sample: header.stamp from `stamp`, name as given at creation, position, velocity and
  /// effort (each the joints' size). noexcept and, once the sizes are set by a first call, free
  /// of allocation in robosync's code (the wire sample's buffers are reused).
  virtual void publish(TimeNs stamp, const Vector& position, const Vector& velocity, const Vector& effort) noexcept = 0;
  /// One tf2_msgs/msg/TFMessage on /tf: poses[i] is the scene's moving[i], stamped `stamp`.
  /// `n` must be the scene's moving.size(); nothing is sent without moving frames. Real-time
  /// safe as publish() is (frame names are set once, at creation).
  virtual void publish_tf(TimeNs stamp, const Pose* poses, std::size_t n) noexcept = 0;
  /// Subscriptions matched now (ROS 2 nodes, bag recorders, plain DDS readers).
  [[nodiscard]] virtual int matched() const = 0;
  /// Waits, at most `timeout`, until every matched reader acknowledged what was written: a
  /// process that exits right after its last write would otherwise take it down with its writer
  /// (a bag would miss the run's last sample). True when all were acknowledged (JointState and /tf).
  virtual bool flush(std::chrono::milliseconds timeout) noexcept = 0;
};

/// One trajectory_msgs/msg/JointTrajectoryPoint. Vectors keep the message's sizes: empty means
/// the field was not given.
struct JointTrajectoryPoint {
  Vector positions, velocities, accelerations, effort;
  TimeNs time_from_start = 0;
};

/// One trajectory_msgs/msg/JointTrajectory as received (not validated: see ros2_trajectory.hpp).
struct JointTrajectoryMessage {
  Stamp stamp;
  std::string frame_id;
  std::vector<std::string> joint_names;
  std::vector<JointTrajectoryPoint> points;
};

/// Receives trajectory_msgs/msg/JointTrajectory on one DDS topic in the default partition;
/// reliable, volatile, keep last `kHistoryDepth` (what a default ROS 2 publisher offers).
class JointTrajectoryReader {
 public:
  static constexpr int kHistoryDepth = 10;
  virtual ~JointTrajectoryReader() = default;
  /// The oldest message not taken yet; false when there is none. Not real-time safe (allocates).
  virtual bool take(JointTrajectoryMessage& out) = 0;
  [[nodiscard]] virtual int matched() const = 0;
};

/// One sensor_msgs/msg/JointState as a driver sent it (not validated: the `ros2_control`
/// hardware maps it by joint name and refuses what does not fit, docs/hardware.md).
struct JointStateMessage {
  Stamp stamp;
  std::vector<std::string> name;
  Vector position, velocity, effort;  ///< the message's sizes (empty: not given)
  /// CLOCK_MONOTONIC when it arrived (taken by the vendor's receive thread).
  TimeNs received = 0;
  /// How many JointState samples had arrived, this one included.
  std::uint64_t count = 0;
};

/// Receives sensor_msgs/msg/JointState on one DDS topic in the default partition, with the QoS a
/// ros2_control joint_state_broadcaster offers (reliable, volatile; keep last `kHistoryDepth`
/// here; a best-effort driver matches too). The vendor's thread keeps only the newest sample.
class JointStateReader {
 public:
  static constexpr int kHistoryDepth = 10;
  virtual ~JointStateReader() = default;
  /// The newest JointState when one arrived since the last call that returned true; false
  /// otherwise. A controller wants the latest measurement, so older ones are skipped (counted
  /// by the gaps in `count`). Once `out` has the message's sizes, copying allocates nothing.
  virtual bool latest(JointStateMessage& out) noexcept = 0;
  [[nodiscard]] virtual int matched() const = 0;
};

/// Publishes std_msgs/msg/Float64MultiArray (an empty layout, `data` one entry per joint) on
/// one DDS topic: what a forward command controller's `~/commands` subscription takes
/// (rmw_qos_profile_default: reliable, volatile, keep last 10).
class Float64ArrayWriter {
 public:
  static constexpr int kHistoryDepth = 10;
  virtual ~Float64ArrayWriter() = default;
  /// noexcept, and free of allocation once the size is set by a first call.
  virtual void publish(const Vector& data) noexcept = 0;
  [[nodiscard]] virtual int matched() const = 0;
};

/// One std_msgs/msg/Float64MultiArray as received (its layout ignored, as forward command
/// controllers ignore it).
struct Float64ArrayMessage {
  Vector data;
  TimeNs received = 0;      ///< CLOCK_MONOTONIC when it arrived
  std::uint64_t count = 0;  ///< how many had arrived, this one included
};

/// Receives std_msgs/msg/Float64MultiArray on one DDS topic (robosync-robot's command input, as
/// a forward command controller's): reliable, volatile, keep last 10; the newest sample kept.
class Float64ArrayReader {
 public:
  static constexpr int kHistoryDepth = 10;
  virtual ~Float64ArrayReader() = default;
  /// The newest message when one arrived since the last call that returned true.
  virtual bool latest(Float64ArrayMessage& out) noexcept = 0;
  [[nodiscard]] virtual int matched() const = 0;
};

/// The newest sample of a listener-fed ROS 2 reader: the vendor's thread puts, the control
/// thread takes it when it is newer than what it took last.
template <class Message>
class NewestSample {
 public:
  /// Vendor thread: `m` with `received` and `count` filled in here.
  void put(Message& m, TimeNs received) {
    std::lock_guard lock(mutex_);
    m.received = received;
    m.count = ++count_;
    newest_ = m;
  }
  bool take(Message& out) noexcept {
    std::lock_guard lock(mutex_);
    if (count_ == taken_) return false;
    taken_ = count_;
    out = newest_;  // same sizes as last time: no allocation
    return true;
  }
  void set_matched(int n) noexcept { matched_.store(n, std::memory_order_relaxed); }
  [[nodiscard]] int matched() const noexcept { return matched_.load(std::memory_order_relaxed); }

 private:
  std::mutex mutex_;
  Message newest_;
  std::uint64_t count_ = 0, taken_ = 0;
  std::atomic<int> matched_{0};
};

}  // namespace robosync::transport::ros2
