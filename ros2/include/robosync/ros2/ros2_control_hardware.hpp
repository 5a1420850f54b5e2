#pragma once

// `hardware: ros2_control` (docs/hardware.md): the agent's arm is a driver it reaches over
// ros2_control's topics, no ROS 2 needed. sensor_msgs/msg/JointState in (a joint_state_broadcaster's
// joint_states), std_msgs/msg/Float64MultiArray out (a forward effort controller's commands),
// on plain DDS with the ROS 2 conventions of docs/ros2.md.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robosync/agent/hardware.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/ros2.hpp"

namespace robosync::ros2 {

using Vector = Eigen::VectorXd;

/// Why a JointState was refused (nothing of it reaches the controller).
enum class JointStateProblem : std::uint8_t {
  None,
  MissingJoint,  ///< a joint of the hardware is not in the message's names
  SizeMismatch,  ///< position or velocity has not one entry per name
  NonFinite,     ///< NaN or Inf in a position, velocity or effort of the hardware's joints
  Future,        ///< stamped further ahead of this host's clock than the tolerance
  Older,         ///< stamped before the measurement already used
};
[[nodiscard]] const char* to_string(JointStateProblem p) noexcept;
/// How many JointStateProblem values there are (None included): the size of a count per reason.
inline constexpr int kJointStateProblems = static_cast<int>(JointStateProblem::Older) + 1;

/// Maps a JointState to the hardware's joints by name, whatever the message's order and
/// whatever other joints it carries. No allocation.
class JointStateMapping {
 public:
  explicit JointStateMapping(std::vector<std::string> joints);
  /// q, q̇ (and τ when the message has efforts: `has_effort`) in the hardware's joint order,
  /// each preallocated to its size. On a problem nothing is written; `joint` says which joint
  /// (of the hardware) it was, -1 when none in particular.
  JointStateProblem map(const transport::ros2::JointStateMessage& m, Vector& q, Vector& qd, Vector& tau, bool& has_effort,
                        int& joint) const noexcept;
  [[nodiscard]] const std::vector<std::string>& joints() const noexcept { return joints_; }

 private:
  std::vector<std::string> joints_;
  mutable std::vector<std::size_t> index_;  // where each joint sits in the message
};

/// What the hardware saw over a run (the agent JSON's `hardware`).
struct Ros2ControlStats {
  std::uint64_t received = 0;    ///< JointStates taken
  std::uint64_t superseded = 0;  ///< arrived but replaced by a newer one before a step took them
  std::uint64_t refused[kJointStateProblems] = {};  ///< by JointStateProblem
  std::uint64_t fresh_steps = 0, held_steps = 0, stale_steps = 0;
  std::uint64_t commands = 0;  ///< Float64MultiArray written
  std::vector<double> age_ns;         ///< measurement age (this host's clock − stamp) at each step that had one
  std::vector<double> round_trip_ns;  ///< command written → the JointState whose effort is that command (arrival)
};

class Ros2ControlHardware final : public agent::Hardware {
 public:
  /// `input_gain`: the plant model's K (τ = K u). `timeout_s`: a measurement older than this is
  /// stale. `future_tolerance_s`: a stamp further ahead than this is refused. `expected_steps`
  /// sizes the age and round-trip records once, so read() and write() never allocate.
  Ros2ControlHardware(std::unique_ptr<transport::ros2::JointStateReader> reader,
                      std::unique_ptr<transport::ros2::Float64ArrayWriter> writer, std::vector<std::string> joints,
                      Vector input_gain, double timeout_s, double future_tolerance_s, std::size_t expected_steps,
                      std::string joint_states_topic);
  [[nodiscard]] int dof() const noexcept override { return static_cast<int>(q_.size()); }
  void activate(transport::TimeNs now) override;
  void deactivate(transport::TimeNs now) noexcept override;
  void read(transport::TimeNs now, agent::Measurement& m) noexcept override;
  void write(transport::TimeNs now, const Vector& u) noexcept override;
  [[nodiscard]] std::string problem() const override;
  [[nodiscard]] const Ros2ControlStats& stats() const noexcept { return stats_; }
  /// Whether a valid measurement has arrived (robosync-agent waits for one before it is ready).
  [[nodiscard]] bool measured() const noexcept { return has_measurement_; }
  [[nodiscard]] int matched_drivers() const { return reader_->matched(); }
  [[nodiscard]] int matched_controllers() const { return writer_->matched(); }
  /// The last refusal (None when none yet) and its joint.
  [[nodiscard]] JointStateProblem last_refusal() const noexcept { return last_refusal_; }

 private:
  void take(transport::TimeNs wall) noexcept;

  std::unique_ptr<transport::ros2::JointStateReader> reader_;
  std::unique_ptr<transport::ros2::Float64ArrayWriter> writer_;
  JointStateMapping mapping_;
  Vector gain_;
  transport::TimeNs timeout_ns_, future_ns_;
  std::string topic_;
  transport::ros2::JointStateMessage msg_;
  Vector q_, qd_, qdd_, tau_;            // the measurement handed to the step
  Vector mq_, mqd_, mtau_;               // a message being mapped
  transport::TimeNs stamp_ = 0;          // of the measurement in use (this host's clock)
  transport::TimeNs received_ = 0;       // its arrival (CLOCK_MONOTONIC)
  bool has_measurement_ = false, fresh_ = false, active_ = false;
  std::uint64_t last_count_ = 0;
  JointStateProblem last_refusal_ = JointStateProblem::None;
  int last_refusal_joint_ = -1;
  agent::MeasurementStatus last_status_ = agent::MeasurementStatus::Stale;
  transport::TimeNs last_age_ = 0;
  // The commands written lately, to find the one a measurement's effort echoes (round trip).
  struct Sent {
    Vector tau;
    transport::TimeNs at = 0;
    bool matched = true;
  };
  std::vector<Sent> sent_;
  std::size_t sent_head_ = 0;
  Vector command_;
  Ros2ControlStats stats_;
};

/// robots[robot]'s hardware as the swarm file says (plant.hardware): the arm simulated in the
/// process (sim), or a driver over ros2_control's topics on middleware `m`.
[[nodiscard]] std::unique_ptr<agent::Hardware> make_hardware(const swarm::SwarmSpec& spec, int robot, transport::Middleware m,
                                                            const transport::DdsConfig& dds, std::size_t expected_steps);

}  // namespace robosync::ros2
