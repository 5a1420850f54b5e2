// Every input the ROS 2 trajectory fuzzer ever flagged (tests/fuzz/regressions/ros2_trajectory/)
// and every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include "fuzz/replay.hpp"
#include "fuzz/ros2_trajectory_check.hpp"

namespace robosync::ros2 {
namespace {

TEST(Ros2TrajectoryFuzzRegressions, EveryPastFindingAndSeedIsRefusedOrPlannedWithoutAJumpOrANonFiniteValue) {
  fuzz::replay_all("ros2_trajectory", fuzz::check_ros2_trajectory);
}

}  // namespace
}  // namespace robosync::ros2
