#pragma once

// The coordinator's ROS 2 input (ros2.desired_trajectory): trajectory_msgs/msg/JointTrajectory
// on /<swarm>/desired_trajectory replaces the swarm file's trajectory from its start on
// (docs/ros2.md). Header-only: only the executables that link robosync_transport_dds include it.

#include <spdlog/spdlog.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robosync/agent/realtime.hpp"
#include "robosync/agent/swarm_clock.hpp"
#include "robosync/ros2/ros2_trajectory.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/ros2.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace robosync::ros2 {

class Ros2TrajectoryInput {
 public:
  /// nullptr when the swarm file does not ask for it. `clock`: the coordinator's swarm clock.
  static std::unique_ptr<Ros2TrajectoryInput> create(const swarm::SwarmSpec& spec, transport::Middleware m,
                                                     const transport::DdsConfig& dds, const agent::SwarmClock& clock) {
    if (!spec.ros2.desired_trajectory) return nullptr;
    const std::string topic = transport::ros2::desired_trajectory_topic(spec.name);
    return std::unique_ptr<Ros2TrajectoryInput>(new Ros2TrajectoryInput(
        transport::ros2::make_joint_trajectory_reader(m, dds, "robosync-ros2-coordinator",
                                                     transport::ros2::swarm_node(spec.name, "coordinator"),
                                                     transport::ros2::dds_topic(topic)),
        topic, swarm_joint_names(spec), clock));
  }

  /// The desired sample at swarm instant `now` (`t` seconds into the run): the swarm file's
  /// `fallback` until a JointTrajectory was accepted, the newest accepted one after. A message is
  /// taken at its start (header.stamp; zero: on arrival) from the q_d of that instant, so q_d
  /// never jumps; a newer message replaces a pending one that has not started yet.
  void evaluate(transport::TimeNs now, const control::Trajectory& fallback, double t, control::TrajectorySample& out) {
    if (active_) {
      active_->trajectory->evaluate(transport::to_seconds(now - active_->origin), out);
    } else {
      fallback.evaluate(t, out);
    }
    transport::ros2::JointTrajectoryMessage m;
    while (reader_->take(m)) {
      spdlog::info("coordinator: JointTrajectory on {}: {} points, joints [{}]", topic_, m.points.size(), names(m.joint_names));
      pending_ = std::move(m);
      ++received_;
    }
    if (pending_ && ros2_trajectory_start(*pending_, now, realtime_offset_) <= now) {
      try {
        // From the sample just computed: this instant's q_d is the same either way.
        auto plan = plan_ros2_trajectory(*pending_, joint_names_, out, now, realtime_offset_);
        spdlog::info("coordinator: following the ROS 2 trajectory from t = {:.3f} s: {} points ({} already passed), {:.3f} s",
                     t, plan.points_used, plan.points_skipped, plan.trajectory->duration());
        active_ = std::move(plan);
        ++accepted_;
      } catch (const std::invalid_argument& e) {
        spdlog::warn("coordinator: JointTrajectory refused, the current trajectory goes on: {}", e.what());
        ++refused_;
      }
      pending_.reset();
    }
  }

  [[nodiscard]] const std::string& topic() const noexcept { return topic_; }
  [[nodiscard]] std::size_t received() const noexcept { return received_; }
  [[nodiscard]] std::size_t accepted() const noexcept { return accepted_; }
  [[nodiscard]] std::size_t refused() const noexcept { return refused_; }

 private:
  Ros2TrajectoryInput(std::unique_ptr<transport::ros2::JointTrajectoryReader> r, std::string topic,
                      std::vector<std::string> joint_names, const agent::SwarmClock& clock)
      : reader_(std::move(r)), topic_(std::move(topic)), joint_names_(std::move(joint_names)) {
    // Swarm time is the wall clock (ROS time) up to the clock's slew and a test's injection.
    realtime_offset_ = agent::wall_now() - clock.now();
  }

  /// The names the swarm's desired trajectory goes by: ros2.joint_names, else joint1..n (not a
  /// robot's own robots[i].ros2.joint_names: every robot follows the same q_d).
  static std::vector<std::string> swarm_joint_names(const swarm::SwarmSpec& spec) {
    if (!spec.ros2.joint_names.empty()) return spec.ros2.joint_names;
    std::vector<std::string> v;
    for (int j = 1; j <= spec.dof(); ++j) v.push_back("joint" + std::to_string(j));
    return v;
  }

  static std::string names(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return out;
  }

  std::unique_ptr<transport::ros2::JointTrajectoryReader> reader_;
  std::string topic_;
  std::vector<std::string> joint_names_;
  transport::TimeNs realtime_offset_ = 0;  // CLOCK_REALTIME − swarm time, read once
  std::optional<transport::ros2::JointTrajectoryMessage> pending_;
  std::optional<Ros2TrajectoryPlan> active_;
  std::size_t received_ = 0, accepted_ = 0, refused_ = 0;
};

}  // namespace robosync::ros2
