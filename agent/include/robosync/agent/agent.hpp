#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robosync/control/controller.hpp"
#include "robosync/control/coupling.hpp"
#include "robosync/control/tracker.hpp"
#include "robosync/agent/sample_check.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/transport/transport.hpp"

namespace robosync::agent {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using transport::TimeNs;

/// How a peer's sample is predicted to "now" (its age Δ is at least one control period).
/// See docs/agent.md for the measurements behind the default.
enum class PeerPrediction {
  /// Use the sample as received: the reference then lags by Δ, which biases tracking by about
  /// K S q̇_d Δ in position and S q̈_d Δ in velocity.
  None,
  /// q̂_j = q_j + q̇_j Δ + ½ q̈_j Δ² (position only). Extrapolating q̇_j with q̈_j would close a
  /// loop peer q̈ -> K_d ṡ_i -> own q̈ -> peer with gain ~ K_d S Δ / λ_min(M), unstable for light
  /// arms at a few ms.
  Taylor,
  /// Assume the peer's error from q_d stays what it was: q̂_j = q_j + q_d(t) − q_d(t_j), and
  /// likewise for q̇_j and q̈_j. q_d is exogenous, so this closes no loop, and a peer that
  /// tracks q_d is predicted exactly.
  Reference,
  /// The peer's own kinematics carried over its sample's age Δ (docs/impairment.md):
  /// q̂_j = q_j + q̇_j Δ + ½ q̈_j Δ², q̂̇_j = q̇_j + q̈_j Δ, q̂̈_j = q̈_j. Exact for a peer moving at
  /// constant acceleration whatever it tracks; unlike Reference it needs no q_d history, and
  /// unlike Taylor it also carries q̇_j, which feeds the coupled reference's velocity.
  Kinematic,
};

/// The envelope the agent's own arm must stay in (the swarm file's `limits:`). Each vector is
/// empty (no limit) or has one entry per joint; ±inf leaves that joint unlimited. Leaving it
/// trips a safe stop (Agent::safe_stop()).
struct JointLimits {
  Vector q_min, q_max;  ///< [rad]
  Vector qd_max;        ///< |q̇_k| <= qd_max_k [rad/s]
};

/// How an agent treats its peers' samples and the desired trajectory.
struct AgentOptions {
  /// A peer sample older than this (receive instant minus source stamp) is stale: the peer
  /// leaves the coupling until a fresh sample arrives.
  double peer_timeout_s = 0.05;
  /// A sample stamped further than this in the future is refused (clock error or forgery).
  double future_tolerance_s = 0.005;
  /// A peer sample with any component beyond these is refused (finite but absurd values).
  SampleBounds sample_bounds;
  /// The own arm's envelope (per robot; sim and robosync-agent fill it from the swarm file).
  JointLimits limits;
  /// A peer that (re)joins enters the coupling with a weight ramped linearly from 0 to 1 over
  /// this time, so the coupled reference does not jump (0: immediately).
  double rejoin_blend_s = 0.2;
  /// How a peer sample of age Δ is carried to the current instant before it enters q_ri:
  PeerPrediction peer_prediction = PeerPrediction::Reference;
  /// How far back the history of q_d reaches, in control steps (for PeerPrediction::Reference;
  /// older samples are carried from the oldest entry). Preallocated.
  int history_steps = 512;
  /// The agent publishes its state every this many steps (runtime.state_period; 1: every step).
  /// Its peers carry the newest sample to their step by `peer_prediction`, as they carry a delayed
  /// one; sequence numbers count published samples, so a peer counts no loss between them.
  int state_every = 1;
  /// The streamed desired sample is used while it is at most this old; past that the agent
  /// evaluates its own copy of the trajectory (if it has one), else holds the last sample.
  double desired_timeout_s = 0.01;
  control::MissingPeerPolicy missing_peer_policy = control::MissingPeerPolicy::Drop;
  /// Stamped on every published sample; a distributed agent draws it at random at start-up, so
  /// peers see a restarted agent as a new source (its sequence numbers start over).
  std::uint64_t incarnation = 0;
  /// The sequence number already used before this Agent took over publishing (e.g. by a
  /// process's pre-run announcements), so its first sample continues the count.
  std::uint64_t initial_sequence = 0;
};

/// Counters of what the agent accepted, refused and did. Monotonic over a run.
struct AgentCounters {
  std::uint64_t steps = 0;
  std::uint64_t samples_accepted = 0;   ///< new peer samples that passed validation
  std::uint64_t dropped_nonfinite = 0;  ///< NaN/Inf in q, q̇ or q̈ (or x, ẋ, ẍ in task space)
  std::uint64_t dropped_dimension = 0;  ///< wrong number of joints (joint space) or of task coordinates (task space)
  std::uint64_t dropped_wrong_id = 0;   ///< a sample in a slot claiming another robot's id
  std::uint64_t dropped_future = 0;     ///< stamped beyond future_tolerance_s
  std::uint64_t dropped_backwards = 0;  ///< sequence number lower than one already accepted
  std::uint64_t dropped_out_of_range = 0;  ///< a finite component beyond AgentOptions::sample_bounds
  std::uint64_t dropped_stale = 0;      ///< already older than peer_timeout_s when it arrived
  std::uint64_t stale_peer_steps = 0;   ///< peer-steps in which a known peer was too old to use
  std::uint64_t peers_lost = 0;         ///< a used peer left the coupling
  std::uint64_t peers_joined = 0;       ///< a peer (re)entered the coupling
  std::uint64_t peers_restarted = 0;    ///< a peer came back with a new incarnation
  std::uint64_t desired_fallbacks = 0;  ///< steps that evaluated the local trajectory
  std::uint64_t desired_missing = 0;    ///< steps with no usable desired sample at all (held)
  std::uint64_t controller_faults = 0;  ///< controller refused or gave a non-finite output (trips a safe stop)
  std::uint64_t hold_faults = 0;        ///< steps of a safe stop in which even the hold failed (zero command)
};

/// Why the safe stop tripped. MeasurementStale and HardwareFault mean the arm's measurement is
/// lost (an external hardware, docs/hardware.md): the step then commands nothing and stops
/// publishing its state, so its peers drop it as they drop a dead agent.
enum class SafeStopReason : std::uint8_t {
  None, ControllerOutput, StateNotFinite, JointLimit, VelocityLimit, MeasurementStale, HardwareFault
};
[[nodiscard]] const char* to_string(SafeStopReason r) noexcept;

/// Why and when the agent stopped itself. Latched: once tripped, every later step holds the arm
/// at rest where it stopped (zero velocity reference), until the process ends.
struct SafeStop {
  SafeStopReason reason = SafeStopReason::None;
  TimeNs time = 0;       ///< the step that tripped it (the clock's now())
  std::uint64_t step = 0;  ///< its index (counters().steps before it)
  int joint = -1;        ///< the offending joint (limits; -1 otherwise)
  double value = 0.0;    ///< its q or q̇ (limits)
  double limit = 0.0;    ///< the limit it crossed
  [[nodiscard]] bool tripped() const noexcept { return reason != SafeStopReason::None; }
  /// The arm's measurement is lost: nothing can be computed for it.
  [[nodiscard]] bool measurement_lost() const noexcept {
    return reason == SafeStopReason::MeasurementStale || reason == SafeStopReason::HardwareFault;
  }
};

/// What the hardware says of the measurement it hands to a step (hardware.hpp).
enum class MeasurementStatus : std::uint8_t {
  Fresh,  ///< taken since the last step
  Held,   ///< nothing new since the last step, the last one still inside its timeout: used again
  Stale,  ///< nothing inside the timeout: the step trips its safe stop (MeasurementStale)
  Fault,  ///< the hardware reports a fault: the step trips its safe stop (HardwareFault)
};
[[nodiscard]] const char* to_string(MeasurementStatus s) noexcept;

/// The measured state of the agent's own arm at the sample instant.
struct Measurement {
  const Vector* q = nullptr;
  const Vector* qd = nullptr;
  const Vector* qdd = nullptr;  ///< last measured or estimated acceleration
  MeasurementStatus status = MeasurementStatus::Fresh;
};

/// Ok, or the step ran the safe-stop hold (SafeStop says why; the step that tripped it returns
/// ControllerFault when the controller's output was the reason).
enum class StepStatus { Ok, ControllerFault, SafeStop };

/// What one step decided, for logging. The desired and reference vectors are in the coupling
/// space: q_d and q_ri in a joint-space swarm, x_d and x_ri in a task-space one.
struct StepRecord {
  TimeNs time = 0;
  Vector desired_q, desired_qd, desired_qdd;
  Vector reference_q;
  Vector position;      ///< the arm's own coupled coordinates this step (q, or x = f(q))
  Vector u;
  Vector qdd_expected;  ///< joint acceleration the controller expects (size dof)
  int peers_used = 0;
  StepStatus status = StepStatus::Ok;
};

/// One robot of a swarm: from its measured state, the latest sample of each peer and the latest
/// desired sample it forms the coupled reference (seed A) and asks its local controller for
/// the command. The coupling space is its tracker's: q_ri = q_d − Σ K_ij (q_i − q_j) with a
/// JointController, or x_ri = x_d − Σ K_ij (x_i − x_j) on the end-effector with the task-space
/// OptimalTorqueController (docs/task-space.md); everything else (validation, staleness, rejoin
/// blending, prediction) is the same code on the coupled coordinates y. It knows no threads, no wall clock and no middleware: the clock and the
/// transport are passed in, so the same step runs in `robosync sim` and in `robosync-agent`.
///
/// step() is real-time safe: noexcept, and it allocates nothing once constructed (the transport
/// must keep its own promise not to allocate either).
class Agent {
 public:
  /// `peer_gains[k]` is K_ij for the k-th peer of `net.peer_ids()`. `local_trajectory` (may be
  /// null) is the agent's copy of the desired trajectory, evaluated at (now − trajectory_start)
  /// when the stream is stale. Gains and trajectory are in the tracker's coupling space (size
  /// tracker->dim()). Throws std::invalid_argument on inconsistent sizes or options.
  Agent(const transport::Clock& clock, transport::Transport& net, std::unique_ptr<control::CoupledTracker> tracker,
        std::vector<Vector> peer_gains, AgentOptions options,
        std::unique_ptr<control::Trajectory> local_trajectory = nullptr, TimeNs trajectory_start = 0);
  /// A joint-space agent (the controller is wrapped in a control::JointSpaceTracker).
  Agent(const transport::Clock& clock, transport::Transport& net, std::unique_ptr<control::JointController> controller,
        std::vector<Vector> peer_gains, AgentOptions options,
        std::unique_ptr<control::Trajectory> local_trajectory = nullptr, TimeNs trajectory_start = 0);

  /// One control step. Publishes the agent's own state (q, q̇ and the expected q̈; in task
  /// space also x, ẋ and the expected ẍ) stamped with the clock's now() and writes the command
  /// into `u` (size dof, preallocated).
  StepStatus step(const Measurement& m, Vector& u) noexcept;

  [[nodiscard]] const std::string& id() const noexcept;
  [[nodiscard]] int dof() const noexcept { return dof_; }
  /// Size of the coupled coordinates (dof in joint space, 2 in task space).
  [[nodiscard]] int dim() const noexcept { return dim_; }
  [[nodiscard]] control::CouplingSpace space() const noexcept { return space_; }
  [[nodiscard]] const control::CoupledTracker& tracker() const noexcept { return *tracker_; }
  [[nodiscard]] const AgentCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const SafeStop& safe_stop() const noexcept { return safe_stop_; }
  [[nodiscard]] const StepRecord& last_step() const noexcept { return record_; }
  /// Whether peer `slot` took part in the last step, and with which blend weight.
  [[nodiscard]] double peer_weight(std::size_t slot) const { return peers_.at(slot).weight; }
  [[nodiscard]] std::size_t peer_count() const noexcept { return peers_.size(); }
  /// Age (receive instant minus source stamp) of the peer sample used in the last step, in ns;
  /// negative when the peer was not used.
  [[nodiscard]] TimeNs peer_age(std::size_t slot) const { return peers_.at(slot).used_age; }
  /// The predicted position of peer `slot` (in the coupling space: q_j or x_j) used in the last
  /// step; nullptr when it was not used.
  [[nodiscard]] const Vector* peer_position(std::size_t slot) const {
    const Peer& p = peers_.at(slot);
    return p.in_use ? &p.y : nullptr;
  }
  /// Its predicted velocity (q̇_j or ẋ_j) used in the last step; nullptr when it was not used.
  [[nodiscard]] const Vector* peer_velocity(std::size_t slot) const {
    const Peer& p = peers_.at(slot);
    return p.in_use ? &p.yd : nullptr;
  }
  /// Its predicted acceleration (q̈_j or ẍ_j) used in the last step: what enters q̈_r.
  [[nodiscard]] const Vector* peer_acceleration(std::size_t slot) const {
    const Peer& p = peers_.at(slot);
    return p.in_use ? &p.ydd : nullptr;
  }

 private:
  struct Peer {
    transport::StateMessage inbox;  // what the transport holds now
    // The newest sample that passed validation: its stamp and its coupled coordinates (q or x;
    // only those, so a peer with another joint count costs no resize in task space).
    std::uint64_t incarnation = 0;
    std::uint64_t sequence = 0;
    TimeNs source_time = 0;
    Vector accepted_y, accepted_yd, accepted_ydd;
    bool has_accepted = false;
    std::uint64_t last_rejected_sequence = 0;
    bool transport_up = true;
    bool in_use = false;
    TimeNs joined_at = 0;
    double weight = 0.0;
    TimeNs used_age = -1;
    Vector y, yd, ydd;  // the predicted coupled state handed to the coupling
  };

  /// The desired y_d, ẏ_d and ÿ_d at past control instants, a ring buffer sized once.
  struct History {
    std::vector<TimeNs> time;
    Matrix q, qd, qdd;
    std::size_t head = 0;  // next slot to write
    std::size_t size = 0;
    void push(TimeNs t, const Vector& q_now, const Vector& qd_now, const Vector& qdd_now) noexcept;
    /// Linear interpolation at t (clamped to the stored span); false when empty.
    bool at(TimeNs t, Vector& q_then, Vector& qd_then, Vector& qdd_then) const noexcept;
  };

  /// Trips the safe stop when the measured state is not finite or outside the limits.
  void check_own_state(const Measurement& m, TimeNs now) noexcept;
  void trip(SafeStopReason reason, TimeNs now, int joint = -1, double value = 0.0, double limit = 0.0) noexcept;
  /// The safe-stop command: the controller tracking a rest at the stop position.
  void hold(const control::ControlInput& in, Vector& u, const Measurement& m) noexcept;
  void update_peer(std::size_t slot, Peer& p, TimeNs now) noexcept;
  void update_desired(TimeNs now) noexcept;

  const transport::Clock& clock_;
  transport::Transport& net_;
  std::unique_ptr<control::CoupledTracker> tracker_;
  AgentOptions options_;
  std::unique_ptr<control::Trajectory> local_trajectory_;
  TimeNs trajectory_start_;
  int dof_;
  int dim_;
  control::CouplingSpace space_;

  control::CoupledReferenceBuilder builder_;
  control::CoupledReference reference_;
  std::vector<Peer> peers_;
  std::vector<control::PeerInput> inputs_;
  transport::DesiredMessage desired_inbox_;  // what the transport holds now
  transport::DesiredMessage desired_msg_;    // newest valid sample
  bool has_desired_ = false;
  std::uint64_t rejected_desired_sequence_ = 0;
  control::TrajectorySample local_sample_;
  transport::StateMessage own_;
  Vector own_y_, own_yd_, own_ydd_;  // own coupled coordinates and the expected ÿ
  History history_;
  Vector desired_q_then_, desired_qd_then_, desired_qdd_then_;
  AgentCounters counters_;
  SafeStop safe_stop_;
  control::CoupledReference hold_reference_;
  StepRecord record_;
};

}  // namespace robosync::agent
