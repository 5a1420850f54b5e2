// `hardware: ros2_control` on real DDS participants (docs/hardware.md): a driver's
// sensor_msgs/msg/JointState (written by robosync's own JointState writer, as a
// joint_state_broadcaster would) reaches the hardware, which maps it by name and refuses what
// does not fit; its std_msgs/msg/Float64MultiArray commands reach a forward controller's reader.
// Both vendors and across them. DDS domains 210-214.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "robosync/agent/realtime.hpp"
#include "robosync/ros2/ros2_control_hardware.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace robosync::ros2 {
namespace {

using transport::Middleware;
namespace r2 = transport::ros2;

struct Pair {
  const char* name;
  Middleware driver, agent;
};

transport::DdsConfig config(int domain) {
  transport::DdsConfig c;
  c.domain_id = domain;
  return r2::ros2_participant_config(c);
}

/// A driver (JointState out, commands in) and the agent's hardware (joints shoulder, elbow) on `domain`.
class Ros2ControlTest : public ::testing::TestWithParam<Pair> {
 protected:
  void make(int domain, std::vector<std::string> driver_names, double timeout_s = 0.05) {
    const auto c = config(domain);
    const auto node = r2::NodeName{"/test", "driver"};
    driver_ = r2::make_joint_state_writer(GetParam().driver, c, "test-driver", node, "rt/test/joint_states", std::move(driver_names));
    controller_ = r2::make_float64_array_reader(GetParam().driver, c, "test-controller", node, "rt/test/commands");
    hw_ = std::make_unique<Ros2ControlHardware>(
        r2::make_joint_state_reader(GetParam().agent, c, "test-hw", r2::NodeName{"/test", "hw"}, "rt/test/joint_states"),
        r2::make_float64_array_writer(GetParam().agent, c, "test-hw-cmd", r2::NodeName{"/test", "hw"}, "rt/test/commands"),
        std::vector<std::string>{"shoulder", "elbow"}, Eigen::Vector2d(2.0, 0.5), timeout_s, 0.005, 1000, "/test/joint_states");
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while ((driver_->matched() < 1 || hw_->matched_drivers() < 1 || hw_->matched_controllers() < 1 || controller_->matched() < 1) &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_GE(hw_->matched_drivers(), 1) << "the hardware never matched the driver's JointState writer";
    ASSERT_GE(controller_->matched(), 1) << "the controller never matched the hardware's command writer";
  }

  /// Publishes, then reads until the hardware took something new (or 2 s passed).
  agent::Measurement publish_and_read(const Eigen::VectorXd& pos, const Eigen::VectorXd& vel, const Eigen::VectorXd& eff,
                                      transport::TimeNs stamp_offset = 0) {
    const auto before = hw_->stats().received;
    driver_->publish(agent::wall_now() + stamp_offset, pos, vel, eff);
    agent::Measurement m;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    do {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      hw_->read(agent::steady_now(), m);
    } while (hw_->stats().received == before && std::chrono::steady_clock::now() < until);
    return m;
  }

  std::unique_ptr<r2::JointStateWriter> driver_;
  std::unique_ptr<r2::Float64ArrayReader> controller_;
  std::unique_ptr<Ros2ControlHardware> hw_;
};

TEST_P(Ros2ControlTest, JointsAreMatchedByNameWhateverTheDriversOrderAndExtraJoints) {
  make(210 + 0, {"gripper", "elbow", "shoulder"});
  const auto m = publish_and_read(Eigen::Vector3d(9.0, 0.2, 0.1), Eigen::Vector3d(9.0, -2.0, -1.0), Eigen::Vector3d(9.0, 0.5, 0.25));
  ASSERT_EQ(hw_->stats().received, 1U);
  EXPECT_EQ(m.status, agent::MeasurementStatus::Fresh);
  EXPECT_EQ(*m.q, Eigen::Vector2d(0.1, 0.2));   // shoulder, elbow: the hardware's order
  EXPECT_EQ(*m.qd, Eigen::Vector2d(-1.0, -2.0));
  EXPECT_TRUE(hw_->measured());
  EXPECT_EQ(hw_->problem(), "");
  agent::Measurement again;
  hw_->read(agent::steady_now(), again);
  EXPECT_EQ(again.status, agent::MeasurementStatus::Held);  // nothing new, still inside the timeout
}

TEST_P(Ros2ControlTest, AMissingJointIsRefusedAndNothingReachesTheController) {
  make(211, {"shoulder", "wrist"});
  const auto m = publish_and_read(Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(1.0, 2.0), Eigen::VectorXd());
  EXPECT_EQ(hw_->stats().refused[static_cast<int>(JointStateProblem::MissingJoint)], 1U);
  EXPECT_EQ(m.status, agent::MeasurementStatus::Stale);
  EXPECT_FALSE(hw_->measured());
  EXPECT_NE(hw_->problem().find("no valid JointState on /test/joint_states yet"), std::string::npos) << hw_->problem();
  EXPECT_NE(hw_->problem().find("missing_joint 'elbow'"), std::string::npos) << hw_->problem();
}

TEST_P(Ros2ControlTest, ANaNFromTheDriverIsRefusedAndTheLastGoodMeasurementKept) {
  make(212, {"shoulder", "elbow"});
  publish_and_read(Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(0.0, 0.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto m = publish_and_read(Eigen::Vector2d(0.3, nan), Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(0.0, 0.0));
  EXPECT_EQ(hw_->stats().refused[static_cast<int>(JointStateProblem::NonFinite)], 1U);
  EXPECT_EQ(*m.q, Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(m.status, agent::MeasurementStatus::Held);
  EXPECT_EQ(hw_->last_refusal(), JointStateProblem::NonFinite);
  // Efforts count too; a size that does not fit the names is refused as such.
  publish_and_read(Eigen::Vector2d(0.3, 0.4), Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(nan, 0.0));
  EXPECT_EQ(hw_->stats().refused[static_cast<int>(JointStateProblem::NonFinite)], 2U);
  publish_and_read(Eigen::Vector2d(0.3, 0.4), Eigen::Vector3d(1.0, 2.0, 3.0), Eigen::VectorXd());
  EXPECT_EQ(hw_->stats().refused[static_cast<int>(JointStateProblem::SizeMismatch)], 1U);
  // A stamp from the future (another host's clock) is refused too.
  publish_and_read(Eigen::Vector2d(0.3, 0.4), Eigen::Vector2d(1.0, 2.0), Eigen::VectorXd(), 1'000'000'000);
  EXPECT_EQ(hw_->stats().refused[static_cast<int>(JointStateProblem::Future)], 1U);
  agent::Measurement last;
  hw_->read(agent::steady_now(), last);
  EXPECT_EQ(*last.q, Eigen::Vector2d(0.1, 0.2));
}

TEST_P(Ros2ControlTest, AStaleDriverMakesTheMeasurementStaleAfterTheTimeout) {
  make(213, {"shoulder", "elbow"}, 0.02);
  hw_->activate(0);
  auto m = publish_and_read(Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(1.0, 2.0), Eigen::VectorXd());
  EXPECT_NE(m.status, agent::MeasurementStatus::Stale);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  hw_->read(agent::steady_now(), m);
  EXPECT_EQ(m.status, agent::MeasurementStatus::Stale);
  EXPECT_NE(hw_->problem().find("ms old (timeout 20.0 ms)"), std::string::npos) << hw_->problem();
  EXPECT_GE(hw_->stats().stale_steps, 1U);
}

TEST_P(Ros2ControlTest, CommandsAreTheEffortOfTheInputGainAndTheirEchoGivesTheRoundTrip) {
  make(214, {"shoulder", "elbow"});
  hw_->write(0, Eigen::Vector2d(1.0, 1.0));  // inactive: nothing is sent
  hw_->activate(0);
  hw_->write(0, Eigen::Vector2d(1.0, 4.0));
  r2::Float64ArrayMessage got;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!controller_->latest(got) && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(got.count, 1U);
  EXPECT_EQ(got.data, Eigen::Vector2d(2.0, 2.0));  // τ = K u with K = (2, 0.5)
  // A driver reporting the effort it applies closes the loop: the command's round trip.
  publish_and_read(Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(0.0, 0.0), got.data);
  ASSERT_EQ(hw_->stats().round_trip_ns.size(), 1U);
  EXPECT_GT(hw_->stats().round_trip_ns[0], 0.0);
  EXPECT_LT(hw_->stats().round_trip_ns[0], 2e9);
  hw_->deactivate(0);  // one zero command on the way out
  const auto until2 = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!controller_->latest(got) && std::chrono::steady_clock::now() < until2) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(got.data, Eigen::Vector2d::Zero());
}

std::vector<Pair> pairs() {
  std::vector<Pair> p;
  if (transport::middleware_available(Middleware::FastDds)) p.push_back({"FastDds", Middleware::FastDds, Middleware::FastDds});
  if (transport::middleware_available(Middleware::CycloneDds)) {
    p.push_back({"CycloneDds", Middleware::CycloneDds, Middleware::CycloneDds});
  }
  if (p.size() == 2) p.push_back({"FastDdsDriverCycloneAgent", Middleware::FastDds, Middleware::CycloneDds});
  return p;
}

INSTANTIATE_TEST_SUITE_P(Vendors, Ros2ControlTest, ::testing::ValuesIn(pairs()),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace robosync::ros2
