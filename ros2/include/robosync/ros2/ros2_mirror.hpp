#pragma once

// An agent's ROS 2 mirror: its joint state as sensor_msgs/msg/JointState on
// /<swarm>/<robot>/joint_states, from the control loop, and (ros2.tf, the default) what
// robot_state_publisher would add: the arm's URDF on /<swarm>/<robot>/robot_description,
// its fixed frames on /tf_static and its moving ones on /tf with every sample (docs/ros2.md).
// Header-only: only the executables that link robosync_transport_dds include it.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "robosync/agent/realtime.hpp"
#include "robosync/agent/swarm_clock.hpp"
#include "robosync/ros2/tf.hpp"
#include "robosync/ros2/urdf.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/ros2.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace robosync::ros2 {

class Ros2Mirror {
 public:
  /// The mirror of robots[robot] on middleware `m`, or nullptr when that robot does not mirror.
  /// `dds` is the swarm's DDS configuration (its partition is not used: ROS 2 has none).
  /// `expected_samples` sizes the publish-time record once, so step() never allocates.
  /// `clock`: the process's swarm clock, whose time the source times passed to step() are in.
  static std::unique_ptr<Ros2Mirror> create(const swarm::SwarmSpec& spec, int robot, transport::Middleware m,
                                            const transport::DdsConfig& dds, std::size_t expected_samples,
                                            const agent::SwarmClock& clock) {
    if (!spec.ros2_mirror(robot)) return nullptr;
    const auto& r = spec.robots[static_cast<std::size_t>(robot)];
    const std::string topic = transport::ros2::joint_states_topic(spec.name, r.id);
    const transport::TimeNs stamp_offset = spec.ros2.realtime_stamp ? 0 : -clock.offset();
    transport::ros2::MirrorScene scene;
    if (spec.ros2.tf) {
      scene.description_topic = transport::ros2::dds_topic(transport::ros2::robot_description_topic(spec.name, r.id));
      scene.robot_description = robot_urdf(r, spec.ros2_joint_names(robot));
      auto frames = robot_frames(r, base_of(spec, robot));
      scene.fixed = std::move(frames.fixed);
      scene.moving = std::move(frames.moving);
      scene.fixed_stamp = clock.now() + stamp_offset;
    }
    const bool tf = !scene.moving.empty();
    return std::unique_ptr<Ros2Mirror>(new Ros2Mirror(
        transport::ros2::make_joint_state_writer(m, dds, "robosync-ros2-" + r.id, transport::ros2::swarm_node(spec.name, r.id),
                                                 transport::ros2::dds_topic(topic), spec.ros2_joint_names(robot), scene),
        topic, spec.ros2_mirror_every(), stamp_offset, expected_samples, tf ? r.plant.links : std::vector<plants::PlanarLink>{}));
  }

  /// Called at every control step k (counted from the agent's first): publishes every `every`-th.
  /// `source_time` is the state's stamp in swarm time (docs/hosts.md), `tau` the applied
  /// torque. Real-time safe: no allocation here (the writer reuses its sample).
  void step(long k, transport::TimeNs source_time, const swarm::Vector& q, const swarm::Vector& qd, const swarm::Vector& tau) noexcept {
    if (k % every_ != 0) return;
    const transport::TimeNs t0 = agent::steady_now();
    publish(source_time, q, qd, tau);
    if (publish_ns_.size() < publish_ns_.capacity()) publish_ns_.push_back(static_cast<double>(agent::steady_now() - t0));
  }

  /// One sample: the JointState and, with tf, the /tf of the same q and stamp. step() times it;
  /// the agent calls it directly at rest, waiting for the start (not timed).
  void publish(transport::TimeNs source_time, const swarm::Vector& q, const swarm::Vector& qd, const swarm::Vector& tau) noexcept {
    writer_->publish(source_time + stamp_offset_, q, qd, tau);
    if (poses_.empty() || static_cast<std::size_t>(q.size()) != poses_.size()) return;
    joint_poses(links_, q, poses_.data());
    writer_->publish_tf(source_time + stamp_offset_, poses_.data(), poses_.size());
  }

  [[nodiscard]] const std::string& topic() const noexcept { return topic_; }
  [[nodiscard]] long every() const noexcept { return every_; }
  /// Whether /tf goes with every sample (ros2.tf).
  [[nodiscard]] bool tf() const noexcept { return !poses_.empty(); }
  [[nodiscard]] int matched() const { return writer_->matched(); }
  /// At the end of the run: the last samples reach their readers before the process exits.
  bool flush(std::chrono::milliseconds timeout) noexcept { return writer_->flush(timeout); }
  /// How long each timed publish took in the control loop [ns] (for the agent's JSON).
  [[nodiscard]] std::vector<double>& publish_ns() noexcept { return publish_ns_; }

 private:
  Ros2Mirror(std::unique_ptr<transport::ros2::JointStateWriter> w, std::string topic, long every,
             transport::TimeNs stamp_offset, std::size_t expected_samples, std::vector<plants::PlanarLink> links)
      : writer_(std::move(w)), topic_(std::move(topic)), every_(every), stamp_offset_(stamp_offset), links_(std::move(links)),
        poses_(links_.size()) {
    // header.stamp is swarm time by default: ROS time, the hosts' synchronized wall clock, what
    // tf, message_filters and PlotJuggler compare with. `ros2.stamp: monotonic` takes the swarm
    // clock's offset off (read once: the old, single-host stamps).
    publish_ns_.reserve(expected_samples / static_cast<std::size_t>(every_) + 2);
  }

  std::unique_ptr<transport::ros2::JointStateWriter> writer_;
  std::string topic_;
  long every_ = 1;
  transport::TimeNs stamp_offset_ = 0;
  std::vector<double> publish_ns_;
  std::vector<plants::PlanarLink> links_;  // empty: no /tf
  std::vector<transport::ros2::Pose> poses_;  // the /tf sample's numbers, reused
};

}  // namespace robosync::ros2
