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

// Known answers from outside: the hashes rosidl_generator_c (ROS 2 Jazzy) wrote into generated
// code that public repositories committed with their build output, the *_EXPECTED_HASH arrays
// of *__description.c:
// - zarev/helmholtz_os @ 405fd77e, install/moveit_task_constructor_msgs/include/
//   moveit_task_constructor_msgs/moveit_task_constructor_msgs/msg/detail/sub_trajectory__description.c:
//   sensor_msgs/msg/JointState, std_msgs/msg/Header, trajectory_msgs/msg/JointTrajectory and
//   JointTrajectoryPoint;
// - orka375/moveit2, install/moveit_msgs/include/moveit_msgs/moveit_msgs/msg/detail/
//   robot_trajectory__description.c: builtin_interfaces/msg/Time and Duration (the same values
//   recur in every generated file that references them).
// An earlier version of this test held values computed by robosync's own code with the wrong
// JSON separators (',' instead of ', '): it checked the code against itself, and the JointState
// hash robosync announced was not ROS 2's.
TEST(Ros2TypeHash, TheHashesAreThoseRosidlGenerates) {
  EXPECT_EQ(type_hash("builtin_interfaces/msg/Time"), "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197");
  EXPECT_EQ(type_hash("builtin_interfaces/msg/Duration"),
            "RIHS01_e8d009f659816f758b75334ee1a9ca5b5c0b859843261f14c7f937349599d93b");
  EXPECT_EQ(type_hash("std_msgs/msg/Header"), "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01");
  EXPECT_EQ(type_hash("sensor_msgs/msg/JointState"),
            "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e");
  EXPECT_EQ(type_hash("trajectory_msgs/msg/JointTrajectoryPoint"),
            "RIHS01_de8907036d8bd45aac6f30cc9044a3d4a329c42cbf719aff7d95a584cfa532d7");
  EXPECT_EQ(type_hash("trajectory_msgs/msg/JointTrajectory"),
            "RIHS01_179b33eba59d676f6d967ac71fe35e7ca2f64b2f3928f4a018cec115e213796e");
  // The ROS graph's types: rmw_dds_common's participant_entities_info__description.c, a Windows
  // build of Jazzy's rosidl_generator_c output found in a public repository ("with input from
  // rmw_dds_common:msg\ParticipantEntitiesInfo.idl"), its own hash and its two EXPECTED_HASHes.
  EXPECT_EQ(type_hash("rmw_dds_common/msg/Gid"), "RIHS01_ab6f21cfbb0a6dbb837161e1110c2051a2850ed9f9c53944d7115d9bcebedf71");
  EXPECT_EQ(type_hash("rmw_dds_common/msg/NodeEntitiesInfo"),
            "RIHS01_8ffef65ee2d088c63b1e8fcd31e800ba9fc8dbe0ee15ca60d1676de5218087a7");
  EXPECT_EQ(type_hash("rmw_dds_common/msg/ParticipantEntitiesInfo"),
            "RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e");
  // robot_description's and /tf's types: the hashes ROS 2 Jazzy's own nodes announced, captured
  // from rmw_zenoh_cpp 0.2.13's liveliness tokens in xblick/xblick @ aa176c56, tests/test_ros.py:
  // demo_nodes_cpp's talker (std_msgs/msg/String on /chatter) and tf2_ros's
  // static_transform_publisher (tf2_msgs/msg/TFMessage on /tf_static); the same TFMessage hash is
  // what `ros2 topic info -v /tf` printed for a robot_state_publisher in another public log.
  EXPECT_EQ(type_hash("std_msgs/msg/String"), "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18");
  EXPECT_EQ(type_hash("tf2_msgs/msg/TFMessage"),
            "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087");
  // The forward command controllers' type: hpmicro/hpm_sdk @ a52d08d1, middleware/microros/kilted/
  // include/std_msgs/std_msgs/msg/detail/float64_multi_array__description.c (rosidl_generator_c
  // output for ROS 2 Kilted): its own hash and the EXPECTED_HASHes of the two types it references.
  EXPECT_EQ(type_hash("std_msgs/msg/Float64MultiArray"),
            "RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f");
  EXPECT_EQ(type_hash("std_msgs/msg/MultiArrayLayout"),
            "RIHS01_4c66e6f78e740ac103a94cf63259f968e48c617e7699e829b63c21a5cb50dac6");
  EXPECT_EQ(type_hash("std_msgs/msg/MultiArrayDimension"),
            "RIHS01_5e773a60a4c7fc8a54985f307c7837aa2994252a126c301957a24e31282c9cbe");
  EXPECT_EQ(type_hash_user_data("sensor_msgs/msg/JointState"), "typehash=" + type_hash("sensor_msgs/msg/JointState") + ";");
  EXPECT_THROW((void)type_hash("geometry_msgs/msg/Pose"), std::invalid_argument);
}

}  // namespace
}  // namespace robosync::transport::ros2
