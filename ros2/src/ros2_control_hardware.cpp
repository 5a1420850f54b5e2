#include "robosync/ros2/ros2_control_hardware.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "robosync/agent/realtime.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace robosync::ros2 {

using transport::TimeNs;

const char* to_string(JointStateProblem p) noexcept {
  switch (p) {
    case JointStateProblem::None: return "none";
    case JointStateProblem::MissingJoint: return "missing_joint";
    case JointStateProblem::SizeMismatch: return "size_mismatch";
    case JointStateProblem::NonFinite: return "nonfinite";
    case JointStateProblem::Future: return "future";
    case JointStateProblem::Older: return "older";
  }
  return "?";
}

JointStateMapping::JointStateMapping(std::vector<std::string> joints) : joints_(std::move(joints)), index_(joints_.size()) {
  if (joints_.empty()) throw std::invalid_argument("a ros2_control hardware needs at least one joint");
}

JointStateProblem JointStateMapping::map(const transport::ros2::JointStateMessage& m, Vector& q, Vector& qd, Vector& tau,
                                         bool& has_effort, int& joint) const noexcept {
  joint = -1;
  const auto names = m.name.size();
  if (static_cast<std::size_t>(m.position.size()) != names || static_cast<std::size_t>(m.velocity.size()) != names) {
    return JointStateProblem::SizeMismatch;
  }
  // A driver may leave effort empty (sensor_msgs/JointState allows it); otherwise one per name.
  if (m.effort.size() != 0 && static_cast<std::size_t>(m.effort.size()) != names) return JointStateProblem::SizeMismatch;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    // Joints are few: a search per joint beats building a map, and allocates nothing.
    std::size_t at = names;
    for (std::size_t i = 0; i < names; ++i) {
      if (m.name[i] == joints_[j]) {
        at = i;
        break;
      }
    }
    if (at == names) {
      joint = static_cast<int>(j);
      return JointStateProblem::MissingJoint;
    }
    index_[j] = at;
  }
  has_effort = m.effort.size() != 0;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(index_[j]);
    if (!std::isfinite(m.position[i]) || !std::isfinite(m.velocity[i]) || (has_effort && !std::isfinite(m.effort[i]))) {
      joint = static_cast<int>(j);
      return JointStateProblem::NonFinite;
    }
  }
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(index_[j]);
    const auto k = static_cast<Eigen::Index>(j);
    q[k] = m.position[i];
    qd[k] = m.velocity[i];
    tau[k] = has_effort ? m.effort[i] : 0.0;
  }
  return JointStateProblem::None;
}

namespace {
/// Commands kept to find the one a measurement echoes: longer than any loop round trip worth the name.
constexpr std::size_t kSentKept = 64;
}  // namespace

Ros2ControlHardware::Ros2ControlHardware(std::unique_ptr<transport::ros2::JointStateReader> reader,
                                         std::unique_ptr<transport::ros2::Float64ArrayWriter> writer,
                                         std::vector<std::string> joints, Vector input_gain, double timeout_s,
                                         double future_tolerance_s, std::size_t expected_steps, std::string joint_states_topic)
    : reader_(std::move(reader)), writer_(std::move(writer)), mapping_(std::move(joints)), gain_(std::move(input_gain)),
      timeout_ns_(transport::from_seconds(timeout_s)), future_ns_(transport::from_seconds(future_tolerance_s)),
      topic_(std::move(joint_states_topic)) {
  const auto n = static_cast<Eigen::Index>(mapping_.joints().size());
  if (gain_.size() != n) throw std::invalid_argument("ros2_control hardware: the input gain has another joint count than the joints");
  for (Vector* v : {&q_, &qd_, &qdd_, &tau_, &mq_, &mqd_, &mtau_, &command_}) v->setZero(n);
  sent_.resize(kSentKept);
  for (auto& s : sent_) s.tau.setZero(n);
  stats_.age_ns.reserve(expected_steps);
  stats_.round_trip_ns.reserve(expected_steps);
  // The message's sizes once, so taking one of the same shape allocates nothing.
  msg_.name.assign(mapping_.joints().size(), std::string(64, ' '));
  msg_.position.setZero(n);
  msg_.velocity.setZero(n);
  msg_.effort.setZero(n);
}

void Ros2ControlHardware::activate(TimeNs) { active_ = true; }

void Ros2ControlHardware::deactivate(TimeNs) noexcept {
  if (!active_) return;
  // One zero command, so a forward controller that holds its last command holds nothing.
  command_.setZero();
  writer_->publish(command_);
  active_ = false;
}

void Ros2ControlHardware::take(TimeNs wall) noexcept {
  fresh_ = false;
  while (reader_->latest(msg_)) {
    ++stats_.received;
    if (msg_.count > last_count_ + 1) stats_.superseded += msg_.count - last_count_ - 1;
    last_count_ = msg_.count;
    const TimeNs stamp = transport::ros2::from_stamp(msg_.stamp);
    bool has_effort = false;
    int joint = -1;
    JointStateProblem p = JointStateProblem::None;
    if (stamp > wall + future_ns_) {
      p = JointStateProblem::Future;
    } else if (has_measurement_ && stamp < stamp_) {
      p = JointStateProblem::Older;
    } else {
      p = mapping_.map(msg_, mq_, mqd_, mtau_, has_effort, joint);
    }
    if (p != JointStateProblem::None) {
      ++stats_.refused[static_cast<int>(p)];
      last_refusal_ = p;
      last_refusal_joint_ = joint;
      continue;
    }
    // q̈ is not in a JointState: the difference of the last two velocities over their stamps.
    if (has_measurement_ && stamp > stamp_) {
      qdd_ = (mqd_ - qd_) / transport::to_seconds(stamp - stamp_);
    }
    q_ = mq_;
    qd_ = mqd_;
    tau_ = mtau_;
    stamp_ = stamp;
    received_ = msg_.received;
    has_measurement_ = true;
    fresh_ = true;
    if (has_effort) {
      // The newest command this effort echoes bit for bit, if the driver reports what it applies.
      for (std::size_t k = 0; k < sent_.size(); ++k) {
        Sent& s = sent_[(sent_head_ + sent_.size() - 1 - k) % sent_.size()];
        if (s.at == 0) break;
        if (s.tau == mtau_) {
          if (!s.matched && stats_.round_trip_ns.size() < stats_.round_trip_ns.capacity()) {
            stats_.round_trip_ns.push_back(static_cast<double>(received_ - s.at));
          }
          s.matched = true;
          break;
        }
      }
    }
  }
}

void Ros2ControlHardware::read(TimeNs, agent::Measurement& m) noexcept {
  const TimeNs wall = agent::wall_now();
  take(wall);
  agent::MeasurementStatus st = agent::MeasurementStatus::Stale;
  if (has_measurement_) {
    last_age_ = wall - stamp_;
    if (last_age_ <= timeout_ns_) st = fresh_ ? agent::MeasurementStatus::Fresh : agent::MeasurementStatus::Held;
  }
  if (active_) {  // the steps' figures; reads before the run (waiting for the start) are not steps
    if (has_measurement_ && stats_.age_ns.size() < stats_.age_ns.capacity()) stats_.age_ns.push_back(static_cast<double>(last_age_));
    switch (st) {
      case agent::MeasurementStatus::Fresh: ++stats_.fresh_steps; break;
      case agent::MeasurementStatus::Held: ++stats_.held_steps; break;
      default: ++stats_.stale_steps; break;
    }
  }
  last_status_ = st;
  m = agent::Measurement{&q_, &qd_, &qdd_, st};
}

void Ros2ControlHardware::write(TimeNs now, const Vector& u) noexcept {
  if (!active_) return;
  command_ = gain_.cwiseProduct(u);
  writer_->publish(command_);
  ++stats_.commands;
  // The time it left, on the clock the arrival of JointStates is stamped with.
  Sent& s = sent_[sent_head_];
  s.tau = command_;
  s.at = agent::steady_now();
  s.matched = false;
  sent_head_ = (sent_head_ + 1) % sent_.size();
  (void)now;
}

std::string Ros2ControlHardware::problem() const {
  if (last_status_ != agent::MeasurementStatus::Stale) return {};
  std::string why;
  if (!has_measurement_) {
    why = fmt::format("no valid JointState on {} yet ({} matched driver(s), {} received)", topic_, reader_->matched(),
                      stats_.received);
  } else {
    why = fmt::format("the measurement from {} is {:.1f} ms old (timeout {:.1f} ms)", topic_, 1e-6 * static_cast<double>(last_age_),
                      1e-6 * static_cast<double>(timeout_ns_));
  }
  if (last_refusal_ != JointStateProblem::None) {
    std::string joint = last_refusal_joint_ >= 0 ? " '" + mapping_.joints()[static_cast<std::size_t>(last_refusal_joint_)] + "'" : "";
    why += fmt::format("; JointStates refused, the last one: {}{}", to_string(last_refusal_), joint);
  }
  return why;
}

std::unique_ptr<agent::Hardware> make_hardware(const swarm::SwarmSpec& spec, int robot, transport::Middleware m,
                                               const transport::DdsConfig& dds, std::size_t expected_steps) {
  const auto& r = spec.robots[static_cast<std::size_t>(robot)];
  auto model = swarm::make_plant(r.plant);
  if (!r.plant.external()) {
    return std::make_unique<agent::SimulatedHardware>(std::move(model), plants::JointState{r.q0, r.qd0}, spec.integration_substeps,
                                                      spec.control_period_s);
  }
  const auto rc = spec.ros2_control(robot);
  const auto cfg = transport::ros2::ros2_participant_config(dds);
  const auto node = transport::ros2::swarm_node(spec.name, r.id + "_hardware");
  auto reader = transport::ros2::make_joint_state_reader(m, cfg, "robosync-hw-" + r.id, node,
                                                         transport::ros2::dds_topic(rc.joint_states));
  auto writer = transport::ros2::make_float64_array_writer(m, cfg, "robosync-hw-cmd-" + r.id, node,
                                                           transport::ros2::dds_topic(rc.commands));
  return std::make_unique<Ros2ControlHardware>(std::move(reader), std::move(writer), rc.joints, model->input_gain(),
                                               rc.measurement_timeout_s, spec.agent.future_tolerance_s, expected_steps,
                                               rc.joint_states);
}

}  // namespace robosync::ros2
