#include "robosync/agent/agent.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace robosync::agent {

namespace {

bool all_finite(const Vector& v) noexcept { return v.allFinite(); }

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
    : clock_(clock),
      net_(net),
      controller_(std::move(controller)),
      options_(options),
      local_trajectory_(std::move(local_trajectory)),
      trajectory_start_(trajectory_start),
      dof_(controller_ ? controller_->dof() : 0),
      builder_(dof_ > 0 ? dof_ : 1, peer_gains, options.missing_peer_policy),
      reference_(dof_ > 0 ? dof_ : 1) {
  if (!controller_) throw std::invalid_argument("agent '" + net.robot_id() + "': no controller");
  if (peer_gains.size() != net.peer_ids().size()) {
    throw std::invalid_argument("agent '" + net.robot_id() + "': " + std::to_string(peer_gains.size()) +
                                " coupling gains for " + std::to_string(net.peer_ids().size()) + " peers");
  }
  check_option(options.peer_timeout_s, "peer_timeout", false);
  check_option(options.future_tolerance_s, "future_tolerance", true);
  check_option(options.rejoin_blend_s, "rejoin_blend", true);
  check_option(options.desired_timeout_s, "desired_timeout", false);
  if (local_trajectory_ && local_trajectory_->dim() != dof_) {
    throw std::invalid_argument("agent '" + net.robot_id() + "': trajectory has " +
                                std::to_string(local_trajectory_->dim()) + " coordinates, the arm " +
                                std::to_string(dof_) + " joints");
  }

  peers_.resize(peer_gains.size());
  for (auto& p : peers_) {
    for (auto* m : {&p.inbox, &p.accepted}) {
      m->q.setZero(dof_);
      m->qd.setZero(dof_);
      m->qdd.setZero(dof_);
      m->robot_id.reserve(64);
    }
    p.q.setZero(dof_);
    p.qd.setZero(dof_);
    p.qdd.setZero(dof_);
  }
  inputs_.resize(peers_.size());
  for (auto* d : {&desired_msg_, &desired_inbox_}) {
    d->q.setZero(dof_);
    d->qd.setZero(dof_);
    d->qdd.setZero(dof_);
  }
  local_sample_.pos.setZero(dof_);
  local_sample_.vel.setZero(dof_);
  local_sample_.acc.setZero(dof_);
  own_.robot_id = net.robot_id();
  own_.incarnation = options.incarnation;
  own_.sequence = options.initial_sequence;
  own_.q.setZero(dof_);
  own_.qd.setZero(dof_);
  own_.qdd.setZero(dof_);
  if (options.history_steps < 1) throw std::invalid_argument("agent option history_steps must be >= 1");
  history_.time.assign(static_cast<std::size_t>(options.history_steps), 0);
  history_.q.setZero(dof_, options.history_steps);
  history_.qd.setZero(dof_, options.history_steps);
  history_.qdd.setZero(dof_, options.history_steps);
  desired_q_then_.setZero(dof_);
  desired_qd_then_.setZero(dof_);
  desired_qdd_then_.setZero(dof_);
  record_.desired_q.setZero(dof_);
  record_.desired_qd.setZero(dof_);
  record_.desired_qdd.setZero(dof_);
  record_.reference_q.setZero(dof_);
  record_.u.setZero(dof_);
  record_.qdd_expected.setZero(dof_);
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
    const bool restarted = p.has_accepted && m.incarnation != p.accepted.incarnation;
    const bool fresh = !p.has_accepted || restarted || m.sequence > p.accepted.sequence;
    const bool seen = m.sequence == p.last_rejected_sequence && p.last_rejected_sequence != 0;
    if (fresh && !seen) {
      bool ok = true;
      if (m.robot_id != net_.peer_ids()[slot]) {
        ++counters_.dropped_wrong_id;
        ok = false;
      } else if (m.q.size() != dof_ || m.qd.size() != dof_ || m.qdd.size() != dof_) {
        ++counters_.dropped_dimension;
        ok = false;
      } else if (!all_finite(m.q) || !all_finite(m.qd) || !all_finite(m.qdd)) {
        ++counters_.dropped_nonfinite;
        ok = false;
      } else if (transport::to_seconds(m.source_time - now) > options_.future_tolerance_s) {
        ++counters_.dropped_future;
        ok = false;
      }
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
        p.accepted.incarnation = m.incarnation;
        p.accepted.sequence = m.sequence;
        p.accepted.source_time = m.source_time;
        p.accepted.q = m.q;
        p.accepted.qd = m.qd;
        p.accepted.qdd = m.qdd;
        p.has_accepted = true;
        ++counters_.samples_accepted;
      } else {
        p.last_rejected_sequence = m.sequence;
      }
    } else if (!fresh && m.sequence < p.accepted.sequence && m.sequence != p.last_rejected_sequence) {
      ++counters_.dropped_backwards;
      p.last_rejected_sequence = m.sequence;
    }
  }

  const TimeNs age = p.has_accepted ? now - p.accepted.source_time : 0;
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
  p.q = p.accepted.q;
  p.qd = p.accepted.qd;
  p.qdd = p.accepted.qdd;
  switch (options_.peer_prediction) {
    case PeerPrediction::None:
      break;
    case PeerPrediction::Taylor:
      p.q += dt * p.accepted.qd + (0.5 * dt * dt) * p.accepted.qdd;
      break;
    case PeerPrediction::Reference:
      if (history_.at(p.accepted.source_time, desired_q_then_, desired_qd_then_, desired_qdd_then_)) {
        p.q += record_.desired_q - desired_q_then_;
        p.qd += record_.desired_qd - desired_qd_then_;
        p.qdd += record_.desired_qdd - desired_qdd_then_;
      }
      break;
  }
}

void Agent::update_desired(TimeNs now) noexcept {
  if (net_.latest_desired(desired_inbox_) && (!has_desired_ || desired_inbox_.sequence != desired_msg_.sequence)) {
    const auto& d = desired_inbox_;
    if (d.q.size() != dof_ || d.qd.size() != dof_ || d.qdd.size() != dof_) {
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
  const double age = transport::to_seconds(now - desired_msg_.source_time);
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
      record_.desired_q = own_.q;
    }
    record_.desired_qd.setZero();
    record_.desired_qdd.setZero();
    ++counters_.desired_missing;
  }
}

StepStatus Agent::step(const Measurement& m, Vector& u) noexcept {
  const TimeNs now = clock_.now();
  own_.q = *m.q;
  own_.qd = *m.qd;

  transport::PeerEvent ev;
  while (net_.poll_peer_event(ev)) {
    if (ev.slot < peers_.size()) peers_[ev.slot].transport_up = ev.kind == transport::PeerEventKind::Up;
  }
  // q_d first: the reference prediction of the peers uses the current q_d.
  update_desired(now);
  history_.push(now, record_.desired_q, record_.desired_qd, record_.desired_qdd);
  int used = 0;
  for (std::size_t k = 0; k < peers_.size(); ++k) {
    Peer& p = peers_[k];
    update_peer(k, p, now);
    inputs_[k] = p.in_use ? control::PeerInput{&p.q, &p.qd, &p.qdd, p.weight} : control::PeerInput{};
    used += p.in_use ? 1 : 0;
  }

  builder_.compute(record_.desired_q, record_.desired_qd, record_.desired_qdd, *m.q, *m.qd, inputs_, reference_);

  control::ControlInput in;
  in.t = transport::to_seconds(now - trajectory_start_);
  in.q = m.q;
  in.qd = m.qd;
  in.qdd_measured = m.qdd;
  in.reference = &reference_;
  StepStatus status = StepStatus::Ok;
  if (controller_->update(in, u, record_.qdd_expected) != control::ControlStatus::Ok) {
    u.setZero();
    record_.qdd_expected = *m.qdd;
    ++counters_.controller_faults;
    status = StepStatus::ControllerFault;
  }

  ++own_.sequence;
  own_.source_time = now;
  own_.qdd = record_.qdd_expected;
  net_.publish_state(own_);

  ++counters_.steps;
  record_.time = now;
  record_.reference_q = reference_.q;
  record_.u = u;
  record_.peers_used = used;
  record_.status = status;
  return status;
}

}  // namespace robosync::agent
