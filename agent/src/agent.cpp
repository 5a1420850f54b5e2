#include "robosync/agent/agent.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace robosync::agent {

namespace {

bool all_finite(const Vector& v) noexcept { return v.allFinite(); }

void check_limit_vector(const Vector& v, int dof, const char* name, const std::string& id) {
  if (v.size() != 0 && v.size() != dof) {
    throw std::invalid_argument("agent '" + id + "': limits." + name + " has " + std::to_string(v.size()) +
                                " entries for " + std::to_string(dof) + " joints");
  }
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    if (std::isnan(v[j])) throw std::invalid_argument("agent '" + id + "': limits." + name + " is NaN");
  }
}

void check_option(double v, const char* name, bool allow_zero) {
  if (!std::isfinite(v) || v < 0.0 || (!allow_zero && v == 0.0)) {
    throw std::invalid_argument(std::string("agent option ") + name + " must be a finite number " +
                                (allow_zero ? ">= 0" : "> 0") + ", got " + std::to_string(v));
  }
}

}  // namespace

Agent::Agent(const transport::Clock& clock, transport::Transport& net,
             std::unique_ptr<control::JointController> controller, std::vector<Vector> peer_gains,
             AgentOptions options, std::unique_ptr<control::Trajectory> local_trajectory, TimeNs trajectory_start)
    : Agent(clock, net,
            controller ? std::make_unique<control::JointSpaceTracker>(std::move(controller))
                       : std::unique_ptr<control::CoupledTracker>{},
            std::move(peer_gains), options, std::move(local_trajectory), trajectory_start) {}

Agent::Agent(const transport::Clock& clock, transport::Transport& net,
             std::unique_ptr<control::CoupledTracker> tracker, std::vector<Vector> peer_gains,
             AgentOptions options, std::unique_ptr<control::Trajectory> local_trajectory, TimeNs trajectory_start)
    : clock_(clock),
      net_(net),
      tracker_(std::move(tracker)),
      options_(options),
      local_trajectory_(std::move(local_trajectory)),
      trajectory_start_(trajectory_start),
      dof_(tracker_ ? tracker_->dof() : 0),
      dim_(tracker_ ? tracker_->dim() : 0),
      space_(tracker_ ? tracker_->space() : control::CouplingSpace::Joint),
      builder_(dim_ > 0 ? dim_ : 1, peer_gains, options.missing_peer_policy),
      reference_(dim_ > 0 ? dim_ : 1),
      hold_reference_(dim_ > 0 ? dim_ : 1) {
  if (!tracker_) throw std::invalid_argument("agent '" + net.robot_id() + "': no controller");
  if (peer_gains.size() != net.peer_ids().size()) {
    throw std::invalid_argument("agent '" + net.robot_id() + "': " + std::to_string(peer_gains.size()) +
                                " coupling gains for " + std::to_string(net.peer_ids().size()) + " peers");
  }
  check_option(options.peer_timeout_s, "peer_timeout", false);
  check_option(options.future_tolerance_s, "future_tolerance", true);
  check_option(options.rejoin_blend_s, "rejoin_blend", true);
  check_option(options.desired_timeout_s, "desired_timeout", false);
  check_option(options.sample_bounds.position, "sample_bounds.position", false);
  check_option(options.sample_bounds.velocity, "sample_bounds.velocity", false);
  check_option(options.sample_bounds.acceleration, "sample_bounds.acceleration", false);
  const auto& lim = options.limits;
  check_limit_vector(lim.q_min, dof_, "q_min", net.robot_id());
  check_limit_vector(lim.q_max, dof_, "q_max", net.robot_id());
  check_limit_vector(lim.qd_max, dof_, "qd_max", net.robot_id());
  if (lim.q_min.size() != 0 && lim.q_max.size() != 0 && (lim.q_min.array() >= lim.q_max.array()).any()) {
    throw std::invalid_argument("agent '" + net.robot_id() + "': limits.q_min must be below limits.q_max for every joint");
  }
  if (lim.qd_max.size() != 0 && (lim.qd_max.array() <= 0.0).any()) {
    throw std::invalid_argument("agent '" + net.robot_id() + "': limits.qd_max must be > 0 for every joint");
  }
  if (local_trajectory_ && local_trajectory_->dim() != dim_) {
    throw std::invalid_argument("agent '" + net.robot_id() + "': trajectory has " +
                                std::to_string(local_trajectory_->dim()) + " coordinates, the " +
                                control::to_string(space_) + "-space coupling " + std::to_string(dim_));
  }
  const bool task = space_ == control::CouplingSpace::Task;

  peers_.resize(peer_gains.size());
  for (auto& p : peers_) {
    // In task space a peer's joint count is its own business: its q arrives with whatever size
    // it has (the first sample sizes the inbox, during warm-up).
    p.inbox.q.setZero(task ? 0 : dof_);
    p.inbox.qd.setZero(task ? 0 : dof_);
    p.inbox.qdd.setZero(task ? 0 : dof_);
    p.inbox.x.setZero(task ? dim_ : 0);
    p.inbox.xd.setZero(task ? dim_ : 0);
    p.inbox.xdd.setZero(task ? dim_ : 0);
    p.inbox.robot_id.reserve(64);
    for (auto* v : {&p.accepted_y, &p.accepted_yd, &p.accepted_ydd, &p.y, &p.yd, &p.ydd}) v->setZero(dim_);
  }
  inputs_.resize(peers_.size());
  for (auto* d : {&desired_msg_, &desired_inbox_}) {
    d->q.setZero(dim_);
    d->qd.setZero(dim_);
    d->qdd.setZero(dim_);
  }
  local_sample_.pos.setZero(dim_);
  local_sample_.vel.setZero(dim_);
  local_sample_.acc.setZero(dim_);
  own_.robot_id = net.robot_id();
  own_.incarnation = options.incarnation;
  own_.sequence = options.initial_sequence;
  own_.q.setZero(dof_);
  own_.qd.setZero(dof_);
  own_.qdd.setZero(dof_);
  own_.x.setZero(task ? dim_ : 0);
  own_.xd.setZero(task ? dim_ : 0);
  own_.xdd.setZero(task ? dim_ : 0);
  own_y_.setZero(dim_);
  own_yd_.setZero(dim_);
  own_ydd_.setZero(dim_);
  if (options.history_steps < 1) throw std::invalid_argument("agent option history_steps must be >= 1");
  history_.time.assign(static_cast<std::size_t>(options.history_steps), 0);
  history_.q.setZero(dim_, options.history_steps);
  history_.qd.setZero(dim_, options.history_steps);
  history_.qdd.setZero(dim_, options.history_steps);
  desired_q_then_.setZero(dim_);
  desired_qd_then_.setZero(dim_);
  desired_qdd_then_.setZero(dim_);
  record_.desired_q.setZero(dim_);
  record_.desired_qd.setZero(dim_);
  record_.desired_qdd.setZero(dim_);
  record_.reference_q.setZero(dim_);
  record_.position.setZero(dim_);
  record_.u.setZero(dof_);
  record_.qdd_expected.setZero(dof_);
  for (auto* v : {&hold_reference_.q, &hold_reference_.qd, &hold_reference_.qdd_base, &hold_reference_.own_accel_gain,
                  &hold_reference_.qdd}) {
    v->setZero(dim_);
  }
}

const char* to_string(SafeStopReason r) noexcept {
  switch (r) {
    case SafeStopReason::None: return "none";
    case SafeStopReason::ControllerOutput: return "controller_output";
    case SafeStopReason::StateNotFinite: return "state_not_finite";
    case SafeStopReason::JointLimit: return "joint_limit";
    case SafeStopReason::VelocityLimit: return "velocity_limit";
    case SafeStopReason::MeasurementStale: return "measurement_stale";
    case SafeStopReason::HardwareFault: return "hardware_fault";
  }
  return "?";
}

const char* to_string(MeasurementStatus s) noexcept {
  switch (s) {
    case MeasurementStatus::Fresh: return "fresh";
    case MeasurementStatus::Held: return "held";
    case MeasurementStatus::Stale: return "stale";
    case MeasurementStatus::Fault: return "fault";
  }
  return "?";
}

void Agent::History::push(TimeNs t, const Vector& q_now, const Vector& qd_now, const Vector& qdd_now) noexcept {
  const auto h = static_cast<Eigen::Index>(head);
  time[head] = t;
  q.col(h) = q_now;
  qd.col(h) = qd_now;
  qdd.col(h) = qdd_now;
  head = (head + 1) % time.size();
  size = std::min(size + 1, time.size());
}

bool Agent::History::at(TimeNs t, Vector& q_then, Vector& qd_then, Vector& qdd_then) const noexcept {
  if (size == 0) return false;
  const std::size_t cap = time.size();
  auto idx = [&](std::size_t back) { return static_cast<Eigen::Index>((head + cap - 1 - back) % cap); };
  auto take = [&](Eigen::Index i) {
    q_then = q.col(i);
    qd_then = qd.col(i);
    qdd_then = qdd.col(i);
  };
  if (t >= time[static_cast<std::size_t>(idx(0))]) {
    take(idx(0));
    return true;
  }
  for (std::size_t back = 1; back < size; ++back) {
    const Eigen::Index o = idx(back);
    const auto to = time[static_cast<std::size_t>(o)];
    if (to <= t) {
      const Eigen::Index n = idx(back - 1);
      const double w = static_cast<double>(t - to) / static_cast<double>(time[static_cast<std::size_t>(n)] - to);
      q_then = (1.0 - w) * q.col(o) + w * q.col(n);
      qd_then = (1.0 - w) * qd.col(o) + w * qd.col(n);
      qdd_then = (1.0 - w) * qdd.col(o) + w * qdd.col(n);
      return true;
    }
  }
  take(idx(size - 1));
  return true;
}

const std::string& Agent::id() const noexcept { return net_.robot_id(); }

void Agent::update_peer(std::size_t slot, Peer& p, TimeNs now) noexcept {
  if (net_.latest_peer_state(slot, p.inbox)) {
    const auto& m = p.inbox;
    const bool restarted = p.has_accepted && m.incarnation != p.incarnation;
    const bool fresh = !p.has_accepted || restarted || m.sequence > p.sequence;
    const bool seen = m.sequence == p.last_rejected_sequence && p.last_rejected_sequence != 0;
    if (fresh && !seen) {
      const SampleRules rules{net_.peer_ids()[slot], space_, dof_, dim_, options_.sample_bounds,
                              transport::from_seconds(options_.future_tolerance_s),
                              transport::from_seconds(options_.peer_timeout_s)};
      const SampleVerdict verdict = check_sample(m, rules, now);
      switch (verdict) {
        case SampleVerdict::Ok: break;
        case SampleVerdict::WrongId: ++counters_.dropped_wrong_id; break;
        case SampleVerdict::Dimension: ++counters_.dropped_dimension; break;
        case SampleVerdict::NonFinite: ++counters_.dropped_nonfinite; break;
        case SampleVerdict::OutOfRange: ++counters_.dropped_out_of_range; break;
        case SampleVerdict::Future: ++counters_.dropped_future; break;
        case SampleVerdict::Stale: ++counters_.dropped_stale; break;
      }
      const bool ok = verdict == SampleVerdict::Ok;
      if (ok) {
        if (restarted) {
          // A new process behind the same id: its state may be anywhere, so it rejoins through
          // the blend like any returning peer instead of jumping into the sum.
          ++counters_.peers_restarted;
          if (p.in_use) {
            p.in_use = false;
            ++counters_.peers_lost;
          }
        }
        p.incarnation = m.incarnation;
        p.sequence = m.sequence;
        p.source_time = m.source_time;
        const bool task = space_ == control::CouplingSpace::Task;
        p.accepted_y = task ? m.x : m.q;
        p.accepted_yd = task ? m.xd : m.qd;
        p.accepted_ydd = task ? m.xdd : m.qdd;
        p.has_accepted = true;
        ++counters_.samples_accepted;
      } else {
        p.last_rejected_sequence = m.sequence;
      }
    } else if (!fresh && m.sequence < p.sequence && m.sequence != p.last_rejected_sequence) {
      ++counters_.dropped_backwards;
      p.last_rejected_sequence = m.sequence;
    }
  }

  const TimeNs age = p.has_accepted ? now - p.source_time : 0;
  const bool fresh_enough = p.has_accepted && transport::to_seconds(age) <= options_.peer_timeout_s;
  if (p.has_accepted && !fresh_enough) ++counters_.stale_peer_steps;
  const bool usable = fresh_enough && p.transport_up;

  if (usable && !p.in_use) {
    p.in_use = true;
    p.joined_at = now;
    ++counters_.peers_joined;
  } else if (!usable && p.in_use) {
    p.in_use = false;
    ++counters_.peers_lost;
  }
  if (!p.in_use) {
    p.weight = 0.0;
    p.used_age = -1;
    return;
  }
  p.weight = options_.rejoin_blend_s > 0.0
                 ? std::min(1.0, transport::to_seconds(now - p.joined_at) / options_.rejoin_blend_s)
                 : 1.0;
  p.used_age = age;
  const double dt = std::max(0.0, transport::to_seconds(age));
  p.y = p.accepted_y;
  p.yd = p.accepted_yd;
  p.ydd = p.accepted_ydd;
  switch (options_.peer_prediction) {
    case PeerPrediction::None:
      break;
    case PeerPrediction::Taylor:
      p.y += dt * p.accepted_yd + (0.5 * dt * dt) * p.accepted_ydd;
      break;
    case PeerPrediction::Kinematic:
      p.y += dt * p.accepted_yd + (0.5 * dt * dt) * p.accepted_ydd;
      p.yd += dt * p.accepted_ydd;
      break;
    case PeerPrediction::Reference:
      if (history_.at(p.source_time, desired_q_then_, desired_qd_then_, desired_qdd_then_)) {
        p.y += record_.desired_q - desired_q_then_;
        p.yd += record_.desired_qd - desired_qd_then_;
        p.ydd += record_.desired_qdd - desired_qdd_then_;
      }
      break;
  }
}

void Agent::update_desired(TimeNs now) noexcept {
  if (net_.latest_desired(desired_inbox_) && (!has_desired_ || desired_inbox_.sequence != desired_msg_.sequence)) {
    const auto& d = desired_inbox_;
    if (d.q.size() != dim_ || d.qd.size() != dim_ || d.qdd.size() != dim_) {
      if (d.sequence != rejected_desired_sequence_) ++counters_.dropped_dimension;
      rejected_desired_sequence_ = d.sequence;
    } else if (!all_finite(d.q) || !all_finite(d.qd) || !all_finite(d.qdd)) {
      if (d.sequence != rejected_desired_sequence_) ++counters_.dropped_nonfinite;
      rejected_desired_sequence_ = d.sequence;
    } else if (!has_desired_ || d.sequence > desired_msg_.sequence) {
      desired_msg_.sequence = d.sequence;
      desired_msg_.source_time = d.source_time;
      desired_msg_.q = d.q;
      desired_msg_.qd = d.qd;
      desired_msg_.qdd = d.qdd;
      has_desired_ = true;
    }
  }
  // In floating point: a forged stamp near INT64_MIN/MAX must not overflow the difference.
  const double age = (static_cast<double>(now) - static_cast<double>(desired_msg_.source_time)) * 1e-9;
  if (has_desired_ && age <= options_.desired_timeout_s && age >= -options_.future_tolerance_s) {
    // The sample was meant for its source time: carry it to now along its own derivatives
    // (q_d is exogenous, so unlike a peer's state this closes no loop).
    record_.desired_q = desired_msg_.q + age * desired_msg_.qd + (0.5 * age * age) * desired_msg_.qdd;
    record_.desired_qd = desired_msg_.qd + age * desired_msg_.qdd;
    record_.desired_qdd = desired_msg_.qdd;
  } else if (local_trajectory_) {
    local_trajectory_->evaluate(transport::to_seconds(now - trajectory_start_), local_sample_);
    record_.desired_q = local_sample_.pos;
    record_.desired_qd = local_sample_.vel;
    record_.desired_qdd = local_sample_.acc;
    ++counters_.desired_fallbacks;
  } else {
    // Nothing usable: hold the last desired position (or, before any, where the arm is) at rest.
    if (has_desired_) {
      record_.desired_q = desired_msg_.q;
    } else if (counters_.steps == 0) {
      record_.desired_q = own_y_;
    }
    record_.desired_qd.setZero();
    record_.desired_qdd.setZero();
    ++counters_.desired_missing;
  }
}

void Agent::trip(SafeStopReason reason, TimeNs now, int joint, double value, double limit) noexcept {
  if (safe_stop_.tripped()) return;
  safe_stop_ = SafeStop{reason, now, counters_.steps, joint, value, limit};
  // Rest where the arm is now (in the coupling space); a non-finite position has no "where".
  if (own_y_.allFinite()) {
    hold_reference_.q = own_y_;
  } else {
    hold_reference_.q.setZero();
  }
  hold_reference_.qd.setZero();
  hold_reference_.qdd_base.setZero();
  hold_reference_.own_accel_gain.setZero();
  hold_reference_.qdd.setZero();
}

void Agent::check_own_state(const Measurement& m, TimeNs now) noexcept {
  if (m.status == MeasurementStatus::Stale) return trip(SafeStopReason::MeasurementStale, now);
  if (m.status == MeasurementStatus::Fault) return trip(SafeStopReason::HardwareFault, now);
  if (!m.q->allFinite() || !m.qd->allFinite()) {
    trip(SafeStopReason::StateNotFinite, now);
    return;
  }
  const auto& lim = options_.limits;
  for (Eigen::Index j = 0; j < dof_; ++j) {
    const double q = (*m.q)[j];
    const double qd = (*m.qd)[j];
    const int joint = static_cast<int>(j);
    if (lim.q_min.size() != 0 && q < lim.q_min[j]) return trip(SafeStopReason::JointLimit, now, joint, q, lim.q_min[j]);
    if (lim.q_max.size() != 0 && q > lim.q_max[j]) return trip(SafeStopReason::JointLimit, now, joint, q, lim.q_max[j]);
    if (lim.qd_max.size() != 0 && std::abs(qd) > lim.qd_max[j]) {
      return trip(SafeStopReason::VelocityLimit, now, joint, qd, lim.qd_max[j]);
    }
  }
}

void Agent::hold(const control::ControlInput& in, Vector& u, const Measurement& m) noexcept {
  control::ControlInput held = in;
  held.reference = &hold_reference_;
  hold_reference_.qdd.setZero();
  const bool ok = m.q->allFinite() && m.qd->allFinite() &&
                  tracker_->update(held, u, record_.qdd_expected, own_ydd_) == control::ControlStatus::Ok &&
                  u.allFinite();
  if (!ok) {
    // Even the hold cannot be computed (the state itself is garbage): command nothing at all
    // rather than anything derived from it.
    u.setZero();
    record_.qdd_expected.setZero();
    own_ydd_.setZero();
    ++counters_.hold_faults;
  }
}

StepStatus Agent::step(const Measurement& m, Vector& u) noexcept {
  const TimeNs now = clock_.now();
  own_.q = *m.q;
  own_.qd = *m.qd;
  tracker_->coordinates(*m.q, *m.qd, own_y_, own_yd_);
  check_own_state(m, now);

  transport::PeerEvent ev;
  while (net_.poll_peer_event(ev)) {
    if (ev.slot < peers_.size()) peers_[ev.slot].transport_up = ev.kind == transport::PeerEventKind::Up;
  }
  // The desired sample first: the reference prediction of the peers uses the current one.
  update_desired(now);
  history_.push(now, record_.desired_q, record_.desired_qd, record_.desired_qdd);
  int used = 0;
  for (std::size_t k = 0; k < peers_.size(); ++k) {
    Peer& p = peers_[k];
    update_peer(k, p, now);
    inputs_[k] = p.in_use ? control::PeerInput{&p.y, &p.yd, &p.ydd, p.weight} : control::PeerInput{};
    used += p.in_use ? 1 : 0;
  }

  builder_.compute(record_.desired_q, record_.desired_qd, record_.desired_qdd, own_y_, own_yd_, inputs_, reference_);

  control::ControlInput in;
  in.t = transport::to_seconds(now - trajectory_start_);
  in.q = m.q;
  in.qd = m.qd;
  in.qdd_measured = m.qdd;
  in.reference = &reference_;
  StepStatus status = StepStatus::Ok;
  if (!safe_stop_.tripped()) {
    if (tracker_->update(in, u, record_.qdd_expected, own_ydd_) != control::ControlStatus::Ok || !u.allFinite()) {
      ++counters_.controller_faults;
      trip(SafeStopReason::ControllerOutput, now);
      status = StepStatus::ControllerFault;
    }
  }
  // Also when another reason tripped first and the measurement was lost later.
  const bool lost = safe_stop_.measurement_lost() || m.status == MeasurementStatus::Stale ||
                    m.status == MeasurementStatus::Fault;
  if (lost) {
    // The arm's state is unknown: holding it would feed the controller a stale state. Command
    // nothing, and say nothing about it either (below): the driver's own stop takes the arm.
    u.setZero();
    record_.qdd_expected.setZero();
    own_ydd_.setZero();
    status = StepStatus::SafeStop;
  } else if (safe_stop_.tripped()) {
    hold(in, u, m);
    if (status == StepStatus::Ok) status = StepStatus::SafeStop;
  }

  // A sample due but not sent (the measurement lost) still takes its sequence number: the peers
  // count it as lost, which it is.
  const bool due = options_.state_every <= 1 || counters_.steps % static_cast<std::uint64_t>(options_.state_every) == 0;
  if (due) {
    ++own_.sequence;
    own_.source_time = now;
    own_.qdd = record_.qdd_expected;
    if (space_ == control::CouplingSpace::Task) {
      own_.x = own_y_;
      own_.xd = own_yd_;
      own_.xdd = own_ydd_;
    }
    if (!lost) net_.publish_state(own_);
  }

  ++counters_.steps;
  record_.time = now;
  record_.reference_q = safe_stop_.tripped() ? hold_reference_.q : reference_.q;
  record_.position = own_y_;
  record_.u = u;
  record_.peers_used = used;
  record_.status = status;
  return status;
}

}  // namespace robosync::agent
