#pragma once

// The impairment layer: wraps any Transport (a Fast DDS or Cyclone DDS endpoint, or the
// simulated network's) and applies the simulated network's per-link model (link_model.hpp) to
// what its reader receives, so a real run can see the same delay, jitter, loss, reordering and
// dropouts as `robosync sim` (swarm file: `network.apply_to_dds`, docs/impairment.md).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "robosync/transport/dds.hpp"
#include "robosync/transport/link_model.hpp"
#include "robosync/transport/transport.hpp"

namespace robosync::transport {

/// What the impairment layer applies to one robot's inbound links.
struct InboundImpairment {
  std::uint64_t seed = 1;               ///< the network seed (each link derives its own: link_seed)
  std::vector<LinkImpairment> peers;    ///< per peer slot: the link peer → this robot
  LinkImpairment desired;               ///< the link coordinator → this robot
  /// Intervals [from, to) on the clock, relative to set_origin(), in which this robot is cut
  /// off: it neither publishes nor receives (the simulation's `network.dropouts`).
  struct Window {
    TimeNs from = 0;
    TimeNs to = 0;
  };
  std::vector<Window> offline;
  /// Samples held per link at most: they are preallocated. Size it for (delay + jitter) / the
  /// sender's period, with room to spare; what does not fit is dropped and counted (overflow).
  std::size_t capacity = 64;
};

/// The held-sample ring size for samples sent every `period_s` on a link of impairment `link`:
/// twice what is in flight at the longest delay, and at least 16.
[[nodiscard]] std::size_t held_capacity(const LinkImpairment& link, double period_s) noexcept;

/// A Transport whose reader sees `inner`'s peer and desired samples through the link model.
///
/// Each call of latest_peer_state(slot) (the agent's step makes one per peer per period) first
/// looks at `inner`'s newest sample of that peer: a sample not seen before is offered to the
/// link peer → self at the clock's now (lost, or held until now + delay + jitter·u in a
/// preallocated pool), then the held samples whose time has come are released, the newest
/// arrival into the slot the caller reads. The base of the delay is therefore the instant the
/// reader first saw the sample (the real network's latency comes on top, and a sample is seen
/// at the first poll after it arrived: up to one period later), and release happens at the
/// caller's clock (the agent's). A sample that `inner` overwrote before the reader looked is
/// never seen: the loss draw applies to the samples that reach the reader. Liveliness events
/// and run-protocol traffic (clock probes included) pass through unchanged.
///
/// Real-time safe once warmed up: call warm_up() before the control loop (it sizes the held
/// copies from the samples `inner` holds), then nothing allocates.
class ImpairedTransport : public Transport {
 public:
  /// `inner` and `clock` must outlive this object. Throws std::invalid_argument when the
  /// per-peer list does not match inner's peers or an impairment is invalid.
  ImpairedTransport(Transport& inner, const Clock& clock, InboundImpairment config);

  /// Offline windows are relative to this instant (the run's start).
  void set_origin(TimeNs origin) noexcept { origin_ = origin; }
  /// Sizes every held copy like the samples `inner` holds now, or where it holds none like
  /// `state_like` / `desired_like` (peers and desired); allocates: call it before the loop.
  void warm_up(const StateMessage& state_like, const DesiredMessage& desired_like);
  [[nodiscard]] bool offline(TimeNs now) const noexcept;

  [[nodiscard]] const std::string& robot_id() const noexcept override { return inner_.robot_id(); }
  [[nodiscard]] std::span<const std::string> peer_ids() const noexcept override { return inner_.peer_ids(); }
  void publish_state(const StateMessage& state) noexcept override;
  bool latest_peer_state(std::size_t slot, StateMessage& out) noexcept override;
  bool poll_peer_event(PeerEvent& out) noexcept override { return inner_.poll_peer_event(out); }
  bool latest_desired(DesiredMessage& out) noexcept override;
  /// `inner`'s counters, with what the layer dropped (loss, dropouts, overflow) added to `lost`.
  [[nodiscard]] PeerLinkStats peer_stats(std::size_t slot) const noexcept override;

  /// The link model's counters of the link peer `slot` → self, and coordinator → self.
  [[nodiscard]] const LinkStats& link_stats(std::size_t slot) const { return peers_.at(slot).link.stats(); }
  [[nodiscard]] const LinkStats& desired_link_stats() const noexcept { return desired_.link.stats(); }
  [[nodiscard]] std::uint64_t suppressed_publishes() const noexcept { return suppressed_; }

 private:
  template <class Message>
  struct Inbound {
    LinkModel link;
    InFlightPool<Message> pool;
    Message scratch;  // inner's newest sample
    Message mailbox;  // what the reader sees
    bool has_mail = false;
    bool seen_any = false;
    std::uint64_t seen_incarnation = 0;
    std::uint64_t seen_sequence = 0;
  };

  template <class Message>
  void size_like(Inbound<Message>& in, const Message& proto);

  Transport& inner_;
  const Clock& clock_;
  InboundImpairment config_;
  TimeNs origin_ = 0;
  std::vector<Inbound<StateMessage>> peers_;
  Inbound<DesiredMessage> desired_;
  std::uint64_t suppressed_ = 0;
};

/// An AgentEndpoint (a DDS participant) whose Transport side goes through ImpairedTransport;
/// the run protocol (AgentChannel) is not impaired, so the coordinator's start and stop reach
/// every agent as without the layer.
class ImpairedEndpoint final : public AgentEndpoint {
 public:
  ImpairedEndpoint(std::unique_ptr<AgentEndpoint> inner, const Clock& clock, InboundImpairment config);

  [[nodiscard]] ImpairedTransport& impairment() noexcept { return impaired_; }
  [[nodiscard]] const ImpairedTransport& impairment() const noexcept { return impaired_; }

  [[nodiscard]] const std::string& robot_id() const noexcept override { return impaired_.robot_id(); }
  [[nodiscard]] std::span<const std::string> peer_ids() const noexcept override { return impaired_.peer_ids(); }
  void publish_state(const StateMessage& state) noexcept override { impaired_.publish_state(state); }
  bool latest_peer_state(std::size_t slot, StateMessage& out) noexcept override {
    return impaired_.latest_peer_state(slot, out);
  }
  bool poll_peer_event(PeerEvent& out) noexcept override { return impaired_.poll_peer_event(out); }
  bool latest_desired(DesiredMessage& out) noexcept override { return impaired_.latest_desired(out); }
  [[nodiscard]] PeerLinkStats peer_stats(std::size_t slot) const noexcept override { return impaired_.peer_stats(slot); }
  bool wait_peer_sample(std::uint64_t& seen, TimeNs timeout_ns) noexcept override {
    return inner_->wait_peer_sample(seen, timeout_ns);
  }

  bool latest_command(RunCommand& out) override { return inner_->latest_command(out); }
  void publish_status(const AgentStatus& status) override { inner_->publish_status(status); }
  [[nodiscard]] bool coordinator_alive() const override { return inner_->coordinator_alive(); }
  void answer_clock_probes(const Clock& clock, std::uint64_t incarnation) override {
    inner_->answer_clock_probes(clock, incarnation);
  }
  [[nodiscard]] std::uint64_t dropped_unknown_robot() const noexcept override { return inner_->dropped_unknown_robot(); }
  [[nodiscard]] std::uint64_t dropped_impersonating() const noexcept override { return inner_->dropped_impersonating(); }

 private:
  std::unique_ptr<AgentEndpoint> inner_;
  ImpairedTransport impaired_;
};

}  // namespace robosync::transport
