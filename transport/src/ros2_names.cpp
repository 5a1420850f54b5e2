// ROS 2 names and stamps: no vendor, no ROS 2 (docs/ros2.md, "Names").
#include <algorithm>
#include <cctype>
#include <limits>

#include "robosync/transport/ros2.hpp"

namespace robosync::transport::ros2 {

std::string ros_token(std::string_view robosync_name) {
  std::string out(robosync_name);
  std::replace(out.begin(), out.end(), '-', '_');
  return out;
}

std::optional<std::string> token_problem(std::string_view token) {
  if (token.empty()) return "empty";
  if (std::isdigit(static_cast<unsigned char>(token.front())) != 0) return "starts with a digit";
  for (const char c : token) {
    if (std::isalnum(static_cast<unsigned char>(c)) == 0 && c != '_') return std::string("contains '") + c + "'";
  }
  // rmw itself accepts these, but the ROS 2 naming rules do not and rcl-based tools may refuse them.
  if (token.find("__") != std::string_view::npos) return "contains a repeated '_'";
  if (token.back() == '_') return "ends with '_'";
  return std::nullopt;
}

std::string joint_states_topic(std::string_view swarm, std::string_view robot) {
  return "/" + ros_token(swarm) + "/" + ros_token(robot) + "/joint_states";
}

std::string robot_description_topic(std::string_view swarm, std::string_view robot) {
  return "/" + ros_token(swarm) + "/" + ros_token(robot) + "/robot_description";
}

std::string desired_trajectory_topic(std::string_view swarm) { return "/" + ros_token(swarm) + "/desired_trajectory"; }

std::string dds_topic(std::string_view ros_topic) { return "rt" + std::string(ros_topic); }

NodeName swarm_node(std::string_view swarm, std::string_view participant) {
  return {"/" + ros_token(swarm), ros_token(participant)};
}

Stamp to_stamp(TimeNs t) noexcept {
  constexpr TimeNs kSecond = 1'000'000'000;
  TimeNs sec = t / kSecond;
  TimeNs ns = t % kSecond;
  if (ns < 0) {  // Time.msg: -1.7 s is {sec: -2, nanosec: 3e8}
    ns += kSecond;
    sec -= 1;
  }
  constexpr TimeNs lo = std::numeric_limits<std::int32_t>::min();
  constexpr TimeNs hi = std::numeric_limits<std::int32_t>::max();
  if (sec < lo) return {static_cast<std::int32_t>(lo), 0};
  if (sec > hi) return {static_cast<std::int32_t>(hi), 999'999'999};
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(ns)};
}

TimeNs from_stamp(Stamp s) noexcept { return static_cast<TimeNs>(s.sec) * 1'000'000'000 + static_cast<TimeNs>(s.nanosec); }

}  // namespace robosync::transport::ros2
