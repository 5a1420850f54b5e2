#pragma once

// An agent's ROS 2 mirror: its joint state as sensor_msgs/msg/JointState on
// /<swarm>/<robot>/joint_states, from the control loop (docs/ros2.md). Header-only: only the
// executables that link robosync_transport_dds include it.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "robosync/agent/realtime.hpp"
#include "robosync/agent/swarm_clock.hpp"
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
    return std::unique_ptr<Ros2Mirror>(new Ros2Mirror(
        transport::ros2::make_joint_state_writer(m, dds, "robosync-ros2-" + r.id, transport::ros2::swarm_node(spec.name, r.id),
                                                 transport::ros2::dds_topic(topic),
                                                 spec.ros2_joint_names(robot)),
        topic, spec.ros2_mirror_every(), spec.ros2.realtime_stamp ? 0 : -clock.offset(), expected_samples));
  }

  /// Called at every control step k (counted from the agent's first): publishes every `every`-th.
  /// `source_time` is the state's stamp in swarm time (docs/hosts.md), `tau` the applied
  /// torque. Real-time safe: no allocation here (the writer reuses its sample).
  void step(long k, transport::TimeNs source_time, const swarm::Vector& q, const swarm::Vector& qd, const swarm::Vector& tau) noexcept {
    if (k % every_ != 0) return;
    const transport::TimeNs t0 = agent::steady_now();
    writer_->publish(source_time + stamp_offset_, q, qd, tau);
    if (publish_ns_.size() < publish_ns_.capacity()) publish_ns_.push_back(static_cast<double>(agent::steady_now() - t0));
  }

  /// Outside the run (the agent at rest, waiting for the start): not timed.
  void publish(transport::TimeNs source_time, const swarm::Vector& q, const swarm::Vector& qd, const swarm::Vector& tau) noexcept {
    writer_->publish(source_time + stamp_offset_, q, qd, tau);
  }

  [[nodiscard]] const std::string& topic() const noexcept { return topic_; }
  [[nodiscard]] long every() const noexcept { return every_; }
  [[nodiscard]] int matched() const { return writer_->matched(); }
  /// At the end of the run: the last samples reach their readers before the process exits.
  bool flush(std::chrono::milliseconds timeout) noexcept { return writer_->flush(timeout); }
  /// How long each timed publish took in the control loop [ns] (for the agent's JSON).
  [[nodiscard]] std::vector<double>& publish_ns() noexcept { return publish_ns_; }

 private:
  Ros2Mirror(std::unique_ptr<transport::ros2::JointStateWriter> w, std::string topic, long every,
             transport::TimeNs stamp_offset, std::size_t expected_samples)
      : writer_(std::move(w)), topic_(std::move(topic)), every_(every), stamp_offset_(stamp_offset) {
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
};

}  // namespace robosync::ros2
