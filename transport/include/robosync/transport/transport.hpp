#pragma once

#include <span>
#include <string>

#include "robosync/transport/messages.hpp"

namespace robosync::transport {

/// A source of time for an agent (virtual in simulation, a steady clock in a process).
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual TimeNs now() const noexcept = 0;
};

/// A clock that only moves when told to: `robosync sim`'s virtual time.
class ManualClock final : public Clock {
 public:
  [[nodiscard]] TimeNs now() const noexcept override { return now_; }
  void set(TimeNs t) noexcept { now_ = t; }

 private:
  TimeNs now_ = 0;
};

/// What one agent needs from the network (Drake's LcmInterface pattern: the agent depends on
/// this interface only; backends adapt a middleware to it). An endpoint is created for one
/// robot with the ordered list of its peers; peers are then addressed by slot index so the
/// control step never compares strings.
///
/// Receive semantics are "latest sample": each slot holds the newest sample that arrived from
/// that peer (a late, reordered sample may overwrite a newer one: the agent's validator drops
/// sequence numbers that go backwards). All calls are non-blocking and must not allocate once
/// the endpoint has warmed up, since the agent calls them from its real-time step.
class Transport {
 public:
  virtual ~Transport() = default;

  [[nodiscard]] virtual const std::string& robot_id() const noexcept = 0;
  [[nodiscard]] virtual std::span<const std::string> peer_ids() const noexcept = 0;

  virtual void publish_state(const StateMessage& state) noexcept = 0;
  /// Copies the newest sample of peer `slot` into `out`; false when none ever arrived.
  virtual bool latest_peer_state(std::size_t slot, StateMessage& out) noexcept = 0;
  /// Pops the oldest pending liveliness event; false when there is none.
  virtual bool poll_peer_event(PeerEvent& out) noexcept = 0;
  /// Copies the newest desired-trajectory sample into `out`; false when none ever arrived.
  virtual bool latest_desired(DesiredMessage& out) noexcept = 0;
};

/// The coordinator's side: distributes the desired trajectory.
class DesiredPublisher {
 public:
  virtual ~DesiredPublisher() = default;
  virtual void publish_desired(const DesiredMessage& sample) noexcept = 0;
};

}  // namespace robosync::transport
