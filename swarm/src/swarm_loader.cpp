// The swarm YAML loader: the one place where untrusted text becomes a SwarmSpec. Every value is
// checked where it is read, so an error can name the file, line and key it came from.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "robosync/swarm/security.hpp"
#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/ros2.hpp"

namespace robosync::swarm {

SwarmFileError::SwarmFileError(std::string file, int line, int column, std::string key, std::string reason)
    : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) + ":" + std::to_string(column) : "") + ": " +
                         (key.empty() ? "" : key + ": ") + reason),
      file_(std::move(file)),
      line_(line),
      key_(std::move(key)),
      reason_(std::move(reason)) {}

bool SwarmSpec::ros2_mirror(int robot) const {
  return robots[static_cast<std::size_t>(robot)].ros2_mirror.value_or(ros2.mirror);
}

std::vector<std::string> SwarmSpec::ros2_joint_names(int robot) const {
  const auto& r = robots[static_cast<std::size_t>(robot)];
  if (!r.ros2_joint_names.empty()) return r.ros2_joint_names;
  if (!ros2.joint_names.empty()) return ros2.joint_names;
  std::vector<std::string> names;  // ROS 2's usual default (joint_state_publisher, MoveIt setups)
  for (int j = 1; j <= r.dof(); ++j) names.push_back("joint" + std::to_string(j));
  return names;
}

Ros2ControlSpec SwarmSpec::ros2_control(int robot) const {
  const auto& r = robots[static_cast<std::size_t>(robot)];
  Ros2ControlSpec o = r.plant.ros2_control;
  const std::string ns = "/" + transport::ros2::ros_token(r.id);
  if (o.joint_states.empty()) o.joint_states = ns + "/joint_states";
  if (o.commands.empty()) o.commands = ns + "/forward_effort_controller/commands";
  if (o.joints.empty()) o.joints = ros2_joint_names(robot);
  return o;
}

double SwarmSpec::sim_measurement_delay_s(int robot) const {
  const auto& p = robots[static_cast<std::size_t>(robot)].plant;
  if (!p.external()) return 0.0;
  return p.ros2_control.measurement_delay_s < 0.0 ? control_period_s : p.ros2_control.measurement_delay_s;
}

long SwarmSpec::ros2_mirror_every() const {
  if (ros2.period_s <= 0.0) return 1;
  return std::max(1L, std::lround(ros2.period_s / control_period_s));
}

long SwarmSpec::desired_every() const {
  if (runtime.desired_period_s <= 0.0) return 1;
  return std::max(1L, std::lround(runtime.desired_period_s / control_period_s));
}

long SwarmSpec::state_every() const {
  if (runtime.state_period_s <= 0.0) return 1;
  return std::max(1L, std::lround(runtime.state_period_s / control_period_s));
}

int SwarmSpec::index_of(const std::string& id) const {
  for (std::size_t i = 0; i < robots.size(); ++i) {
    if (robots[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string fmt_double(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Reads typed values out of YAML nodes and turns every problem into a SwarmFileError.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& key, const std::string& reason) const {
    const YAML::Mark m = at.Mark();
    throw SwarmFileError(file_, m.is_null() ? 0 : m.line + 1, m.is_null() ? 0 : m.column + 1, key, reason);
  }

  void expect_map(const YAML::Node& n, const std::string& key) const {
    if (!n.IsMap()) fail(n, key, "expected a mapping (key: value pairs)");
  }

  /// Refuses keys not in `allowed`: a misspelt key must not silently fall back to a default.
  void only_keys(const YAML::Node& map, const std::string& key, const std::vector<std::string>& allowed) const {
    expect_map(map, key);
    for (const auto& kv : map) {
      // A list or mapping as a key (`{length: 0.5, [0.1, 0.2]}`) has no name: as<std::string>
      // would throw yaml-cpp's own exception, with no file or key (found by fuzz_swarm_loader).
      if (!kv.first.IsScalar()) fail(kv.first, key, "a key must be a plain name, not a list or mapping");
      const auto name = kv.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        fail(kv.first, child(key, name), "unknown key (allowed here: " + join(allowed) + ")");
      }
    }
  }

  [[nodiscard]] static std::string child(const std::string& key, const std::string& name) {
    return key.empty() ? name : key + "." + name;
  }

  [[nodiscard]] YAML::Node required(const YAML::Node& map, const std::string& key, const std::string& name) const {
    YAML::Node n = map[name];
    if (!n.IsDefined() || n.IsNull()) fail(map, child(key, name), "missing required key");
    return n;
  }

  [[nodiscard]] double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, key, "expected a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  [[nodiscard]] double number(const YAML::Node& n, const std::string& key, double lo, double hi, bool lo_open = false) const {
    const double v = number(n, key);
    if (v < lo || v > hi || (lo_open && v == lo)) {
      fail(n, key, fmt_double(v) + " is out of range: expected " + (lo_open ? "(" : "[") + fmt_double(lo) + ", " +
                       fmt_double(hi) + "]");
    }
    return v;
  }

  [[nodiscard]] double number_or(const YAML::Node& map, const std::string& key, const std::string& name, double dflt,
                                 double lo, double hi, bool lo_open = false) const {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) return dflt;
    return number(n, child(key, name), lo, hi, lo_open);
  }

  [[nodiscard]] long integer(const YAML::Node& n, const std::string& key, long lo, long hi) const {
    if (!n.IsScalar()) fail(n, key, "expected a whole number");
    long v = 0;
    try {
      v = n.as<long>();
    } catch (const YAML::Exception&) {
      fail(n, key, "expected a whole number, got '" + n.Scalar() + "'");
    }
    if (v < lo || v > hi) {
      fail(n, key, std::to_string(v) + " is out of range: expected [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
  }

  [[nodiscard]] bool boolean(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected true or false");
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(n, key, "expected true or false, got '" + n.Scalar() + "'");
    }
  }

  [[nodiscard]] std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expected a string");
    return n.Scalar();
  }

  [[nodiscard]] std::string choice(const YAML::Node& n, const std::string& key, const std::vector<std::string>& options) const {
    const auto v = text(n, key);
    if (std::find(options.begin(), options.end(), v) == options.end()) {
      fail(n, key, "'" + v + "' is not one of: " + join(options));
    }
    return v;
  }

  /// A list of `size` numbers, or one number broadcast to all (when `broadcast`). size < 0: any
  /// non-empty length.
  [[nodiscard]] Vector vector(const YAML::Node& n, const std::string& key, int size, bool broadcast = false,
                              const char* per = "joint") const {
    if (n.IsScalar() && broadcast && size > 0) {
      return Vector::Constant(size, number(n, key));
    }
    if (!n.IsSequence()) {
      fail(n, key, size > 0 ? "expected a list of " + std::to_string(size) + " numbers" +
                                  (broadcast ? " (or one number for all)" : "")
                            : "expected a list of numbers");
    }
    if (size >= 0 && static_cast<int>(n.size()) != size) {
      fail(n, key, "expected " + std::to_string(size) + " numbers (one per " + per + "), got " + std::to_string(n.size()));
    }
    if (n.size() == 0) fail(n, key, "expected a non-empty list of numbers");
    Vector v(static_cast<Eigen::Index>(n.size()));
    for (std::size_t i = 0; i < n.size(); ++i) {
      v[static_cast<Eigen::Index>(i)] = number(n[i], key + "[" + std::to_string(i) + "]");
    }
    return v;
  }

  /// Runs `build`, turning an std::invalid_argument from a constructor into an error at `at`.
  template <class F>
  void check(const YAML::Node& at, const std::string& key, F&& build) const {
    try {
      build();
    } catch (const std::invalid_argument& e) {
      fail(at, key, e.what());
    }
  }

 private:
  std::string file_;
};

PlantSpec read_plant(const Reader& r, const YAML::Node& n, const std::string& key) {
  r.only_keys(n, key, {"type", "plane", "gravity", "links", "hardware", "robot_process", "ros2_control"});
  PlantSpec p;
  p.type = r.choice(r.required(n, key, "type"), key + ".type", {"planar", "seed_b_scara", "seed_c_redundant"});
  if (p.type != "planar") {
    for (const char* k : {"plane", "gravity", "links"}) {
      if (n[k].IsDefined()) r.fail(n[k], key + "." + k, "fixed by type '" + p.type + "': remove it or use type: planar");
    }
    const plants::PlanarArm arm = p.type == "seed_b_scara" ? plants::make_seed_b_scara() : plants::make_seed_c_redundant_arm();
    p.plane = arm.plane();
    p.links = arm.links();
    return p;
  }
  p.plane = r.choice(r.required(n, key, "plane"), key + ".plane", {"horizontal", "vertical"}) == "vertical"
                ? plants::Plane::Vertical
                : plants::Plane::Horizontal;
  p.gravity = r.number_or(n, key, "gravity", 9.81, 0.0, 1e3);
  const YAML::Node links = r.required(n, key, "links");
  if (!links.IsSequence() || links.size() == 0) r.fail(links, key + ".links", "expected a non-empty list of links");
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string lk = key + ".links[" + std::to_string(i) + "]";
    const YAML::Node l = links[i];
    r.only_keys(l, lk, {"length", "mass", "com", "inertia", "friction", "armature", "input_gain"});
    plants::PlanarLink link;
    link.length = r.number(r.required(l, lk, "length"), lk + ".length", 0.0, 1e3, true);
    link.mass = r.number(r.required(l, lk, "mass"), lk + ".mass", 0.0, 1e6, true);
    // Uniform rod unless told otherwise: the common case needs only length and mass.
    link.com = r.number_or(l, lk, "com", link.length / 2, 0.0, link.length);
    link.inertia = r.number_or(l, lk, "inertia", link.mass * link.length * link.length / 12.0, 0.0, 1e6);
    link.friction = r.number_or(l, lk, "friction", 0.0, 0.0, 1e6);
    link.armature = r.number_or(l, lk, "armature", 0.0, 0.0, 1e6);
    link.input_gain = r.number_or(l, lk, "input_gain", 1.0, 0.0, 1e6, true);
    p.links.push_back(link);
  }
  r.check(n, key, [&] { (void)plants::PlanarArm(p.links, p.plane, p.gravity); });
  return p;
}

std::vector<std::string> read_joint_names(const Reader& r, const YAML::Node& n, const std::string& key, int dof);

/// An absolute ROS 2 topic name: '/', then tokens ROS 2 accepts, separated by '/'.
std::string read_ros_topic(const Reader& r, const YAML::Node& n, const std::string& key) {
  const std::string topic = r.text(n, key);
  if (topic.size() < 2 || topic.front() != '/') r.fail(n, key, "'" + topic + "' is not an absolute ROS 2 topic (/...)");
  std::size_t from = 1;
  while (from <= topic.size()) {
    const std::size_t to = std::min(topic.find('/', from), topic.size());
    if (const auto why = transport::ros2::token_problem(topic.substr(from, to - from))) {
      r.fail(n, key, "'" + topic + "': '" + topic.substr(from, to - from) + "' " + *why + " (ROS 2 refuses it)");
    }
    from = to + 1;
  }
  return topic;
}

/// `plant.hardware`, `plant.robot_process` and `plant.ros2_control` (docs/hardware.md), once the
/// model's joint count is known.
void read_hardware(const Reader& r, const YAML::Node& n, const std::string& key, int dof, double control_period_s, PlantSpec& p) {
  if (n["hardware"].IsDefined()) p.hardware = r.choice(n["hardware"], key + ".hardware", {"sim", "ros2_control"});
  const YAML::Node rc = n["ros2_control"];
  if (!p.external()) {
    if (rc.IsDefined()) r.fail(rc, key + ".ros2_control", "only for hardware: ros2_control (this plant's hardware is sim)");
    if (n["robot_process"].IsDefined()) {
      r.fail(n["robot_process"], key + ".robot_process", "only for hardware: ros2_control (a sim arm lives in its agent)");
    }
    return;
  }
  if (n["robot_process"].IsDefined()) p.robot_process = r.boolean(n["robot_process"], key + ".robot_process");
  if (!rc.IsDefined()) return;
  const std::string k = key + ".ros2_control";
  r.only_keys(rc, k, {"joint_states", "commands", "joints", "command_interface", "measurement_timeout", "measurement_delay",
                      "command_timeout"});
  auto& o = p.ros2_control;
  if (rc["joint_states"].IsDefined()) o.joint_states = read_ros_topic(r, rc["joint_states"], k + ".joint_states");
  if (rc["commands"].IsDefined()) o.commands = read_ros_topic(r, rc["commands"], k + ".commands");
  if (!o.joint_states.empty() && o.joint_states == o.commands) r.fail(rc["commands"], k + ".commands", "the same topic as joint_states");
  if (rc["joints"].IsDefined()) {
    const YAML::Node j = rc["joints"];
    if (j.IsSequence() && static_cast<int>(j.size()) != dof) {
      r.fail(j, k + ".joints", "the hardware has " + std::to_string(j.size()) + " joints but the plant model has " +
                                   std::to_string(dof) + ": model and hardware must agree on the joint count");
    }
    o.joints = read_joint_names(r, j, k + ".joints", dof);
  }
  if (rc["command_interface"].IsDefined()) {
    const YAML::Node ci = rc["command_interface"];
    o.command_interface = r.text(ci, k + ".command_interface");
    if (o.command_interface != "effort") {
      r.fail(ci, k + ".command_interface", "'" + o.command_interface + "': robosync's controllers compute joint effort (τ = K u); "
                                            "use a forward effort controller (position and velocity interfaces need the "
                                            "driver's own inner loop, which robosync does not model)");
    }
  }
  o.measurement_timeout_s = r.number_or(rc, k, "measurement_timeout", o.measurement_timeout_s, 0.0, 10.0, true);
  if (o.measurement_timeout_s < 2.0 * control_period_s) {
    r.fail(rc["measurement_timeout"], k + ".measurement_timeout",
           fmt_double(o.measurement_timeout_s) + " s is under two control periods (" + fmt_double(2.0 * control_period_s) +
               " s): a driver's ordinary jitter would trip the safe stop");
  }
  o.measurement_delay_s = r.number_or(rc, k, "measurement_delay", o.measurement_delay_s, 0.0, 10.0);
  o.command_timeout_s = r.number_or(rc, k, "command_timeout", o.command_timeout_s, 0.0, 3600.0, true);
}

/// Seed B's sliding-mode controller: every key optional, the seed's values by default. Each value
/// is checked on its own against the controller's rules, so the error points at its key.
void read_sliding_mode(const Reader& r, const YAML::Node& n, const std::string& key, int dof, ControllerSpec& c) {
  if (dof != 2) {
    r.fail(n["type"], key + ".type", "sliding_mode is seed B's 2-DOF SCARA controller; the plant has " + std::to_string(dof) + " joints");
  }
  using control::SlidingModeOptions;
  using control::Vector2;
  const std::pair<const char*, Vector2 SlidingModeOptions::*> per_link[] = {
      {"c", &SlidingModeOptions::c},
      {"alpha", &SlidingModeOptions::alpha},
      {"beta", &SlidingModeOptions::beta},
      {"gamma", &SlidingModeOptions::gamma},
      {"m1_toward", &SlidingModeOptions::m1_toward},
      {"m1_away", &SlidingModeOptions::m1_away},
      {"m21", &SlidingModeOptions::m21},
      {"kp", &SlidingModeOptions::kp},
      {"kv", &SlidingModeOptions::kv},
      {"ki", &SlidingModeOptions::ki},
      {"dead_band_width", &SlidingModeOptions::dead_band_width},
      {"dead_band_gain", &SlidingModeOptions::dead_band_gain},
      {"inertia", &SlidingModeOptions::inertia},
      {"friction", &SlidingModeOptions::friction},
      {"input_gain", &SlidingModeOptions::input_gain},
  };
  std::vector<std::string> allowed{"type", "epsilon", "hierarchy_kp", "latch_handover", "feed_forward_switch"};
  for (const auto& [name, _] : per_link) allowed.emplace_back(name);
  r.only_keys(n, key, allowed);
  SlidingModeOptions& o = c.sliding;
  auto checked = [&](const YAML::Node& at, const std::string& k, auto&& set) {
    SlidingModeOptions alone;  // the defaults are valid, so a failure is this key's
    set(alone);
    r.check(at, k, [&] { control::validate(alone); });
    set(o);
  };
  for (const auto& [name, member] : per_link) {
    const YAML::Node v = n[name];
    if (!v.IsDefined()) continue;
    const Vector x = r.vector(v, key + "." + name, 2, true);
    checked(v, key + "." + name, [&, member = member](SlidingModeOptions& t) { t.*member = Vector2(x[0], x[1]); });
  }
  for (const auto& [name, member] : {std::pair{"epsilon", &SlidingModeOptions::epsilon},
                                     std::pair{"hierarchy_kp", &SlidingModeOptions::hierarchy_kp}}) {
    const YAML::Node v = n[name];
    if (!v.IsDefined()) continue;
    const double x = r.number(v, key + "." + name);
    checked(v, key + "." + name, [&, member = member](SlidingModeOptions& t) { t.*member = x; });
  }
  if (n["latch_handover"].IsDefined()) o.latch_handover = r.boolean(n["latch_handover"], key + ".latch_handover");
  // What beta and gamma switch on (docs/scara-sliding-mode.md, 2.1); their allowed signs depend
  // on it, so the combination is checked once all keys are read.
  if (const YAML::Node v = n["feed_forward_switch"]; v.IsDefined()) {
    const auto sw = r.choice(v, key + ".feed_forward_switch", {"error_rate", "reference", "constant"});
    o.feed_forward_switch = sw == "reference"  ? control::FeedForwardSwitch::Reference
                            : sw == "constant" ? control::FeedForwardSwitch::Constant
                                               : control::FeedForwardSwitch::ErrorRate;
    r.check(v, key + ".feed_forward_switch", [&] { control::validate(o); });
  }
}

/// Seed C's optimal torque controller (task space). Every key but the type optional; each value
/// is checked against the controller's rule where it is read, so the error names its key.
void read_optimal_torque(const Reader& r, const YAML::Node& n, const std::string& key, int dof, ControllerSpec& c) {
  r.only_keys(n, key, {"type", "kp", "kv", "tau_max", "null_space", "pseudo_inverse", "singular_ratio"});
  auto& o = c.optimal;
  auto positive = [&](const char* name, int size, const char* per) -> std::optional<Vector> {
    const YAML::Node v = n[name];
    if (!v.IsDefined()) return std::nullopt;
    const Vector x = r.vector(v, key + "." + name, size, true, per);
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      if (x[j] <= 0.0) {
        r.fail(v, key + "." + name, std::string(per) + " " + std::to_string(j + 1) + " has " + fmt_double(x[j]) + " (need > 0)");
      }
    }
    return x;
  };
  if (const auto kp = positive("kp", 2, "task coordinate")) o.kp = control::Vector2((*kp)[0], (*kp)[1]);
  if (const auto kv = positive("kv", 2, "task coordinate")) o.kv = control::Vector2((*kv)[0], (*kv)[1]);
  if (const auto tau = positive("tau_max", dof, "joint")) o.tau_max = *tau;
  if (const YAML::Node ns = n["null_space"]; ns.IsDefined()) {
    const std::string nk = key + ".null_space";
    r.only_keys(ns, nk, {"ks0", "ks1", "k0"});
    control::NullSpaceSchedule sched;
    sched.ks0 = r.number_or(ns, nk, "ks0", sched.ks0, 0.0, 1e9);
    sched.ks1 = r.number_or(ns, nk, "ks1", sched.ks1, 0.0, 1e9);
    sched.k0 = r.number_or(ns, nk, "k0", sched.k0, 0.0, 1e9);
    if (sched.ks1 <= sched.ks0) {
      r.fail(ns, nk, "ks1 = " + fmt_double(sched.ks1) + " must exceed ks0 = " + fmt_double(sched.ks0) + " (eq. 28 ramps k_n between them)");
    }
    o.null_space = sched;
  }
  if (n["pseudo_inverse"].IsDefined()) {
    o.pinv.kind = r.choice(n["pseudo_inverse"], key + ".pseudo_inverse", {"damped", "moore_penrose"}) == "damped"
                      ? control::PseudoInverseKind::DampedLeastSquares
                      : control::PseudoInverseKind::MoorePenrose;
  }
  o.pinv.singular_ratio = r.number_or(n, key, "singular_ratio", o.pinv.singular_ratio, 0.0, 1.0, true);
  if (o.pinv.singular_ratio >= 1.0) r.fail(n["singular_ratio"], key + ".singular_ratio", "must be < 1 (it is ε / σ_max)");
}

ControllerSpec read_controller(const Reader& r, const YAML::Node& n, const std::string& key, int dof,
                               control::CouplingSpace space) {
  r.expect_map(n, key);
  ControllerSpec c;
  const YAML::Node type = r.required(n, key, "type");
  c.type = r.choice(type, key + ".type", {"pdplus", "sliding_mode", "optimal_torque"});
  // The coupling space decides what the controller must track: refuse a mismatch here, with the
  // reason, rather than let it fail as a size error further on.
  if (space == control::CouplingSpace::Task && c.type != "optimal_torque") {
    r.fail(type, key + ".type", "'" + c.type + "' tracks joint angles, but coupling.space is task: the end-effector "
                                "reference x_ri needs a task-space controller (optimal_torque)");
  }
  if (space == control::CouplingSpace::Joint && c.type == "optimal_torque") {
    r.fail(type, key + ".type", "optimal_torque tracks the end-effector, but the swarm couples joint angles: set "
                                "coupling.space: task, or use pdplus or sliding_mode");
  }
  if (c.type == "optimal_torque") {
    read_optimal_torque(r, n, key, dof, c);
    return c;
  }
  if (c.type == "sliding_mode") {
    read_sliding_mode(r, n, key, dof, c);
    return c;
  }
  r.only_keys(n, key, {"type", "kp", "kd", "acceleration"});
  c.kp = r.vector(r.required(n, key, "kp"), key + ".kp", dof, true);
  c.kd = r.vector(r.required(n, key, "kd"), key + ".kd", dof, true);
  for (int j = 0; j < dof; ++j) {
    if (c.kp[j] <= 0.0) r.fail(n["kp"], key + ".kp", "K_p must be positive definite: joint " + std::to_string(j + 1) + " has " + fmt_double(c.kp[j]) + " (need > 0)");
    if (c.kd[j] <= 0.0) r.fail(n["kd"], key + ".kd", "K_d must be positive definite: joint " + std::to_string(j + 1) + " has " + fmt_double(c.kd[j]) + " (need > 0)");
  }
  if (n["acceleration"].IsDefined()) {
    c.acceleration = r.choice(n["acceleration"], key + ".acceleration", {"implicit", "previous"}) == "previous"
                         ? control::AccelerationSource::Previous
                         : control::AccelerationSource::Implicit;
  }
  return c;
}

const std::regex& id_pattern() {
  static const std::regex re("[A-Za-z][A-Za-z0-9_-]{0,30}");
  return re;
}

/// The middleware a map names: `middleware` or, with the same meaning, `transport` (the name the
/// issue tracker and early docs use); "" when it names none.
std::string read_middleware(const Reader& r, const YAML::Node& map, const std::string& key) {
  const YAML::Node m = map["middleware"];
  const YAML::Node t = map["transport"];
  if (m.IsDefined() && t.IsDefined()) r.fail(t, Reader::child(key, "transport"), "give middleware or transport, not both");
  if (m.IsDefined()) return r.choice(m, Reader::child(key, "middleware"), {"fastdds", "cyclonedds"});
  if (t.IsDefined()) return r.choice(t, Reader::child(key, "transport"), {"fastdds", "cyclonedds"});
  return "";
}

/// ROS 2 joint names (any string a URDF may use): `dof` of them, non-empty, distinct, at most
/// 255 characters (what the generated Fast DDS type preallocates per string).
std::vector<std::string> read_joint_names(const Reader& r, const YAML::Node& n, const std::string& key, int dof) {
  if (!n.IsSequence()) r.fail(n, key, "expected a list of " + std::to_string(dof) + " joint names");
  if (static_cast<int>(n.size()) != dof) {
    r.fail(n, key, "expected " + std::to_string(dof) + " joint names (one per joint), got " + std::to_string(n.size()));
  }
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    std::string name = r.text(n[i], k);
    if (name.empty() || name.size() > 255) r.fail(n[i], k, "a joint name has 1 to 255 characters");
    if (!seen.insert(name).second) r.fail(n[i], k, "duplicate joint name '" + name + "'");
    names.push_back(std::move(name));
  }
  return names;
}

void read_robot_ros2(const Reader& r, const YAML::Node& n, const std::string& key, RobotSpec& robot) {
  r.only_keys(n, key, {"mirror", "joint_names"});
  if (n["mirror"].IsDefined()) robot.ros2_mirror = r.boolean(n["mirror"], key + ".mirror");
  if (n["joint_names"].IsDefined()) {
    robot.ros2_joint_names = read_joint_names(r, n["joint_names"], key + ".joint_names", robot.dof());
  }
}

/// `base: {x, y, yaw}`: each optional (0), finite; a yaw beyond a turn is allowed (it is an angle).
BasePose read_base(const Reader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsMap()) r.fail(n, key, "expected {x: metres, y: metres, yaw: radians}");
  r.only_keys(n, key, {"x", "y", "yaw"});
  BasePose b;
  b.x = r.number_or(n, key, "x", 0.0, -1e6, 1e6);
  b.y = r.number_or(n, key, "y", 0.0, -1e6, 1e6);
  b.yaw = r.number_or(n, key, "yaw", 0.0, -1e3, 1e3);
  return b;
}

/// `limits: {q_min, q_max, qd_max}`: each a list (one per joint) or one number for all; `.inf`
/// leaves a joint unlimited. The initial state must lie inside them (else the agent would stop
/// at its first step).
agent::JointLimits read_limits(const Reader& r, const YAML::Node& n, const std::string& key, const RobotSpec& robot,
                               const std::string& initial_key, const YAML::Node& initial) {
  r.only_keys(n, key, {"q_min", "q_max", "qd_max"});
  const int dof = robot.dof();
  // Infinite entries are allowed here (an unlimited joint); NaN is not.
  auto limit = [&](const char* name) -> Vector {
    const YAML::Node v = n[name];
    if (!v.IsDefined()) return {};
    const std::string k = key + "." + name;
    auto one = [&](const YAML::Node& x, const std::string& kk) {
      if (!x.IsScalar()) r.fail(x, kk, "expected a number (or .inf)");
      double d = 0.0;
      try {
        d = x.as<double>();
      } catch (const YAML::Exception&) {
        r.fail(x, kk, "expected a number, got '" + x.Scalar() + "'");
      }
      if (std::isnan(d)) r.fail(x, kk, "expected a number, got NaN");
      return d;
    };
    if (v.IsScalar()) return Vector::Constant(dof, one(v, k));
    if (!v.IsSequence() || static_cast<int>(v.size()) != dof) {
      r.fail(v, k, "expected " + std::to_string(dof) + " numbers (one per joint) or one number for all");
    }
    Vector out(dof);
    for (int j = 0; j < dof; ++j) out[j] = one(v[static_cast<std::size_t>(j)], k + "[" + std::to_string(j) + "]");
    return out;
  };
  agent::JointLimits lim{limit("q_min"), limit("q_max"), limit("qd_max")};
  if (lim.q_min.size() == 0 && lim.q_max.size() == 0 && lim.qd_max.size() == 0) {
    r.fail(n, key, "empty: give at least one of q_min, q_max, qd_max");
  }
  for (int j = 0; j < dof; ++j) {
    const std::string joint = "[" + std::to_string(j) + "]";
    if (lim.q_min.size() != 0 && lim.q_max.size() != 0 && !(lim.q_min[j] < lim.q_max[j])) {
      r.fail(n["q_min"], key + ".q_min" + joint, "must be below q_max" + joint + " (" + fmt_double(lim.q_min[j]) +
                                                   " >= " + fmt_double(lim.q_max[j]) + ")");
    }
    if (lim.qd_max.size() != 0 && !(lim.qd_max[j] > 0.0)) {
      r.fail(n["qd_max"], key + ".qd_max" + joint, "must be > 0, got " + fmt_double(lim.qd_max[j]));
    }
    const double q = robot.q0[j];
    if ((lim.q_min.size() != 0 && q < lim.q_min[j]) || (lim.q_max.size() != 0 && q > lim.q_max[j])) {
      r.fail(initial["q"], initial_key + ".q" + joint,
             fmt_double(q) + " is outside " + key + " [" + (lim.q_min.size() ? fmt_double(lim.q_min[j]) : "-inf") + ", " +
                 (lim.q_max.size() ? fmt_double(lim.q_max[j]) : "inf") + "]: the agent would stop at once");
    }
    if (lim.qd_max.size() != 0 && std::abs(robot.qd0[j]) > lim.qd_max[j]) {
      r.fail(initial["qd"].IsDefined() ? initial["qd"] : initial, initial_key + ".qd" + joint,
             fmt_double(robot.qd0[j]) + " exceeds " + key + ".qd_max " + fmt_double(lim.qd_max[j]));
    }
  }
  return lim;
}

void read_robots(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node defaults = root["defaults"];
  if (defaults.IsDefined()) r.only_keys(defaults, "defaults", {"plant", "controller", "initial", "limits"});
  const YAML::Node robots = r.required(root, "", "robots");
  if (!robots.IsSequence() || robots.size() == 0) r.fail(robots, "robots", "expected a non-empty list of robots");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string key = "robots[" + std::to_string(i) + "]";
    const YAML::Node n = robots[i];
    r.only_keys(n, key, {"id", "plant", "controller", "initial", "limits", "middleware", "transport", "ros2", "host", "base", "record"});
    RobotSpec robot;
    const YAML::Node idn = r.required(n, key, "id");
    robot.id = r.text(idn, key + ".id");
    if (!std::regex_match(robot.id, id_pattern())) {
      r.fail(idn, key + ".id", "'" + robot.id + "' is not a valid robot id (a letter, then up to 30 letters, digits, '_' or '-')");
    }
    if (robot.id == transport::SimNetwork::kCoordinatorId) r.fail(idn, key + ".id", "'coordinator' is reserved");
    if (!seen.insert(robot.id).second) r.fail(idn, key + ".id", "duplicate robot id '" + robot.id + "'");
    robot.middleware = read_middleware(r, n, key);

    // A robot's section replaces the default's as a whole (no deep merge: what you read is what runs).
    auto section = [&](const char* name) -> std::pair<YAML::Node, std::string> {
      if (n[name].IsDefined()) return {n[name], key + "." + name};
      if (defaults.IsDefined() && defaults[name].IsDefined()) return {defaults[name], std::string("defaults.") + name};
      r.fail(n, key + "." + name, "missing (and no defaults." + std::string(name) + ")");
    };
    const auto [pn, pk] = section("plant");
    robot.plant = read_plant(r, pn, pk);
    const int dof = static_cast<int>(robot.plant.links.size());
    read_hardware(r, pn, pk, dof, s.control_period_s, robot.plant);
    // In task space robots couple on the end-effector, so their joint counts may differ.
    if (!s.robots.empty() && dof != s.dof() && !s.task_space()) {
      r.fail(pn, pk, "has " + std::to_string(dof) + " joints but robots[0] has " + std::to_string(s.dof()) +
                         ": a joint-space swarm couples robots with the same number of joints (coupling.space: task "
                         "couples end-effectors and allows mixed arms)");
    }
    const auto [cn, ck] = section("controller");
    robot.controller = read_controller(r, cn, ck, dof, s.coupling.space);
    const auto [in, ik] = section("initial");
    r.only_keys(in, ik, {"q", "qd"});
    robot.q0 = r.vector(r.required(in, ik, "q"), ik + ".q", dof, true);
    robot.qd0 = in["qd"].IsDefined() ? r.vector(in["qd"], ik + ".qd", dof, true) : Vector::Zero(dof);
    r.check(cn, ck, [&] { (void)make_tracker(robot, s.coupling.space); });
    if (n["limits"].IsDefined() || (defaults.IsDefined() && defaults["limits"].IsDefined())) {
      const auto [ln, lk] = section("limits");
      robot.limits = read_limits(r, ln, lk, robot, ik, in);
    }
    if (n["ros2"].IsDefined()) read_robot_ros2(r, n["ros2"], key + ".ros2", robot);
    if (n["base"].IsDefined()) robot.base = read_base(r, n["base"], key + ".base");
    robot.record = n["record"].IsDefined() ? r.boolean(n["record"], key + ".record")
                   : root["record"].IsDefined() ? r.boolean(root["record"], "record")
                                                : false;
    s.robots.push_back(std::move(robot));
  }
}

/// coupling.space, read before the robots: it decides which controllers and joint counts they may have.
control::CouplingSpace read_space(const Reader& r, const YAML::Node& root) {
  const YAML::Node n = r.required(root, "", "coupling");
  r.expect_map(n, "coupling");
  if (!n["space"].IsDefined()) return control::CouplingSpace::Joint;
  return r.choice(n["space"], "coupling.space", {"joint", "task"}) == "task" ? control::CouplingSpace::Task
                                                                            : control::CouplingSpace::Joint;
}

void read_coupling(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = r.required(root, "", "coupling");
  const std::string key = "coupling";
  r.only_keys(n, key, {"space", "topology", "gain", "center", "edges", "missing_peer"});
  auto& c = s.coupling;
  const int dof = s.dim();
  const char* per = s.task_space() ? "task coordinate" : "joint";
  c.topology = r.choice(r.required(n, key, "topology"), key + ".topology", {"all-to-all", "ring", "star", "explicit", "none"});
  auto check_gain = [&](const YAML::Node& g, const std::string& gk) {
    Vector v = r.vector(g, gk, dof, true, per);
    // Seed A: K_ij positive semi-definite; a 0 leaves that joint (coordinate) uncoupled.
    for (int j = 0; j < dof; ++j) {
      if (v[j] < 0.0) {
        r.fail(g, gk, "coupling gains K_ij must be positive semi-definite: " + std::string(per) + " " + std::to_string(j + 1) +
                          " has " + fmt_double(v[j]) + " (need >= 0; 0 leaves it uncoupled)");
      }
    }
    if ((v.array() == 0.0).all()) {
      r.fail(g, gk, "every coupling gain is 0: an edge needs at least one coupled " + std::string(per) +
                        " (leave the edge out, or use topology none, for no coupling)");
    }
    return v;
  };
  if (c.topology == "explicit") {
    if (n["gain"].IsDefined()) r.fail(n["gain"], key + ".gain", "not used by topology explicit: give a gain per edge");
    const YAML::Node edges = r.required(n, key, "edges");
    if (!edges.IsSequence()) r.fail(edges, key + ".edges", "expected a list of {robot, peer, gain}");
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const std::string ek = key + ".edges[" + std::to_string(i) + "]";
      r.only_keys(edges[i], ek, {"robot", "peer", "gain"});
      CouplingSpec::Edge e;
      for (auto [field, dst] : {std::pair{"robot", &e.robot}, std::pair{"peer", &e.peer}}) {
        const YAML::Node idn = r.required(edges[i], ek, field);
        *dst = r.text(idn, ek + "." + field);
        if (s.index_of(*dst) < 0) r.fail(idn, ek + "." + field, "no robot with id '" + *dst + "'");
      }
      if (e.robot == e.peer) r.fail(edges[i], ek, "a robot cannot be coupled to itself");
      e.gain = check_gain(r.required(edges[i], ek, "gain"), ek + ".gain");
      c.edges.push_back(std::move(e));
    }
  } else if (c.topology != "none") {
    c.gain = check_gain(r.required(n, key, "gain"), key + ".gain");
    if (c.topology == "star") {
      const YAML::Node cn = r.required(n, key, "center");
      c.center = r.text(cn, key + ".center");
      if (s.index_of(c.center) < 0) r.fail(cn, key + ".center", "no robot with id '" + c.center + "'");
    }
  }
  for (const char* k : {"center", "edges"}) {
    if (n[k].IsDefined() && !((std::string(k) == "center" && c.topology == "star") ||
                              (std::string(k) == "edges" && c.topology == "explicit"))) {
      r.fail(n[k], key + "." + k, std::string("not used by topology ") + c.topology);
    }
  }
  if (n["missing_peer"].IsDefined()) {
    c.missing_peer = r.choice(n["missing_peer"], key + ".missing_peer", {"drop", "preserve-total"}) == "drop"
                         ? control::MissingPeerPolicy::Drop
                         : control::MissingPeerPolicy::PreserveTotal;
  }
  r.check(n, key, [&] { make_coupling_graph(s).validate(); });
}

TrajectorySpec read_trajectory_node(const Reader& r, const YAML::Node& n, control::CouplingSpace space, int dof) {
  const std::string key = "trajectory";
  TrajectorySpec t;
  const char* per = space == control::CouplingSpace::Task ? "task coordinate" : "joint";
  r.expect_map(n, key);
  const YAML::Node type = r.required(n, key, "type");
  t.type = r.choice(type, key + ".type", {"sinusoid", "quintic", "hold", "line"});
  if (t.type == "line") {
    // A straight line with a trapezoidal speed is an end-effector path (seed C); in joint space
    // it would silently mean something else.
    if (space != control::CouplingSpace::Task) {
      r.fail(type, key + ".type", "line is a task-space path of the end-effector: it needs coupling.space: task");
    }
    r.only_keys(n, key, {"type", "start", "goal", "max_speed", "accel_time"});
    t.start = r.vector(r.required(n, key, "start"), key + ".start", 2, false, "task coordinate");
    t.goal = r.vector(r.required(n, key, "goal"), key + ".goal", 2, false, "task coordinate");
    t.max_speed = r.number(r.required(n, key, "max_speed"), key + ".max_speed", 0.0, 1e3, true);
    t.accel_time = r.number(r.required(n, key, "accel_time"), key + ".accel_time", 0.0, 1e6, true);
  } else if (t.type == "sinusoid") {
    r.only_keys(n, key, {"type", "offset", "amplitude", "frequency", "phase"});
    t.offset = n["offset"].IsDefined() ? r.vector(n["offset"], key + ".offset", dof, true, per) : Vector::Zero(dof);
    t.amplitude = r.vector(r.required(n, key, "amplitude"), key + ".amplitude", dof, true, per);
    t.frequency = r.vector(r.required(n, key, "frequency"), key + ".frequency", dof, true, per);
    for (int j = 0; j < dof; ++j) {
      if (t.frequency[j] < 0.0) {
        r.fail(n["frequency"], key + ".frequency", "joint " + std::to_string(j + 1) + ": " + fmt_double(t.frequency[j]) + " Hz must be >= 0");
      }
    }
    t.phase = n["phase"].IsDefined() ? r.vector(n["phase"], key + ".phase", dof, true, per) : Vector::Zero(dof);
  } else if (t.type == "quintic") {
    r.only_keys(n, key, {"type", "start", "goal", "move_time"});
    t.start = r.vector(r.required(n, key, "start"), key + ".start", dof, true, per);
    t.goal = r.vector(r.required(n, key, "goal"), key + ".goal", dof, true, per);
    t.move_time = r.number(r.required(n, key, "move_time"), key + ".move_time", 0.0, 1e6, true);
  } else {
    r.only_keys(n, key, {"type", "start"});
    t.start = r.vector(r.required(n, key, "start"), key + ".start", dof, true, per);
  }
  r.check(n, key, [&] { (void)make_trajectory(t, dof); });
  return t;
}

void read_trajectory(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  s.trajectory = read_trajectory_node(r, r.required(root, "", "trajectory"), s.coupling.space, s.dim());
}

std::string read_host(const Reader& r, const YAML::Node& n, const std::string& key) {
  const std::string h = r.text(n, key);
  transport::DdsConfig probe;
  probe.discovery.peers = {h};
  r.check(n, key, [&] { transport::validate(probe); });
  return h;
}

void read_discovery(const Reader& r, const YAML::Node& n, const std::string& key, SwarmSpec& s) {
  r.only_keys(n, key, {"mode", "servers", "start_server", "peers", "max_participant_index"});
  auto& d = s.dds.discovery;
  const auto mode = r.choice(r.required(n, key, "mode"), key + ".mode", {"multicast", "server", "peers"});
  d.mode = *transport::parse_discovery_mode(mode);
  const auto only_in = [&](const char* name, transport::DiscoveryMode m) {
    if (n[name].IsDefined() && d.mode != m) {
      r.fail(n[name], key + "." + name, std::string("only used with mode ") + transport::to_string(m) + " (mode is " + mode + ")");
    }
  };
  only_in("servers", transport::DiscoveryMode::Server);
  only_in("start_server", transport::DiscoveryMode::Server);
  only_in("peers", transport::DiscoveryMode::Peers);
  only_in("max_participant_index", transport::DiscoveryMode::Peers);
  if (d.mode == transport::DiscoveryMode::Server) {
    const YAML::Node list = n["servers"];
    if (!list.IsDefined()) {
      d.servers = {transport::DiscoveryServer{}};  // one local server on Fast DDS's default port
    } else {
      if (!list.IsSequence() || list.size() == 0) r.fail(list, key + ".servers", "expected a non-empty list of {address, port, id}");
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string k = key + ".servers[" + std::to_string(i) + "]";
        r.only_keys(list[i], k, {"address", "port", "id"});
        transport::DiscoveryServer srv;
        srv.id = static_cast<int>(i);
        if (list[i]["address"].IsDefined()) srv.address = read_host(r, list[i]["address"], k + ".address");
        if (list[i]["port"].IsDefined()) srv.port = static_cast<int>(r.integer(list[i]["port"], k + ".port", 1, 65535));
        if (list[i]["id"].IsDefined()) srv.id = static_cast<int>(r.integer(list[i]["id"], k + ".id", 0, 255));
        for (const auto& other : d.servers) {
          if (other.id == srv.id) r.fail(list[i], k + ".id", "server id " + std::to_string(srv.id) + " is used twice (each server needs its own)");
        }
        d.servers.push_back(srv);
      }
    }
    if (n["start_server"].IsDefined()) s.dds.start_discovery_server = r.boolean(n["start_server"], key + ".start_server");
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      if (s.robots[i].middleware == "cyclonedds" || (s.robots[i].middleware.empty() && s.dds.middleware == "cyclonedds")) {
        r.fail(n["mode"], key + ".mode",
               "robot '" + s.robots[i].id + "' runs on Cyclone DDS, which cannot be a client of a Fast DDS Discovery "
               "Server: use mode peers for swarms with Cyclone participants");
      }
    }
    if (s.dds.middleware == "cyclonedds") {
      r.fail(n["mode"], key + ".mode", "the coordinator runs on Cyclone DDS (dds.middleware), which cannot be a client of a "
                                       "Fast DDS Discovery Server: use mode peers");
    }
  }
  if (d.mode == transport::DiscoveryMode::Peers) {
    const YAML::Node list = r.required(n, key, "peers");
    if (!list.IsSequence() || list.size() == 0) r.fail(list, key + ".peers", "expected a non-empty list of host names or IPv4 addresses");
    for (std::size_t i = 0; i < list.size(); ++i) d.peers.push_back(read_host(r, list[i], key + ".peers[" + std::to_string(i) + "]"));
    if (n["max_participant_index"].IsDefined()) {
      d.max_participant_index = static_cast<int>(r.integer(n["max_participant_index"], key + ".max_participant_index", 0, 119));
    }
  }
}

/// `robots[i].host` and `coordinator.host` (docs/hosts.md, "One swarm file for every host"):
/// all or none. With hosts the traffic leaves loopback, and unless the file says how, discovery
/// is unicast to the hosts (mode peers: no multicast needed between them); a discovery server
/// without an address is the coordinator's host.
void read_hosts(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node robots = root["robots"];
  const YAML::Node coordinator = root["coordinator"];
  if (coordinator.IsDefined()) {
    r.only_keys(coordinator, "coordinator", {"host"});
    s.coordinator_host = read_host(r, r.required(coordinator, "coordinator", "host"), "coordinator.host");
  }
  std::optional<std::size_t> with, without;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const YAML::Node h = robots[i]["host"];
    if (h.IsDefined()) {
      s.robots[i].host = read_host(r, h, "robots[" + std::to_string(i) + "].host");
      with = with.value_or(i);
    } else {
      without = without.value_or(i);
    }
  }
  if (!with && s.coordinator_host.empty()) return;
  if (without) {
    const std::string other = with ? "robots[" + std::to_string(*with) + "]" : std::string("the coordinator");
    r.fail(robots[*without], "robots[" + std::to_string(*without) + "].host",
           "missing, while " + other + " names its host: in a swarm on several hosts every robot names the host it runs on");
  }
  if (s.coordinator_host.empty()) {
    r.fail(root, "coordinator.host", "missing: the robots name their hosts, so the coordinator must too (coordinator: {host: ADDRESS})");
  }
  const YAML::Node dds = root["dds"];
  if (dds.IsDefined() && dds.IsMap() && dds["loopback_only"].IsDefined() && s.dds.loopback_only) {
    r.fail(dds["loopback_only"], "dds.loopback_only", "true keeps every packet on this host, but the robots name their hosts: remove it");
  }
  s.dds.loopback_only = false;
  auto& d = s.dds.discovery;
  const bool discovery_given = dds.IsDefined() && dds.IsMap() && dds["discovery"].IsDefined();
  if (!discovery_given) {
    d.mode = transport::DiscoveryMode::Peers;
    d.peers.clear();
    auto add = [&](const std::string& h) {
      if (std::find(d.peers.begin(), d.peers.end(), h) == d.peers.end()) d.peers.push_back(h);
    };
    add(s.coordinator_host);
    for (const auto& rb : s.robots) add(rb.host);
  } else if (d.mode == transport::DiscoveryMode::Server && !dds["discovery"]["servers"].IsDefined()) {
    d.servers.front().address = s.coordinator_host;
  }
}

/// Top-level `transport: fastdds | cyclonedds`: the swarm's middleware, as `dds.middleware`.
void read_swarm_middleware(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node t = root["transport"];
  if (!t.IsDefined()) return;
  if (root["dds"].IsDefined() && root["dds"].IsMap() && root["dds"]["middleware"].IsDefined()) {
    r.fail(t, "transport", "give dds.middleware or transport, not both");
  }
  s.dds.middleware = r.choice(t, "transport", {"fastdds", "cyclonedds"});
}

/// `dds.security: {dir: DIR}`. The directory need not exist yet (`robosync security init` reads
/// this file to write it); the agents check its files when they start.
void read_security(const Reader& r, const YAML::Node& n, const std::string& key, SwarmSpec& s, const std::string& source) {
  r.only_keys(n, key, {"dir"});
  const YAML::Node dir = r.required(n, key, "dir");
  const std::string text = r.text(dir, key + ".dir");
  if (text.empty()) r.fail(dir, key + ".dir", "expected a directory (the --out of robosync security init)");
  std::filesystem::path p(text);
  if (p.is_relative()) p = std::filesystem::path(source).parent_path() / p;
  s.dds.security_dir = std::filesystem::absolute(p).lexically_normal();
  if (s.dds.domain > kMaxSecuredDomain) {
    r.fail(n, key, "a secured swarm runs on domains 0-" + std::to_string(kMaxSecuredDomain) + " (Cyclone's access control " +
                       "refuses larger ids), dds.domain is " + std::to_string(s.dds.domain));
  }
  const auto& d = s.dds.discovery;
  if (d.mode == transport::DiscoveryMode::Server && s.dds.start_discovery_server) {
    r.fail(n, key, "robosync launch's discovery server (fast-discovery-server) is not secured, so secured participants "
                   "cannot use it: set dds.discovery.start_server: false and run a secured server yourself, or use "
                   "discovery mode multicast or peers");
  }
  // Fast DDS 2.9.1 and Cyclone 0.10.2 complete a secured handshake only when Cyclone starts it
  // (docs/security.md): a mixed swarm would come up half matched.
  std::set<std::string> vendors{s.dds.middleware};
  for (const auto& robot : s.robots) {
    if (!robot.middleware.empty()) vendors.insert(robot.middleware);
  }
  if (vendors.size() > 1) {
    r.fail(n, key, "a secured swarm must run on one DDS implementation (this one mixes fastdds and cyclonedds): their "
                   "Debian versions fail each other's secured handshake half of the time (docs/security.md)");
  }
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const auto& id = s.robots[i].id;
    if (id == kCoordinatorParticipant || id == kRos2Participant) {
      r.fail(n, key, "robot '" + id + "' has the name of a participant the credentials reserve (coordinator, ros2): rename the robot");
    }
  }
}

void read_dds(const Reader& r, const YAML::Node& root, SwarmSpec& s, const std::string& source) {
  const YAML::Node n = root["dds"];
  if (!n.IsDefined()) return;
  const std::string key = "dds";
  r.only_keys(n, key, {"domain", "lease", "deadline", "transports", "loopback_only", "middleware", "state_layout", "discovery",
                      "security"});
  auto& d = s.dds;
  if (n["domain"].IsDefined()) d.domain = static_cast<int>(r.integer(n["domain"], key + ".domain", 0, 232));
  d.lease_s = r.number_or(n, key, "lease", d.lease_s, 0.0, 3600.0, true);
  d.deadline_s = r.number_or(n, key, "deadline", d.deadline_s, 0.0, 3600.0);
  if (n["transports"].IsDefined()) d.transports = r.choice(n["transports"], key + ".transports", {"udp", "shm", "builtin"});
  if (n["loopback_only"].IsDefined()) d.loopback_only = r.boolean(n["loopback_only"], key + ".loopback_only");
  if (n["middleware"].IsDefined()) d.middleware = r.choice(n["middleware"], key + ".middleware", {"fastdds", "cyclonedds"});
  if (n["state_layout"].IsDefined()) d.state_layout = r.choice(n["state_layout"], key + ".state_layout", {"per_robot", "shared"});
  if (n["discovery"].IsDefined()) read_discovery(r, n["discovery"], key + ".discovery", s);
  if (n["security"].IsDefined()) read_security(r, n["security"], key + ".security", s, source);
  if (d.secured() && d.state_layout == "shared") {
    r.fail(n["state_layout"], key + ".state_layout",
           "a secured swarm grants each robot its own partition to publish in: it is always per_robot (leave the key out)");
  }
}

/// A robosync name that ROS 2 must accept once mapped ('-' -> '_').
void require_ros_token(const Reader& r, const YAML::Node& at, const std::string& key, const std::string& name) {
  const std::string token = transport::ros2::ros_token(name);
  if (const auto why = transport::ros2::token_problem(token)) {
    r.fail(at, key, "'" + name + "' is '" + token + "' as a ROS 2 name, which " + *why +
                        ": ROS 2 refuses it (docs/ros2.md, \"Names\"); rename it or turn ros2 off");
  }
}

void read_ros2(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = root["ros2"];
  const std::string key = "ros2";
  auto& o = s.ros2;
  if (n.IsDefined()) {
    r.only_keys(n, key, {"mirror", "joint_names", "period", "stamp", "desired_trajectory", "tf"});
    if (n["mirror"].IsDefined()) o.mirror = r.boolean(n["mirror"], key + ".mirror");
    if (n["tf"].IsDefined()) o.tf = r.boolean(n["tf"], key + ".tf");
    if (n["joint_names"].IsDefined()) {
      // Swarm-wide names fit every robot (joint space: one joint count) or, in a task-space swarm,
      // every robot that has none of its own.
      const YAML::Node jn = n["joint_names"];
      int dof = s.task_space() ? -1 : s.dof();
      for (const auto& robot : s.robots) {
        if (!s.task_space() || !robot.ros2_joint_names.empty()) continue;
        if (dof >= 0 && robot.dof() != dof) {
          r.fail(jn, key + ".joint_names", "robots have different joint counts (" + std::to_string(dof) + " and " +
                                               std::to_string(robot.dof()) + "): give robots[i].ros2.joint_names instead");
        }
        dof = robot.dof();
      }
      o.joint_names = read_joint_names(r, jn, key + ".joint_names", dof < 0 ? static_cast<int>(jn.size()) : dof);
    }
    if (n["period"].IsDefined()) {
      o.period_s = r.number(n["period"], key + ".period", s.control_period_s, 3600.0);
    }
    // swarm and realtime are one: swarm time is the hosts' synchronized wall clock (docs/hosts.md).
    if (n["stamp"].IsDefined()) o.realtime_stamp = r.choice(n["stamp"], key + ".stamp", {"swarm", "realtime", "monotonic"}) != "monotonic";
    if (n["desired_trajectory"].IsDefined()) {
      o.desired_trajectory = r.boolean(n["desired_trajectory"], key + ".desired_trajectory");
      if (o.desired_trajectory && s.task_space()) {
        r.fail(n["desired_trajectory"], key + ".desired_trajectory",
               "a JointTrajectory gives joint positions: only a joint-space swarm (coupling.space: joint) can take one");
      }
    }
  }
  // Every name that appears in a ROS 2 topic must be a valid ROS 2 name, and two robots must not
  // map to one topic.
  const YAML::Node robots = root["robots"];
  std::set<std::string> topics;
  bool any = o.desired_trajectory;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    if (!s.ros2_mirror(static_cast<int>(i))) continue;
    any = true;
    const std::string k = "robots[" + std::to_string(i) + "].id";
    require_ros_token(r, robots[i]["id"], k, s.robots[i].id);
    if (!topics.insert(transport::ros2::ros_token(s.robots[i].id)).second) {
      r.fail(robots[i]["id"], k, "'" + s.robots[i].id + "' maps to the same ROS 2 name as another robot ('-' becomes '_')");
    }
  }
  if (any) require_ros_token(r, root["name"], "name", s.name);
}

void read_realtime(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = root["realtime"];
  if (!n.IsDefined()) return;
  const std::string key = "realtime";
  r.only_keys(n, key, {"fifo_priority", "lock_memory", "cpu"});
  auto& rt = s.realtime;
  if (n["fifo_priority"].IsDefined()) rt.fifo_priority = static_cast<int>(r.integer(n["fifo_priority"], key + ".fifo_priority", 0, 99));
  if (n["lock_memory"].IsDefined()) rt.lock_memory = r.boolean(n["lock_memory"], key + ".lock_memory");
  if (n["cpu"].IsDefined()) rt.cpu = static_cast<int>(r.integer(n["cpu"], key + ".cpu", -1, 4095));
}

/// runtime.<period_key> (s, a multiple of control_period; 0 when absent: every period) and what it
/// implies for agent.<timeout_key>, `timeout`: left out, at least the period + 10 ms; given, refused
/// at its line unless it outlasts the period.
double read_stream_period(const Reader& r, const YAML::Node& root, const SwarmSpec& s, const std::string& period_key,
                          const std::string& timeout_key, double& timeout) {
  const YAML::Node p = root["runtime"][period_key];
  if (!p.IsDefined()) return 0.0;
  const std::string key = "runtime." + period_key;
  const double period = r.number(p, key, 0.0, 60.0);
  const double steps = period / s.control_period_s;
  if (period > 0.0 && std::abs(steps - std::round(steps)) > 1e-6 * std::max(1.0, steps)) {
    r.fail(p, key, fmt_double(period) + " s is not a multiple of control_period (" + fmt_double(s.control_period_s) + " s)");
  }
  const YAML::Node agent = root["agent"];
  const bool given = agent.IsDefined() && agent[timeout_key].IsDefined();
  if (!given && period + SwarmSpec::kStreamMargin_s > timeout) {
    timeout = period + SwarmSpec::kStreamMargin_s;
  } else if (given && timeout <= period) {
    r.fail(agent[timeout_key], "agent." + timeout_key,
           fmt_double(timeout) + " s does not outlast " + key + " (" + fmt_double(period) +
               " s): every sample would expire before the next; make it longer, or leave it out (then " + period_key +
               " + " + fmt_double(SwarmSpec::kStreamMargin_s) + " s)");
  }
  return period;
}

void read_runtime(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = root["runtime"];
  if (!n.IsDefined()) return;
  const std::string key = "runtime";
  r.only_keys(n, key, {"ready_timeout", "start_delay", "status_period", "desired_period", "state_period", "restart",
                        "max_restarts"});
  auto& rt = s.runtime;
  rt.ready_timeout_s = r.number_or(n, key, "ready_timeout", rt.ready_timeout_s, 0.0, 86400.0, true);
  rt.start_delay_s = r.number_or(n, key, "start_delay", rt.start_delay_s, 0.0, 3600.0);
  rt.status_period_s = r.number_or(n, key, "status_period", rt.status_period_s, 0.0, 60.0, true);
  // Between two samples an agent carries the newest; one past its timeout is given up (q_d: for
  // the agent's own copy of the trajectory, which is not the coordinator's when it follows ROS 2
  // input; a peer's: the peer leaves the coupling). So each timeout must outlast its period, with
  // room for the delivery.
  rt.desired_period_s = read_stream_period(r, root, s, "desired_period", "desired_timeout", s.agent.desired_timeout_s);
  rt.state_period_s = read_stream_period(r, root, s, "state_period", "peer_timeout", s.agent.peer_timeout_s);
  s.agent.state_every = static_cast<int>(s.state_every());
  // A peer silent for a lease is reported Down (dds.lease on DDS, network.lease in robosync sim),
  // so a state period with no room in the lease would take every peer out between two samples.
  if (!s.lease_too_short_for_state(std::min(s.dds.lease_s, s.network.lease_s)).empty()) {
    r.fail(root["runtime"]["state_period"], "runtime.state_period",
           fmt_double(rt.state_period_s) + " s leaves no room in the leases (dds.lease " + fmt_double(s.dds.lease_s) +
               " s, network.lease " + fmt_double(s.network.lease_s) +
               " s in robosync sim): a peer silent for a lease is reported Down; make the period shorter or the "
               "leases at least the period + " + fmt_double(SwarmSpec::kStreamMargin_s) + " s");
  }
  // The state topic's deadline is the longest gap between two samples worth counting: one the
  // stream's own period always reaches would count every sample missed.
  if (s.dds.deadline_s > 0.0 && rt.state_period_s > 0.0 && s.dds.deadline_s <= rt.state_period_s) {
    r.fail(root["dds"]["deadline"], "dds.deadline",
           fmt_double(s.dds.deadline_s) + " s does not outlast runtime.state_period (" + fmt_double(rt.state_period_s) +
               " s): every state sample would miss it; make it longer, or leave it out (then five state periods)");
  }
  if (n["restart"].IsDefined()) rt.restart_on_failure = r.choice(n["restart"], key + ".restart", {"never", "on-failure"}) == "on-failure";
  if (n["max_restarts"].IsDefined()) rt.max_restarts = static_cast<int>(r.integer(n["max_restarts"], key + ".max_restarts", 0, 1000));
}

transport::LinkImpairment read_link(const Reader& r, const YAML::Node& n, const std::string& key,
                                    const std::vector<std::string>& extra_keys, transport::LinkImpairment base) {
  std::vector<std::string> keys{"delay", "jitter", "loss", "reorder"};
  keys.insert(keys.end(), extra_keys.begin(), extra_keys.end());
  r.only_keys(n, key, keys);
  base.delay_s = r.number_or(n, key, "delay", base.delay_s, 0.0, 60.0);
  base.jitter_s = r.number_or(n, key, "jitter", base.jitter_s, 0.0, 60.0);
  base.loss = r.number_or(n, key, "loss", base.loss, 0.0, 1.0);
  if (n["reorder"].IsDefined()) base.reorder = r.boolean(n["reorder"], key + ".reorder");
  return base;
}

/// `clocks:` (robosync sim): per robot id, or `default` for every robot, {offset, drift_ppm}.
void read_clocks(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = root["clocks"];
  if (!n.IsDefined()) return;
  const std::string key = "clocks";
  std::vector<std::string> allowed{"default"};
  for (const auto& rb : s.robots) allowed.push_back(rb.id);
  r.only_keys(n, key, allowed);  // names the unknown robot id, with its line
  auto read = [&](const YAML::Node& c, const std::string& ck) {
    r.only_keys(c, ck, {"offset", "drift_ppm"});
    ClockSpec cs;
    cs.offset_s = r.number_or(c, ck, "offset", 0.0, -60.0, 60.0);
    cs.drift_ppm = r.number_or(c, ck, "drift_ppm", 0.0, -1e4, 1e4);
    return cs;
  };
  if (n["default"].IsDefined()) {
    const ClockSpec d = read(n["default"], key + ".default");
    for (auto& rb : s.robots) rb.clock = d;
  }
  for (auto& rb : s.robots) {
    if (n[rb.id].IsDefined()) rb.clock = read(n[rb.id], key + "." + rb.id);
  }
}

/// `clock:` (distributed runs): {tolerance, probe_period}.
void read_clock_check(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = root["clock"];
  if (!n.IsDefined()) return;
  r.only_keys(n, "clock", {"tolerance", "probe_period"});
  s.clock.tolerance_s = r.number_or(n, "clock", "tolerance", s.clock.tolerance_s, 0.0, 3600.0, true);
  s.clock.probe_period_s = r.number_or(n, "clock", "probe_period", s.clock.probe_period_s, 0.0, 3600.0, true);
}

void read_network(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = root["network"];
  if (!n.IsDefined()) return;
  const std::string key = "network";
  r.only_keys(n, key, {"lease", "default", "links", "dropouts", "apply_to_dds"});
  auto& net = s.network;
  if (n["apply_to_dds"].IsDefined()) net.apply_to_dds = r.boolean(n["apply_to_dds"], key + ".apply_to_dds");
  net.lease_s = r.number_or(n, key, "lease", net.lease_s, 0.0, 3600.0, true);
  if (n["default"].IsDefined()) net.default_link = read_link(r, n["default"], key + ".default", {}, {});
  auto endpoint = [&](const YAML::Node& parent, const std::string& pk, const char* field) {
    const YAML::Node idn = r.required(parent, pk, field);
    const auto id = r.text(idn, pk + "." + field);
    if (id != transport::SimNetwork::kCoordinatorId && s.index_of(id) < 0) {
      r.fail(idn, pk + "." + field, "no robot with id '" + id + "' (nor 'coordinator')");
    }
    return id;
  };
  if (const YAML::Node links = n["links"]; links.IsDefined()) {
    if (!links.IsSequence()) r.fail(links, key + ".links", "expected a list of {from, to, delay, jitter, loss, reorder}");
    for (std::size_t i = 0; i < links.size(); ++i) {
      const std::string lk = key + ".links[" + std::to_string(i) + "]";
      LinkOverride o;
      o.impairment = read_link(r, links[i], lk, {"from", "to"}, net.default_link);
      o.from = endpoint(links[i], lk, "from");
      o.to = endpoint(links[i], lk, "to");
      if (o.from == o.to) r.fail(links[i], lk, "a link joins two different ends");
      net.links.push_back(o);
    }
  }
  if (const YAML::Node drops = n["dropouts"]; drops.IsDefined()) {
    if (!drops.IsSequence()) r.fail(drops, key + ".dropouts", "expected a list of {robot, from, to}");
    for (std::size_t i = 0; i < drops.size(); ++i) {
      const std::string dk = key + ".dropouts[" + std::to_string(i) + "]";
      r.only_keys(drops[i], dk, {"robot", "from", "to"});
      Dropout d;
      d.robot = endpoint(drops[i], dk, "robot");
      if (d.robot == transport::SimNetwork::kCoordinatorId) r.fail(drops[i]["robot"], dk + ".robot", "name a robot");
      d.from_s = r.number(r.required(drops[i], dk, "from"), dk + ".from", 0.0, 1e9);
      d.to_s = r.number(r.required(drops[i], dk, "to"), dk + ".to", 0.0, 1e9);
      if (d.to_s <= d.from_s) r.fail(drops[i], dk, "'to' must be later than 'from'");
      net.dropouts.push_back(d);
    }
  }
}

void read_agent(const Reader& r, const YAML::Node& root, SwarmSpec& s) {
  const YAML::Node n = root["agent"];
  if (!n.IsDefined()) return;
  const std::string key = "agent";
  r.only_keys(n, key, {"peer_timeout", "future_tolerance", "rejoin_blend", "peer_prediction", "history_steps",
                       "desired_timeout", "sample_bounds"});
  auto& a = s.agent;
  a.peer_timeout_s = r.number_or(n, key, "peer_timeout", a.peer_timeout_s, 0.0, 3600.0, true);
  a.future_tolerance_s = r.number_or(n, key, "future_tolerance", a.future_tolerance_s, 0.0, 3600.0);
  a.rejoin_blend_s = r.number_or(n, key, "rejoin_blend", a.rejoin_blend_s, 0.0, 3600.0);
  if (n["peer_prediction"].IsDefined()) {
    const auto v = r.choice(n["peer_prediction"], key + ".peer_prediction", {"none", "taylor", "reference", "kinematic"});
    a.peer_prediction = v == "none"        ? agent::PeerPrediction::None
                        : v == "taylor"    ? agent::PeerPrediction::Taylor
                        : v == "kinematic" ? agent::PeerPrediction::Kinematic
                                           : agent::PeerPrediction::Reference;
  }
  a.desired_timeout_s = r.number_or(n, key, "desired_timeout", a.desired_timeout_s, 0.0, 3600.0, true);
  if (n["sample_bounds"].IsDefined()) {
    const YAML::Node b = n["sample_bounds"];
    const std::string bk = key + ".sample_bounds";
    r.only_keys(b, bk, {"position", "velocity", "acceleration"});
    auto& sb = a.sample_bounds;
    sb.position = r.number_or(b, bk, "position", sb.position, 0.0, 1e300, true);
    sb.velocity = r.number_or(b, bk, "velocity", sb.velocity, 0.0, 1e300, true);
    sb.acceleration = r.number_or(b, bk, "acceleration", sb.acceleration, 0.0, 1e300, true);
  }
  if (n["history_steps"].IsDefined()) a.history_steps = static_cast<int>(r.integer(n["history_steps"], key + ".history_steps", 1, 1 << 20));
}

SwarmSpec parse(const YAML::Node& root, const std::string& source_name) {
  const Reader r(source_name);
  if (!root.IsDefined() || root.IsNull()) throw SwarmFileError(source_name, 0, 0, "", "the file is empty");
  r.only_keys(root, "", {"name", "control_period", "duration", "integration_substeps", "seed", "log_every", "defaults",
                         "robots", "coupling", "trajectory", "agent", "network", "clocks", "clock", "dds", "realtime",
                         "runtime", "transport", "ros2", "coordinator", "record"});
  SwarmSpec s;
  s.source = source_name;
  const YAML::Node name = r.required(root, "", "name");
  s.name = r.text(name, "name");
  if (!std::regex_match(s.name, id_pattern())) {
    r.fail(name, "name", "'" + s.name + "' is not a valid swarm name (a letter, then up to 30 letters, digits, '_' or '-')");
  }
  s.control_period_s = r.number(r.required(root, "", "control_period"), "control_period", 1e-6, 10.0);
  s.duration_s = r.number(r.required(root, "", "duration"), "duration", 0.0, 1e6, true);
  if (root["integration_substeps"].IsDefined()) {
    s.integration_substeps = static_cast<int>(r.integer(root["integration_substeps"], "integration_substeps", 1, 1000));
  }
  if (root["seed"].IsDefined()) s.seed = static_cast<std::uint64_t>(r.integer(root["seed"], "seed", 0, 1L << 62));
  if (root["log_every"].IsDefined()) s.log_every = static_cast<int>(r.integer(root["log_every"], "log_every", 1, 1000000));
  s.coupling.space = read_space(r, root);
  read_robots(r, root, s);
  read_coupling(r, root, s);
  read_trajectory(r, root, s);
  read_agent(r, root, s);
  read_network(r, root, s);
  read_clocks(r, root, s);
  read_clock_check(r, root, s);
  read_swarm_middleware(r, root, s);
  read_dds(r, root, s, source_name);
  read_hosts(r, root, s);
  read_realtime(r, root, s);
  read_runtime(r, root, s);
  read_ros2(r, root, s);
  for (int i = 0; i < static_cast<int>(s.robots.size()); ++i) {
    // The driver's joint_states and the agent's own mirror are both sensor_msgs/JointState: on
    // one topic the agent would read its own mirror as its measurement.
    if (!s.robots[static_cast<std::size_t>(i)].plant.external() || !s.ros2_mirror(i)) continue;
    const std::string topic = s.ros2_control(i).joint_states;
    if (topic == transport::ros2::joint_states_topic(s.name, s.robots[static_cast<std::size_t>(i)].id)) {
      const std::string key = "robots[" + std::to_string(i) + "]";
      const YAML::Node own = root["robots"][i]["plant"];
      const YAML::Node plant = own.IsDefined() ? own : root["defaults"]["plant"];
      const YAML::Node at = plant["ros2_control"]["joint_states"].IsDefined() ? plant["ros2_control"]["joint_states"] : plant;
      r.fail(at, (own.IsDefined() ? key + ".plant" : std::string("defaults.plant")) + ".ros2_control.joint_states",
             "'" + topic + "' is also this robot's ROS 2 mirror topic: the agent would read its own mirror; "
             "give the driver another topic or turn the mirror off (" + key + ".ros2.mirror: false)");
    }
  }
  return s;
}

}  // namespace

std::string SwarmSpec::lease_too_short_for_state(double lease_s) const {
  if (runtime.state_period_s <= 0.0 || runtime.state_period_s + kStreamMargin_s <= lease_s) return "";
  return "a lease of " + fmt_double(lease_s) + " s leaves no room for runtime.state_period (" +
         fmt_double(runtime.state_period_s) + " s): a peer silent for a lease is reported Down between two of its "
         "samples; give at least the period + " + fmt_double(kStreamMargin_s) + " s";
}

SwarmSpec load_swarm_text(const std::string& text, const std::string& source_name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw SwarmFileError(source_name, e.mark.line + 1, e.mark.column + 1, "", "not valid YAML: " + e.msg);
  }
  try {
    SwarmSpec s = parse(root, source_name);
    s.source_text = text;
    return s;
  } catch (const YAML::Exception& e) {
    // Any structure the readers did not foresee still gets a file, line and column.
    throw SwarmFileError(source_name, e.mark.line + 1, e.mark.column + 1, "", "unexpected YAML structure: " + e.msg);
  }
}

std::string trajectory_to_yaml(const TrajectorySpec& t) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  auto vec = [&](const char* name, const Vector& v) {
    out << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index i = 0; i < v.size(); ++i) out << v[i];
    out << YAML::EndSeq;
  };
  out << YAML::BeginMap << YAML::Key << "type" << YAML::Value << t.type;
  if (t.type == "sinusoid") {
    vec("offset", t.offset);
    vec("amplitude", t.amplitude);
    vec("frequency", t.frequency);
    vec("phase", t.phase);
  } else if (t.type == "quintic") {
    vec("start", t.start);
    vec("goal", t.goal);
    out << YAML::Key << "move_time" << YAML::Value << t.move_time;
  } else if (t.type == "line") {
    vec("start", t.start);
    vec("goal", t.goal);
    out << YAML::Key << "max_speed" << YAML::Value << t.max_speed;
    out << YAML::Key << "accel_time" << YAML::Value << t.accel_time;
  } else {
    vec("start", t.start);
  }
  out << YAML::EndMap;
  return out.c_str();
}

TrajectorySpec parse_trajectory_yaml(const std::string& text, control::CouplingSpace space, int dim,
                                     const std::string& source_name) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw SwarmFileError(source_name, e.mark.line + 1, e.mark.column + 1, "", "not valid YAML: " + e.msg);
  }
  return read_trajectory_node(Reader(source_name), n, space, dim);
}

SwarmSpec load_swarm_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw SwarmFileError(path.string(), 0, 0, "", "cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  SwarmSpec s = load_swarm_text(ss.str(), path.string());
  s.source = path;
  return s;
}

}  // namespace robosync::swarm
