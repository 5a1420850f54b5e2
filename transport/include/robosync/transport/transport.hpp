#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "robosync/transport/clock_exchange.hpp"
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

/// Receive-side counters of one peer slot, as the transport sees them.
struct PeerLinkStats {
  std::uint64_t received = 0;  ///< samples that arrived from the peer
  std::uint64_t lost = 0;      ///< gaps in its sequence numbers (within one incarnation)
  std::uint64_t deadline_missed = 0;
  /// Samples from a second writer claiming the peer's id while its first one was alive (two
  /// agents with one robot id, or an impostor): dropped, never mixed into the peer's stream.
  std::uint64_t duplicate = 0;
  /// Samples whose sequence number did not advance within the writer's incarnation (replayed
  /// or reordered): dropped before they could overwrite a newer one.
  std::uint64_t backwards = 0;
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
  /// What arrived from peer `slot` and what was lost on the way (zeros where not tracked).
  [[nodiscard]] virtual PeerLinkStats peer_stats(std::size_t /*slot*/) const noexcept { return {}; }
  /// Blocks until a peer sample beyond `seen` arrived (a count of all samples filed from every
  /// peer; updated here) or `timeout_ns` passed; false on timeout or where the backend cannot
  /// wait. NOT for the control step, which never blocks: for event-driven readers (the latency
  /// measurement's echo, `robosync latency`), so they need not spin on latest_peer_state().
  virtual bool wait_peer_sample(std::uint64_t& /*seen*/, TimeNs /*timeout_ns*/) noexcept { return false; }
};

/// The coordinator's side: distributes the desired trajectory.
class DesiredPublisher {
 public:
  virtual ~DesiredPublisher() = default;
  virtual void publish_desired(const DesiredMessage& sample) noexcept = 0;
};


/// An agent's side of the run protocol (distributed runs only; `robosync sim` needs none).
class AgentChannel {
 public:
  virtual ~AgentChannel() = default;
  /// Copies the newest command into `out`; false when none has arrived.
  virtual bool latest_command(RunCommand& out) = 0;
  virtual void publish_status(const AgentStatus& status) = 0;
  /// Whether the coordinator's writers are alive (matched and within their lease).
  [[nodiscard]] virtual bool coordinator_alive() const = 0;
  /// From now on answers the coordinator's clock probes (clock_exchange.hpp) from the thread that
  /// receives them, stamping arrival and answer with `clock`: it must outlive the endpoint and be
  /// safe to read from the middleware's threads. Without this call probes go unanswered.
  virtual void answer_clock_probes(const Clock& clock, std::uint64_t incarnation) = 0;
};

/// The coordinator's side of the run protocol.
class CoordinatorChannel : public DesiredPublisher {
 public:
  virtual void publish_command(const RunCommand& command) = 0;
  /// The newest status of every agent heard from, in no particular order.
  [[nodiscard]] virtual std::vector<AgentStatus> statuses() = 0;

  /// The clock the exchanges are stamped with (t1 and t4): call once, before the first probe;
  /// it must outlive the channel and be safe to read from the middleware's threads.
  virtual void use_clock(const Clock& clock) = 0;
  /// Sends clock probe `seq` to every agent, stamped with the clock's now; returns that stamp (t1).
  virtual TimeNs send_clock_probe(std::uint64_t seq) = 0;
  /// Moves the exchanges completed since the last call into `out` (appended), oldest first.
  virtual void take_clock_exchanges(std::vector<ClockExchange>& out) = 0;

  /// Statuses and clock answers dropped because they named another robot than the one whose
  /// partition (and permissions) they came by; always 0 without per-robot partitions.
  [[nodiscard]] virtual std::uint64_t dropped_impersonating() const noexcept = 0;
};

}  // namespace robosync::transport
