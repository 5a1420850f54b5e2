// A robot's URDF made from its plant (urdf.hpp), read back by ROS's own URDF parser (urdfdom, what
// robot_state_publisher and RViz load a robot_description with), for every plant kind: the
// parsed chain carries the plant's lengths, masses, centres of mass, inertias, friction and the
// swarm file's limits, and its forward kinematics (composed from the parsed joints alone) puts
// the tool frame where the plant's end_effector() is.

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "robosync/plants/planar_arm.hpp"
#include "robosync/ros2/urdf.hpp"

namespace robosync::ros2 {
namespace {

swarm::RobotSpec robot(const std::string& id, const plants::PlanarArm& arm) {
  swarm::RobotSpec r;
  r.id = id;
  r.plant.plane = arm.plane();
  r.plant.links = arm.links();
  r.q0 = swarm::Vector::Zero(arm.dof());
  return r;
}

std::vector<std::string> names(int n) {
  std::vector<std::string> v;
  for (int i = 1; i <= n; ++i) v.push_back("joint" + std::to_string(i));
  return v;
}

/// The tool frame's position in base_link at q, from the parsed model only: origin, then a
/// rotation about the joint's own axis by its q, joint after joint from the root.
urdf::Vector3 tool_position(const urdf::ModelInterface& model, const std::string& prefix, const swarm::Vector& q,
                            const std::vector<std::string>& joint_names) {
  urdf::Vector3 p(0, 0, 0);
  urdf::Rotation R;  // identity
  std::string link = prefix + "base_link";
  while (true) {
    const auto l = model.getLink(link);
    if (l->child_joints.empty()) break;
    EXPECT_EQ(l->child_joints.size(), 1U) << link << ": a chain";
    const auto& j = *l->child_joints.front();
    const auto o = R * j.parent_to_joint_origin_transform.position;
    p = urdf::Vector3(p.x + o.x, p.y + o.y, p.z + o.z);
    R = R * j.parent_to_joint_origin_transform.rotation;
    if (j.type != urdf::Joint::FIXED) {
      std::size_t k = 0;
      while (k < joint_names.size() && joint_names[k] != j.name) ++k;
      EXPECT_LT(k, joint_names.size()) << j.name;
      const double angle = q[static_cast<Eigen::Index>(k)];
      urdf::Rotation about;  // about the joint's axis (unit): a quaternion
      about.setFromQuaternion(j.axis.x * std::sin(angle / 2), j.axis.y * std::sin(angle / 2), j.axis.z * std::sin(angle / 2),
                              std::cos(angle / 2));
      R = R * about;
    }
    link = j.child_link_name;
  }
  EXPECT_EQ(link, prefix + "tool");
  return p;
}

void expect_urdf_is_the_plant(const swarm::RobotSpec& r, const std::vector<std::string>& joint_names) {
  const std::string xml = robot_urdf(r, joint_names);
  const auto model = urdf::parseURDF(xml);
  ASSERT_NE(model, nullptr) << "urdfdom refused it:\n" << xml;
  const std::string p = frame_prefix(r.id);
  EXPECT_EQ(model->getName(), r.id);
  EXPECT_EQ(model->getRoot()->name, p + "base_link");
  const auto& links = r.plant.links;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const auto link = model->getLink(p + "link" + std::to_string(i + 1));
    ASSERT_NE(link, nullptr);
    ASSERT_NE(link->inertial, nullptr);
    EXPECT_EQ(link->inertial->mass, links[i].mass);
    EXPECT_EQ(link->inertial->origin.position.x, links[i].com);
    EXPECT_EQ(link->inertial->izz, links[i].inertia);
    const auto joint = model->getJoint(joint_names[i]);
    ASSERT_NE(joint, nullptr) << joint_names[i];
    EXPECT_EQ(joint->parent_to_joint_origin_transform.position.x, i == 0 ? 0.0 : links[i - 1].length);
    EXPECT_EQ(joint->axis.z, 1.0);
    ASSERT_NE(joint->dynamics, nullptr);
    EXPECT_EQ(joint->dynamics->damping, links[i].friction);
    const bool limited = r.limits.q_min.size() > k;
    EXPECT_EQ(joint->type, limited ? urdf::Joint::REVOLUTE : urdf::Joint::CONTINUOUS) << joint_names[i];
    if (limited) {
      ASSERT_NE(joint->limits, nullptr);
      EXPECT_EQ(joint->limits->lower, r.limits.q_min[k]);
      EXPECT_EQ(joint->limits->upper, r.limits.q_max[k]);
    }
    if (r.limits.qd_max.size() > k) {
      ASSERT_NE(joint->limits, nullptr);
      EXPECT_EQ(joint->limits->velocity, r.limits.qd_max[k]);
    }
  }
  // The tool frame where the plant's end effector is, at random q: in the plane of motion for a
  // horizontal arm (base x-y), standing in base x-z (z up) for a vertical one.
  const plants::PlanarArm arm(r.plant.links, r.plant.plane);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  for (int trial = 0; trial < 20; ++trial) {
    swarm::Vector q(arm.dof());
    for (auto& v : q) v = angle(rng);
    const auto ee = arm.end_effector(q);
    const auto t = tool_position(*model, p, q, joint_names);
    const bool vertical = r.plant.plane == plants::Plane::Vertical;
    EXPECT_NEAR(t.x, ee.x(), 1e-12);
    EXPECT_NEAR(vertical ? t.z : t.y, ee.y(), 1e-12);
    EXPECT_NEAR(vertical ? t.y : t.z, 0.0, 1e-12);
  }
}

TEST(Urdf, AVerticalTwoLinkArmWithLimitsIsItsPlantAsRosReadsIt) {
  plants::PlanarLink upper{.length = 0.5, .mass = 2.0, .com = 0.25, .inertia = 0.042, .friction = 0.1};
  plants::PlanarLink fore{.length = 0.4, .mass = 1.5, .com = 0.2, .inertia = 0.02, .friction = 0.05};
  auto r = robot("arm1", plants::PlanarArm({upper, fore}, plants::Plane::Vertical));
  r.limits.q_min = swarm::Vector::Constant(2, -2.5);
  r.limits.q_max = swarm::Vector::Constant(2, 2.0);
  r.limits.qd_max = swarm::Vector::Constant(2, 6.0);
  expect_urdf_is_the_plant(r, {"shoulder", "elbow"});
}

TEST(Urdf, AHorizontalArmWithoutLimitsHasContinuousJoints) {
  expect_urdf_is_the_plant(robot("flat", plants::PlanarArm({plants::PlanarLink::uniform_rod(0.3, 1.0),
                                                             plants::PlanarLink::uniform_rod(0.2, 0.5)},
                                                            plants::Plane::Horizontal)),
                           names(2));
}

TEST(Urdf, SeedBsScaraIsItsPlantAsRosReadsIt) { expect_urdf_is_the_plant(robot("scara1", plants::make_seed_b_scara()), names(2)); }

TEST(Urdf, SeedCsRedundantArmIsItsPlantAsRosReadsIt) {
  expect_urdf_is_the_plant(robot("redundant1", plants::make_seed_c_redundant_arm()), names(3));
}

TEST(Urdf, AGenericSixLinkVerticalArmIsItsPlantAsRosReadsIt) {
  std::vector<plants::PlanarLink> links;
  for (int i = 0; i < 6; ++i) links.push_back(plants::PlanarLink::uniform_rod(0.3 - 0.03 * i, 2.0 - 0.2 * i));
  auto r = robot("six", plants::PlanarArm(links, plants::Plane::Vertical));
  r.limits.qd_max = swarm::Vector::Constant(6, 3.0);  // a velocity limit alone: still continuous
  expect_urdf_is_the_plant(r, names(6));
}

TEST(Urdf, FramesOfTwoRobotsNeverMeetAndWrongJointNamesAreRefused) {
  const auto a = robot_urdf(robot("arm1", plants::make_seed_b_scara()), names(2));
  const auto b = robot_urdf(robot("arm2", plants::make_seed_b_scara()), names(2));
  const auto ma = urdf::parseURDF(a), mb = urdf::parseURDF(b);
  ASSERT_TRUE(ma && mb);
  std::vector<urdf::LinkSharedPtr> la, lb;
  ma->getLinks(la);
  mb->getLinks(lb);
  for (const auto& x : la) {
    EXPECT_EQ(x->name.rfind("arm1/", 0), 0U) << x->name;
    for (const auto& y : lb) EXPECT_NE(x->name, y->name);
  }
  EXPECT_THROW((void)robot_urdf(robot("arm1", plants::make_seed_b_scara()), names(3)), std::invalid_argument);
}

TEST(Urdf, NamesThatNeedEscapingStayWellFormed) {
  const auto xml = robot_urdf(robot("a&b", plants::make_seed_b_scara()), {"q<1>", "q\"2\""});
  const auto model = urdf::parseURDF(xml);
  ASSERT_NE(model, nullptr) << xml;
  EXPECT_EQ(model->getName(), "a&b");
  EXPECT_NE(model->getJoint("q<1>"), nullptr);
}

}  // namespace
}  // namespace robosync::ros2
