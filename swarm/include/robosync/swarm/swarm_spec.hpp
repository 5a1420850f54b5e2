#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "robosync/agent/agent.hpp"
#include "robosync/control/coupling.hpp"
#include "robosync/control/optimal_torque.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/control/sliding_mode.hpp"
#include "robosync/control/tracker.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/impaired_transport.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::swarm {

using Vector = Eigen::VectorXd;

/// A swarm file that cannot be used: says which file, line, key and why.
class SwarmFileError : public std::runtime_error {
 public:
  SwarmFileError(std::string file, int line, int column, std::string key, std::string reason);
  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& reason() const noexcept { return reason_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string reason_;
};

/// `plant.ros2_control`: a driver reached over ros2_control's topics (docs/hardware.md).
struct Ros2ControlSpec {
  /// Absolute ROS 2 topics; empty: /<robot>/joint_states and
  /// /<robot>/forward_effort_controller/commands (a controller_manager in namespace /<robot>).
  std::string joint_states, commands;
  /// The joints the agent commands, in the command controller's order; the JointState's are
  /// matched to them by name. Empty: the robot's ROS 2 joint names (ros2.joint_names).
  std::vector<std::string> joints;
  std::string command_interface = "effort";  ///< what robosync's controllers compute: joint effort
  /// A measurement older than this (its stamp against this host's clock) is stale: the agent
  /// trips its safe stop. At least two control periods.
  double measurement_timeout_s = 0.01;
  /// What `robosync sim` models for this hardware: its measurement reaches the step this late.
  /// Negative: one control period (a driver publishing at the control rate, on average).
  double measurement_delay_s = -1.0;
  /// What robosync-robot does once no command came for this long: zero effort (a driver's watchdog).
  double command_timeout_s = 0.1;
};

struct PlantSpec {
  std::string type = "planar";  ///< planar | seed_b_scara | seed_c_redundant
  plants::Plane plane = plants::Plane::Horizontal;
  double gravity = 9.81;
  std::vector<plants::PlanarLink> links;
  /// How the agent reaches its arm: `sim` (simulated in its process) or `ros2_control` (a
  /// driver's joint_states in, effort commands out). The controller always uses the model above.
  std::string hardware = "sim";
  Ros2ControlSpec ros2_control;  ///< hardware ros2_control
  /// `robosync launch` starts robosync-robot for this arm (hardware ros2_control only): a
  /// simulated driver speaking exactly the topics above.
  bool robot_process = false;
  [[nodiscard]] bool external() const { return hardware != "sim"; }
};

struct ControllerSpec {
  std::string type = "pdplus";  ///< pdplus | sliding_mode (joint space) | optimal_torque (task space)
  Vector kp;                    ///< pdplus
  Vector kd;                    ///< pdplus
  control::AccelerationSource acceleration = control::AccelerationSource::Implicit;  ///< pdplus
  control::SlidingModeOptions sliding;  ///< sliding_mode (seed B; 2 joints)
  control::OptimalTorqueParams optimal;  ///< optimal_torque (seed C; task space, any n >= 2)
};

/// `clocks.<robot>`: the error of a robot's clock, for `robosync sim` (docs/hosts.md): the robot
/// reads true time t as t + offset + drift_ppm·1e-6·t, stamps what it sends with that reading and
/// measures ages against it. Distributed runs use their hosts' clocks instead.
struct ClockSpec {
  double offset_s = 0.0;
  double drift_ppm = 0.0;
};

/// `robots[i].base: {x, y, yaw}`: where the arm's base stands in ROS 2's `world` frame (metres,
/// radians about the world's z), for its /tf_static (docs/ros2.md). robosync's own control does
/// not read it: each arm's task space is its own base frame.
struct BasePose {
  double x = 0.0, y = 0.0, yaw = 0.0;
};

struct RobotSpec {
  std::string id;
  PlantSpec plant;
  ControllerSpec controller;
  Vector q0;
  Vector qd0;
  /// `limits: {q_min, q_max, qd_max}` (robot or defaults): leaving them trips the agent's safe
  /// stop. Empty vectors: no limit.
  agent::JointLimits limits;
  /// DDS implementation of this robot's agent (fastdds | cyclonedds); empty: the swarm's
  /// `dds.middleware`.
  std::string middleware;
  /// `robots[i].ros2`: overrides the swarm's `ros2.mirror` / `ros2.joint_names` for this robot.
  std::optional<bool> ros2_mirror;
  std::vector<std::string> ros2_joint_names;
  /// `robots[i].base`; nullopt: the mirror places the arm in a row (docs/ros2.md).
  std::optional<BasePose> base;
  ClockSpec clock;  ///< `clocks:`, robosync sim only
  /// `robots[i].host`: the address (IPv4 or a name) of the host its agent runs on, in a swarm on
  /// several hosts (docs/hosts.md); empty: one host.
  std::string host;
  /// `record:` (swarm-wide, or robots[i].record): the agent writes DIR/<id>.rec, everything its
  /// step consumed, for `robosync replay` (docs/record.md).
  bool record = false;

  [[nodiscard]] int dof() const { return static_cast<int>(q0.size()); }
};

struct CouplingSpec {
  /// What is coupled and tracked: joint angles q (every robot the same joints), or the planar
  /// end-effector x (2 coordinates; robots may have different joint counts).
  control::CouplingSpace space = control::CouplingSpace::Joint;
  std::string topology = "all-to-all";  ///< all-to-all | ring | star | explicit | none
  Vector gain;                          ///< per coupled coordinate (all-to-all, ring, star)
  std::string center;                   ///< star
  struct Edge {
    std::string robot;
    std::string peer;
    Vector gain;
  };
  std::vector<Edge> edges;  ///< explicit
  control::MissingPeerPolicy missing_peer = control::MissingPeerPolicy::Drop;
};

/// The desired trajectory, in the coupling space (q_d, or x_d in metres in a task-space swarm).
struct TrajectorySpec {
  std::string type = "sinusoid";  ///< sinusoid | quintic | hold | line (task space only)
  Vector offset, amplitude, frequency, phase;  ///< sinusoid
  Vector start, goal;                          ///< quintic, line (start, goal), hold (start)
  double move_time = 1.0;                      ///< quintic
  double max_speed = 0.1;                      ///< line [m/s]
  double accel_time = 0.5;                     ///< line [s]
};

struct LinkOverride {
  std::string from;
  std::string to;
  transport::LinkImpairment impairment;
};

struct Dropout {
  std::string robot;
  double from_s = 0.0;
  double to_s = 0.0;
};

struct NetworkSpec {
  double lease_s = 0.1;
  transport::LinkImpairment default_link;
  std::vector<LinkOverride> links;
  std::vector<Dropout> dropouts;
  /// `network.apply_to_dds`: distributed agents apply these links and dropouts to what their
  /// DDS reader receives (transport::ImpairedEndpoint), as `robosync sim` does to its network.
  bool apply_to_dds = false;
};

/// DDS settings of distributed runs (`robosync-agent`, `robosync-coordinator`, `launch`).
struct DdsSpec {
  int domain = 0;
  double lease_s = 0.5;        ///< liveliness lease of state writers and participants
  /// Deadline QoS of the state topic; < 0 (the default): five control periods; 0: none.
  double deadline_s = -1.0;
  std::string transports = "udp";  ///< udp | shm | builtin
  bool loopback_only = true;   ///< keep all traffic on 127.0.0.1
  /// DDS implementation of the coordinator and of every agent without its own
  /// `robots[i].middleware`: fastdds | cyclonedds (they interoperate over RTPS).
  std::string middleware = "fastdds";
  /// `dds.state_layout`: how the state stream is laid out on the wire (docs/scale.md, "Layout").
  /// per_robot (the default): each robot writes in a partition of its own and each agent
  /// subscribes to its coupled peers' only, so what it receives grows with its coupling degree;
  /// shared: every robot in the swarm's one partition (every agent receives every robot's state:
  /// what robosync did before). A secured swarm is always per_robot.
  std::string state_layout = "per_robot";
  /// `dds.discovery`: multicast (default) | server (Fast DDS Discovery Server) | peers (unicast).
  transport::DdsDiscovery discovery;
  /// `dds.discovery.start_server`: `robosync launch` runs the servers itself (mode server).
  bool start_discovery_server = true;
  /// `dds.security.dir`: the credentials `robosync security init` wrote (relative to the swarm
  /// file's directory in the file, absolute here); empty: an unsecured swarm (docs/security.md).
  std::filesystem::path security_dir;
  [[nodiscard]] bool secured() const { return !security_dir.empty(); }
};

/// What a distributed agent asks of the operating system (each is tried, and a clear warning
/// printed when the system refuses).
struct RealtimeSpec {
  int fifo_priority = 0;   ///< SCHED_FIFO priority 1..99; 0: normal scheduling
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int cpu = -1;            ///< pin the control thread to this CPU; -1: no affinity
};

/// What robosync shows to, and takes from, ROS 2 (docs/ros2.md): plain DDS with ROS 2's topic
/// names, types and QoS, no ROS 2 installed and no bridge.
struct Ros2Spec {
  bool mirror = false;  ///< every agent (unless robots[i].ros2.mirror) publishes sensor_msgs/JointState
  std::vector<std::string> joint_names;  ///< empty: joint1..n (robots[i].ros2.joint_names wins)
  double period_s = 0.0;  ///< mirror period; 0: every control period. A multiple of control_period.
  /// stamp: swarm | realtime (the default: header.stamp in swarm time, ROS time) or monotonic (the
  /// sending host's CLOCK_MONOTONIC, the stamps before swarm time).
  bool realtime_stamp = true;
  /// The coordinator takes its desired trajectory from trajectory_msgs/JointTrajectory.
  bool desired_trajectory = false;
  /// A mirroring agent also publishes its URDF (robot_description), /tf_static and /tf (at the
  /// mirror's period), as robot_state_publisher would.
  bool tf = true;
};

/// Timing of the run protocol.
/// `clock:`: the coordinator's check of the hosts' clocks in a distributed run (docs/hosts.md,
/// "Clock check"); `clocks:` is the simulation's model of clock errors instead.
struct ClockCheckSpec {
  /// Largest |an agent's swarm clock − the coordinator's| [s] a run starts with; < 0 (the
  /// default): one control period.
  double tolerance_s = -1.0;
  /// Between two clock probes during the run [s] (before the start: every 20 ms).
  double probe_period_s = 0.5;
};

struct RuntimeSpec {
  double ready_timeout_s = 30.0;  ///< the coordinator waits this long for every agent to be ready
  double start_delay_s = 0.5;     ///< the common start is this far after the start command
  double status_period_s = 0.1;   ///< agents report their status this often
  /// The coordinator streams q_d this often [s]; 0 (the default): every control period. Between
  /// samples an agent extrapolates the newest one (agent.desired_timeout must cover the period).
  /// A multiple of control_period.
  double desired_period_s = 0.0;
  /// Each agent publishes its state this often [s]; 0 (the default): every control period. Its
  /// peers carry the newest sample by agent.peer_prediction (agent.peer_timeout must cover the
  /// period). Fewer samples for every peer and host to receive, at a cost in fidelity
  /// (docs/scale.md). A multiple of control_period.
  double state_period_s = 0.0;
  /// `restart: on-failure`: `robosync launch` starts an agent that died (a signal, a non-zero
  /// exit) again, as a new incarnation that joins the run under way, at most `max_restarts`
  /// times per robot; `never` (the default): such a death fails the run.
  bool restart_on_failure = false;
  int max_restarts = 3;
};

/// Everything a swarm file says, validated: every robot's plant and controller could be built,
/// the coupling graph is valid and its M_c well conditioned, sizes agree.
struct SwarmSpec {
  std::filesystem::path source;
  /// The file's text as it was loaded: an agent record carries it (docs/record.md).
  std::string source_text;
  std::string name;
  double control_period_s = 0.001;
  double duration_s = 10.0;
  int integration_substeps = 1;
  std::uint64_t seed = 1;
  int log_every = 1;
  std::vector<RobotSpec> robots;
  CouplingSpec coupling;
  TrajectorySpec trajectory;
  agent::AgentOptions agent;
  NetworkSpec network;
  DdsSpec dds;
  RealtimeSpec realtime;
  RuntimeSpec runtime;
  Ros2Spec ros2;
  ClockCheckSpec clock;
  /// `coordinator.host`: the coordinator's host when the robots name theirs (required then).
  std::string coordinator_host;

  /// Whether the file places its processes on hosts (robots[i].host, coordinator.host).
  [[nodiscard]] bool on_hosts() const { return !coordinator_host.empty(); }

  /// clock.tolerance, or one control period when the file does not give it [s].
  [[nodiscard]] double clock_tolerance_s() const { return clock.tolerance_s < 0.0 ? control_period_s : clock.tolerance_s; }

  /// Whether robots[i]'s agent mirrors its joint state to ROS 2, and under which joint names.
  [[nodiscard]] bool ros2_mirror(int robot) const;
  [[nodiscard]] std::vector<std::string> ros2_joint_names(int robot) const;
  /// robots[robot]'s ros2_control topics and joints, the defaults filled in.
  [[nodiscard]] Ros2ControlSpec ros2_control(int robot) const;
  /// The delay `robosync sim` models for robots[robot]'s measurement: 0 for hardware sim.
  [[nodiscard]] double sim_measurement_delay_s(int robot) const;
  /// Control steps between two mirror samples (ros2.period in control periods, at least 1).
  [[nodiscard]] long ros2_mirror_every() const;
  /// Control periods between two desired samples of the coordinator's stream (1: every step).
  [[nodiscard]] long desired_every() const;
  /// Control periods between two state samples of each agent (runtime.state_period; 1: every step).
  [[nodiscard]] long state_every() const;
  /// The room a stream's period needs in whatever expires between two of its samples (a peer or
  /// desired timeout, a lease): the period and this much more, for a late sample's jitter.
  static constexpr double kStreamMargin_s = 0.01;
  /// Why `lease_s` (a lease the agents watch their peers by) is too short for the state stream,
  /// or empty when it is not: a peer silent for a lease is reported Down.
  [[nodiscard]] std::string lease_too_short_for_state(double lease_s) const;

  /// Joints of robots[0]: every robot's in a joint-space swarm; in a task-space swarm they may
  /// differ (use RobotSpec::dof()).
  [[nodiscard]] int dof() const { return robots.empty() ? 0 : static_cast<int>(robots.front().q0.size()); }
  /// Size of the coupled coordinates: gains, the trajectory and the errors have this many.
  [[nodiscard]] int dim() const { return coupling.space == control::CouplingSpace::Task ? 2 : dof(); }
  [[nodiscard]] bool task_space() const { return coupling.space == control::CouplingSpace::Task; }
  /// The unit of the coupled coordinates, as summary.json reports it: "rad" or "m".
  [[nodiscard]] const char* units() const { return task_space() ? "m" : "rad"; }
  [[nodiscard]] int index_of(const std::string& id) const;  ///< -1 when absent
};

/// Parses and validates a swarm file. Throws SwarmFileError (file, line, key, reason) on the
/// first problem; nothing is returned for a half-valid file.
[[nodiscard]] SwarmSpec load_swarm_file(const std::filesystem::path& path);
/// Same, from text (`source_name` is what errors call the file).
[[nodiscard]] SwarmSpec load_swarm_text(const std::string& text, const std::string& source_name);

/// The trajectory as the YAML mapping of a swarm file's `trajectory:` (what the coordinator sends).
[[nodiscard]] std::string trajectory_to_yaml(const TrajectorySpec& spec);
/// Parses such a mapping back for a swarm coupled in `space` with `dim` coordinates; throws
/// SwarmFileError naming `source_name`.
[[nodiscard]] TrajectorySpec parse_trajectory_yaml(const std::string& text, control::CouplingSpace space, int dim,
                                                   const std::string& source_name);

// Builders: the spec was validated, so these only throw on programming errors.
[[nodiscard]] std::unique_ptr<plants::RigidBodyModel> make_plant(const PlantSpec& spec);
/// A joint-space controller (pdplus, sliding_mode).
[[nodiscard]] std::unique_ptr<control::JointController> make_controller(const RobotSpec& robot);
/// What the robot's agent runs in a swarm coupled in `space`: a joint-space controller wrapped in
/// a JointSpaceTracker, or optimal_torque in a TaskSpaceTracker.
[[nodiscard]] std::unique_ptr<control::CoupledTracker> make_tracker(const RobotSpec& robot, control::CouplingSpace space);
/// `dim` is the size of the coupled coordinates (SwarmSpec::dim()).
[[nodiscard]] std::unique_ptr<control::Trajectory> make_trajectory(const TrajectorySpec& spec, int dim);
[[nodiscard]] control::CouplingGraph make_coupling_graph(const SwarmSpec& swarm);
/// The impairment of the directed link from → to (either may be "coordinator"): the last
/// `network.links` entry naming it, else `network.default` (SimNetwork::set_link's rule).
[[nodiscard]] transport::LinkImpairment link_impairment(const SwarmSpec& swarm, const std::string& from,
                                                        const std::string& to);
/// What robot `robot`'s agent applies to its inbound links under `network.apply_to_dds`: the
/// links from each of `peer_ids` (in slot order) and from the coordinator, its dropouts, the
/// swarm seed, and held-sample rings sized for the control period.
[[nodiscard]] transport::InboundImpairment inbound_impairment(const SwarmSpec& swarm, int robot,
                                                              const std::vector<std::string>& peer_ids);

}  // namespace robosync::swarm
