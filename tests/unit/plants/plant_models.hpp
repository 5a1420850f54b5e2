#pragma once

// The plants every generic plant test runs against (Crocoddyl's factory idea), and seeded random
// states for the property tests.

#include <functional>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "robosync/plants/planar_arm.hpp"

namespace robosync::plants::testing {

struct ModelCase {
  std::string name;
  std::function<PlanarArm()> make;
  friend std::ostream& operator<<(std::ostream& os, const ModelCase& c) { return os << c.name; }
};

/// 2-link vertical arm with generic links (com off-centre, inertias not a rod's, friction, armature).
inline PlanarArm make_two_link_vertical() {
  PlanarLink a;
  a.length = 0.8;
  a.mass = 3.0;
  a.com = 0.3;
  a.inertia = 0.12;
  a.friction = 0.5;
  a.armature = 0.01;
  a.input_gain = 2.0;
  PlanarLink b;
  b.length = 0.6;
  b.mass = 1.5;
  b.com = 0.42;
  b.inertia = 0.05;
  b.friction = 0.3;
  b.armature = 0.004;
  b.input_gain = 1.5;
  return PlanarArm({a, b}, Plane::Vertical, 9.81);
}

/// 5-link vertical arm, all links different.
inline PlanarArm make_five_link_vertical() {
  std::vector<PlanarLink> links;
  const double length[5] = {0.5, 0.45, 0.35, 0.3, 0.2};
  const double mass[5] = {5.0, 3.5, 2.0, 1.2, 0.6};
  const double com[5] = {0.2, 0.25, 0.1, 0.15, 0.2};
  const double inertia[5] = {0.08, 0.05, 0.03, 0.01, 0.002};
  const double friction[5] = {1.0, 0.8, 0.5, 0.3, 0.1};
  const double armature[5] = {0.02, 0.015, 0.0, 0.005, 0.001};
  const double gain[5] = {1.0, 2.0, -1.5, 0.5, 3.0};
  for (int i = 0; i < 5; ++i) {
    PlanarLink l;
    l.length = length[i];
    l.mass = mass[i];
    l.com = com[i];
    l.inertia = inertia[i];
    l.friction = friction[i];
    l.armature = armature[i];
    l.input_gain = gain[i];
    links.push_back(l);
  }
  return PlanarArm(std::move(links), Plane::Vertical, 9.81);
}

/// A single vertical link (a pendulum): the 1×1 fixed-size kernels.
inline PlanarArm make_one_link_vertical() {
  PlanarLink l = PlanarLink::uniform_rod(0.6, 2.5);
  l.friction = 0.4;
  l.armature = 0.01;
  l.input_gain = 2.0;
  return PlanarArm({l}, Plane::Vertical, 9.81);
}

inline std::vector<ModelCase> all_model_cases() {
  return {
      {"TwoLinkVertical", make_two_link_vertical},
      {"SeedCRedundantHorizontal", make_seed_c_redundant_arm},
      {"SeedBScara", make_seed_b_scara},
      {"FiveLinkVertical", make_five_link_vertical},
      {"OneLinkVertical", make_one_link_vertical},
  };
}

inline std::string case_name(const ::testing::TestParamInfo<ModelCase>& info) { return info.param.name; }

/// A copy of the model's links with every friction set to zero (same plane and gravity).
inline PlanarArm without_friction(const PlanarArm& arm, double gravity = 9.81) {
  std::vector<PlanarLink> links = arm.links();
  for (PlanarLink& l : links) l.friction = 0.0;
  return PlanarArm(std::move(links), arm.plane(), gravity);
}

/// Same links in a chosen plane.
inline PlanarArm in_plane(const PlanarArm& arm, Plane plane, double gravity = 9.81) {
  return PlanarArm(arm.links(), plane, gravity);
}

class RandomStates {
 public:
  explicit RandomStates(unsigned seed) : rng_(seed) {}
  Vector angles(int n) { return uniform(n, -3.14159, 3.14159); }
  Vector velocities(int n, double scale = 2.0) { return uniform(n, -scale, scale); }
  Vector uniform(int n, double lo, double hi) {
    std::uniform_real_distribution<double> d(lo, hi);
    Vector v(n);
    for (int i = 0; i < n; ++i) v(i) = d(rng_);
    return v;
  }

 private:
  std::mt19937 rng_;
};

}  // namespace robosync::plants::testing
