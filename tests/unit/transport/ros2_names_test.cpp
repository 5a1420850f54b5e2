// ROS 2 names and stamps (transport/src/ros2_names.cpp): what ROS 2 tools will see.
#include <gtest/gtest.h>

#include <limits>

#include "robosync/transport/ros2.hpp"

namespace robosync::transport::ros2 {
namespace {

TEST(Ros2Names, DashesBecomeUnderscoresAndNothingElseChanges) {
  EXPECT_EQ(ros_token("two-arms"), "two_arms");
  EXPECT_EQ(ros_token("Arm_3"), "Arm_3");
  EXPECT_EQ(joint_states_topic("mixed-vendor", "arm-1"), "/mixed_vendor/arm_1/joint_states");
  EXPECT_EQ(desired_trajectory_topic("two-arms"), "/two_arms/desired_trajectory");
  EXPECT_EQ(dds_topic("/two_arms/arm1/joint_states"), "rt/two_arms/arm1/joint_states");
}

TEST(Ros2Names, TokensRos2RefusesAreNamedWithTheReason) {
  EXPECT_EQ(token_problem("arm1"), std::nullopt);
  EXPECT_EQ(token_problem("a_b_c"), std::nullopt);
  EXPECT_EQ(token_problem("a__b"), "contains a repeated '_'");
  EXPECT_EQ(token_problem("arm_"), "ends with '_'");
  EXPECT_EQ(token_problem("1arm"), "starts with a digit");
  EXPECT_EQ(token_problem("a-b"), "contains '-'");
  EXPECT_EQ(token_problem(""), "empty");
  // What the mapping of a valid robosync id can still produce:
  EXPECT_NE(token_problem(ros_token("a--b")), std::nullopt);
  EXPECT_NE(token_problem(ros_token("arm-")), std::nullopt);
}

TEST(Ros2Stamps, NanosecondsSplitAsTimeMsgSaysAlsoBelowZero) {
  EXPECT_EQ(to_stamp(1'700'000'000'123'456'789LL).sec, 1'700'000'000);
  EXPECT_EQ(to_stamp(1'700'000'000'123'456'789LL).nanosec, 123'456'789U);
  // Time.msg: -1.7 s is {sec: -2, nanosec: 3e8}.
  EXPECT_EQ(to_stamp(-1'700'000'000LL).sec, -2);
  EXPECT_EQ(to_stamp(-1'700'000'000LL).nanosec, 300'000'000U);
  for (const TimeNs t : {0LL, 1LL, -1LL, 999'999'999LL, -1'000'000'000LL, 123'456'789'012'345LL}) {
    EXPECT_EQ(from_stamp(to_stamp(t)), t) << t;
  }
}

TEST(Ros2Stamps, TimesBeyondTheInt32SecondsSaturate) {
  const Stamp hi = to_stamp(std::numeric_limits<TimeNs>::max());
  EXPECT_EQ(hi.sec, std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(hi.nanosec, 999'999'999U);
  EXPECT_EQ(to_stamp(std::numeric_limits<TimeNs>::min()).sec, std::numeric_limits<std::int32_t>::min());
}

// The hashes rosidl_generator_c writes into the generated headers of ROS 2 Jazzy (e.g.
// builtin_interfaces/msg/detail/time__struct.h, TYPE_VERSION_HASH__INIT), as published in public
// repositories that committed their build output: an independent check of the algorithm and of
// the type descriptions mirrored from idl/ros2/.
TEST(Ros2TypeHash, TheHashesAreThoseRosidlGenerates) {
  EXPECT_EQ(type_hash("builtin_interfaces/msg/Time"), "RIHS01_4c96d2ebfcea42c6d7af451d2259fb4baacc70dd7961707ff8cc63f1c80195bc");
  EXPECT_EQ(type_hash("builtin_interfaces/msg/Duration"),
            "RIHS01_3bf182f9a4e9d893fd68ebf25aa71cc5ddd9a7bbbe5c839da10a2d10ab9d749e");
  EXPECT_EQ(type_hash("std_msgs/msg/Header"), "RIHS01_eccaecc65bbb0752470fcd4f5a182e3f9a687ddbb125d9a9f06997477746cc89");
  EXPECT_EQ(type_hash("trajectory_msgs/msg/JointTrajectoryPoint"),
            "RIHS01_d0f0ed7d161f070451686962f95cb4b6d73d57988b6d99afa03ca622ebf00b89");
  EXPECT_EQ(type_hash("trajectory_msgs/msg/JointTrajectory"),
            "RIHS01_024a6fe92aa675091b8708148b84cdb05ac4453405b5d0b9f82f138fb3280a1b");
  // No generated header of it was found to compare with; same algorithm and descriptions.
  const std::string js = type_hash("sensor_msgs/msg/JointState");
  EXPECT_EQ(js.size(), 7U + 64U);
  EXPECT_EQ(js.rfind("RIHS01_", 0), 0U);
  EXPECT_EQ(type_hash_user_data("sensor_msgs/msg/JointState"), "typehash=" + js + ";");
  EXPECT_THROW((void)type_hash("geometry_msgs/msg/Pose"), std::invalid_argument);
}

}  // namespace
}  // namespace robosync::transport::ros2
