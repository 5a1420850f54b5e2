// A robot's URDF made from its plant (urdf.hpp), read back by ROS's own URDF parser (urdfdom, what
// robot_state_publisher and RViz load a robot_description with), for every plant kind: the
// parsed chain carries the plant's lengths, masses, centres of mass, inertias, friction and the
// swarm file's limits, and its forward kinematics (composed from the parsed joints alone) puts
// the tool frame where the plant's end_effector() is.

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "robosync/plants/planar_arm.hpp"
#include "robosync/ros2/tf.hpp"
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

// The frames the mirror publishes (tf.hpp) against the URDF as ROS parses it: every joint of the
// URDF is one transform, fixed ones on /tf_static with the joint's origin, moving ones on /tf
// with the origin turned by q about the joint's axis; composed from world, they put the tool
// where the plant's end effector is, seen from the robot's base pose.
urdf::Rotation rotation(const transport::ros2::Pose& p) {
  urdf::Rotation r;
  r.setFromQuaternion(p.qx, p.qy, p.qz, p.qw);
  return r;
}

void expect_frames_are_the_urdf(const swarm::RobotSpec& r, const swarm::BasePose& base) {
  const auto joint_names = names(r.dof());
  const auto model = urdf::parseURDF(robot_urdf(r, joint_names));
  ASSERT_NE(model, nullptr);
  const auto frames = robot_frames(r, base);
  ASSERT_EQ(frames.fixed.size(), 3U) << "world → base_link, base_link → plane, link<n> → tool";
  EXPECT_EQ(frames.fixed[0].parent, kWorldFrame);
  EXPECT_EQ(frames.fixed[0].child, model->getRoot()->name);
  ASSERT_EQ(frames.moving.size(), static_cast<std::size_t>(r.dof()));
  const plants::PlanarArm arm(r.plant.links, r.plant.plane);
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  swarm::Vector q(arm.dof());
  for (auto& v : q) v = angle(rng);
  std::vector<transport::ros2::Pose> moving(static_cast<std::size_t>(r.dof()));
  joint_poses(r.plant.links, q, moving.data());
  std::map<std::string, std::pair<std::string, transport::ros2::Pose>> parent_of;  // child → (parent, pose)
  for (const auto& f : frames.fixed) parent_of[f.child] = {f.parent, f.pose};
  for (std::size_t i = 0; i < frames.moving.size(); ++i) parent_of[frames.moving[i].second] = {frames.moving[i].first, moving[i]};
  std::vector<urdf::JointSharedPtr> joints;
  for (const auto& [name, j] : model->joints_) joints.push_back(j);
  EXPECT_EQ(parent_of.size(), joints.size() + 1) << "one transform per URDF joint, and the base in world";
  for (const auto& j : joints) {
    ASSERT_EQ(parent_of.count(j->child_link_name), 1U) << j->child_link_name;
    const auto& [parent, pose] = parent_of[j->child_link_name];
    EXPECT_EQ(parent, j->parent_link_name);
    const auto& o = j->parent_to_joint_origin_transform;
    EXPECT_EQ(pose.x, o.position.x) << j->name;
    EXPECT_EQ(pose.y, o.position.y) << j->name;
    EXPECT_EQ(pose.z, o.position.z) << j->name;
    urdf::Rotation expected = o.rotation;
    if (j->type != urdf::Joint::FIXED) {
      std::size_t k = 0;
      while (k < joint_names.size() && joint_names[k] != j->name) ++k;
      ASSERT_LT(k, joint_names.size());
      const double a = q[static_cast<Eigen::Index>(k)];
      urdf::Rotation about;
      about.setFromQuaternion(j->axis.x * std::sin(a / 2), j->axis.y * std::sin(a / 2), j->axis.z * std::sin(a / 2), std::cos(a / 2));
      expected = expected * about;
    }
    EXPECT_NEAR(pose.qx, expected.x, 1e-15) << j->name;
    EXPECT_NEAR(pose.qy, expected.y, 1e-15) << j->name;
    EXPECT_NEAR(pose.qz, expected.z, 1e-15) << j->name;
    EXPECT_NEAR(pose.qw, expected.w, 1e-15) << j->name;
  }
  // world → tool from the published frames alone.
  urdf::Vector3 p(0, 0, 0);
  urdf::Rotation R;
  std::vector<std::string> chain{frame_prefix(r.id) + "tool"};
  while (parent_of.count(chain.back()) != 0) chain.push_back(parent_of[chain.back()].first);
  EXPECT_EQ(chain.back(), kWorldFrame);
  for (auto it = chain.rbegin() + 1; it != chain.rend(); ++it) {
    const auto& pose = parent_of[*it].second;
    const auto o = R * urdf::Vector3(pose.x, pose.y, pose.z);
    p = urdf::Vector3(p.x + o.x, p.y + o.y, p.z + o.z);
    R = R * rotation(pose);
  }
  const auto ee = arm.end_effector(q);
  const bool vertical = r.plant.plane == plants::Plane::Vertical;
  // The end effector in base_link (x along the arm's x; the plane's y is base y, or z when vertical).
  const double bx = ee.x(), by = vertical ? 0.0 : ee.y(), bz = vertical ? ee.y() : 0.0;
  EXPECT_NEAR(p.x, base.x + std::cos(base.yaw) * bx - std::sin(base.yaw) * by, 1e-12);
  EXPECT_NEAR(p.y, base.y + std::sin(base.yaw) * bx + std::cos(base.yaw) * by, 1e-12);
  EXPECT_NEAR(p.z, bz, 1e-12);
}

TEST(Tf, EachPlantsFramesAreItsUrdfsJointsAndPutTheToolWhereThePlantsEndEffectorIs) {
  expect_frames_are_the_urdf(robot("scara1", plants::make_seed_b_scara()), {.x = 1.5, .y = -0.5, .yaw = 0.7});
  expect_frames_are_the_urdf(robot("redundant1", plants::make_seed_c_redundant_arm()), {.x = 0.0, .y = 2.0, .yaw = -2.0});
  std::vector<plants::PlanarLink> links;
  for (int i = 0; i < 6; ++i) links.push_back(plants::PlanarLink::uniform_rod(0.3 - 0.03 * i, 2.0 - 0.2 * i));
  expect_frames_are_the_urdf(robot("six", plants::PlanarArm(links, plants::Plane::Vertical)), {.x = -1.0, .y = 0.25, .yaw = 3.0});
  expect_frames_are_the_urdf(robot("flat", plants::PlanarArm({plants::PlanarLink::uniform_rod(0.3, 1.0)}, plants::Plane::Horizontal)),
                             {});
}

TEST(Tf, ArmsWithoutABaseStandInARowWhereTheyCannotTouch) {
  swarm::SwarmSpec spec;
  spec.robots.push_back(robot("a", plants::make_seed_b_scara()));
  spec.robots.push_back(robot("b", plants::make_seed_c_redundant_arm()));
  spec.robots.push_back(robot("c", plants::make_seed_b_scara()));
  spec.robots[2].base = swarm::BasePose{.x = 4.0, .y = 5.0, .yaw = 1.0};
  double longest = 0.0;
  for (const auto& r : spec.robots) {
    double l = 0.0;
    for (const auto& link : r.plant.links) l += link.length;
    longest = std::max(longest, l);
  }
  const auto a = base_of(spec, 0), b = base_of(spec, 1), c = base_of(spec, 2);
  EXPECT_EQ(a.x, 0.0);
  EXPECT_EQ(a.y, 0.0);
  EXPECT_EQ(b.x, 0.0);
  EXPECT_GE(b.y - a.y, 2.0 * longest) << "two reaches apart: the arms' workspaces do not overlap";
  EXPECT_EQ(c.x, 4.0) << "a base given in the swarm file wins";
  EXPECT_EQ(c.y, 5.0);
  EXPECT_EQ(c.yaw, 1.0);
}

}  // namespace
}  // namespace robosync::ros2
