#include "robosync/ros2/urdf.hpp"

#include <tinyxml2.h>

#include <charconv>
#include <numbers>
#include <stdexcept>

namespace robosync::ros2 {
namespace {

// Shortest text that reads back as the same double: a URDF's lengths are the plant's, bit for bit.
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return {buf, r.ptr};
}

std::string triple(double x, double y, double z) { return number(x) + " " + number(y) + " " + number(z); }

class Urdf {
 public:
  explicit Urdf(const std::string& name) {
    xml_.PushHeader(false, true);
    xml_.OpenElement("robot");
    xml_.PushAttribute("name", name.c_str());
  }

  void link(const std::string& name, const plants::PlanarLink* body) {
    xml_.OpenElement("link");
    xml_.PushAttribute("name", name.c_str());
    if (body != nullptr) {
      xml_.OpenElement("inertial");
      origin(body->com, 0.0, 0.0);
      leaf("mass", {{"value", number(body->mass)}});
      leaf("inertia", {{"ixx", "0"}, {"ixy", "0"}, {"ixz", "0"}, {"iyy", number(body->inertia)}, {"iyz", "0"},
                       {"izz", number(body->inertia)}});
      xml_.CloseElement();
      // A box along the link, so RViz draws the arm (a planar model has no shape of its own).
      xml_.OpenElement("visual");
      origin(body->length / 2.0, 0.0, 0.0);
      xml_.OpenElement("geometry");
      leaf("box", {{"size", triple(body->length, 0.04, 0.04)}});
      xml_.CloseElement();
      xml_.CloseElement();
    }
    xml_.CloseElement();
  }

  struct Joint {
    std::string name, type, parent, child;
    double x = 0.0, roll = 0.0;
    double lower = 0.0, upper = 0.0, velocity = 0.0, damping = 0.0;
    bool limited = false, has_velocity = false;
  };

  void joint(const Joint& j) {
    xml_.OpenElement("joint");
    xml_.PushAttribute("name", j.name.c_str());
    xml_.PushAttribute("type", j.type.c_str());
    leaf("parent", {{"link", j.parent}});
    leaf("child", {{"link", j.child}});
    xml_.OpenElement("origin");
    xml_.PushAttribute("xyz", triple(j.x, 0.0, 0.0).c_str());
    xml_.PushAttribute("rpy", triple(j.roll, 0.0, 0.0).c_str());
    xml_.CloseElement();
    if (j.type != "fixed") {
      leaf("axis", {{"xyz", "0 0 1"}});
      leaf("dynamics", {{"damping", number(j.damping)}, {"friction", "0"}});
      if (j.limited || j.has_velocity) {
        std::vector<std::pair<std::string, std::string>> a{{"effort", "0"}, {"velocity", number(j.has_velocity ? j.velocity : 0.0)}};
        if (j.limited) {
          a.emplace_back("lower", number(j.lower));
          a.emplace_back("upper", number(j.upper));
        }
        leaf("limit", a);
      }
    }
    xml_.CloseElement();
  }

  std::string finish() {
    xml_.CloseElement();
    return xml_.CStr();
  }

 private:
  void origin(double x, double y, double z) { leaf("origin", {{"xyz", triple(x, y, z)}, {"rpy", "0 0 0"}}); }
  void leaf(const char* element, const std::vector<std::pair<std::string, std::string>>& attributes) {
    xml_.OpenElement(element);
    for (const auto& [k, v] : attributes) xml_.PushAttribute(k.c_str(), v.c_str());
    xml_.CloseElement();
  }

  tinyxml2::XMLPrinter xml_;
};

}  // namespace

std::string frame_prefix(const std::string& robot_id) { return robot_id + "/"; }

std::string robot_urdf(const swarm::RobotSpec& robot, const std::vector<std::string>& joint_names) {
  const auto& links = robot.plant.links;
  if (joint_names.size() != links.size()) {
    throw std::invalid_argument("robot '" + robot.id + "': " + std::to_string(joint_names.size()) + " joint names for " +
                                std::to_string(links.size()) + " joints");
  }
  const auto& lim = robot.limits;
  const std::string p = frame_prefix(robot.id);
  Urdf u(robot.id);
  u.link(p + "base_link", nullptr);
  u.link(p + "plane", nullptr);
  const bool vertical = robot.plant.plane == plants::Plane::Vertical;
  u.joint({.name = p + "plane_joint", .type = "fixed", .parent = p + "base_link", .child = p + "plane",
           .roll = vertical ? std::numbers::pi / 2.0 : 0.0});
  std::string parent = p + "plane";
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string child = p + "link" + std::to_string(i + 1);
    u.link(child, &links[i]);
    const auto k = static_cast<Eigen::Index>(i);
    Urdf::Joint j{.name = joint_names[i], .type = "continuous", .parent = parent, .child = child};
    j.x = i == 0 ? 0.0 : links[i - 1].length;
    j.damping = links[i].friction;
    if (lim.q_min.size() > k && lim.q_max.size() > k) {
      j.type = "revolute";
      j.limited = true;
      j.lower = lim.q_min[k];
      j.upper = lim.q_max[k];
    }
    if (lim.qd_max.size() > k) {
      j.has_velocity = true;
      j.velocity = lim.qd_max[k];
    }
    u.joint(j);
    parent = child;
  }
  u.link(p + "tool", nullptr);
  u.joint({.name = p + "tool_joint", .type = "fixed", .parent = parent, .child = p + "tool", .x = links.back().length});
  return u.finish();
}

}  // namespace robosync::ros2
