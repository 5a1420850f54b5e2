#include "robosync/transport/impaired_transport.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "robosync/transport/sim_transport.hpp"

namespace robosync::transport {

namespace {

bool is_new(const StateMessage& m, bool seen_any, std::uint64_t incarnation, std::uint64_t sequence) noexcept {
  return !seen_any || m.incarnation != incarnation || m.sequence != sequence;
}
bool is_new(const DesiredMessage& m, bool seen_any, std::uint64_t /*incarnation*/, std::uint64_t sequence) noexcept {
  return !seen_any || m.sequence != sequence;
}
std::uint64_t incarnation_of(const StateMessage& m) noexcept { return m.incarnation; }
std::uint64_t incarnation_of(const DesiredMessage& /*m*/) noexcept { return 0; }

}  // namespace

std::size_t held_capacity(const LinkImpairment& link, double period_s) noexcept {
  if (!(period_s > 0.0)) return 16;
  const double in_flight = std::ceil(link.max_delay_s() / period_s) + 1.0;
  return std::max<std::size_t>(16, static_cast<std::size_t>(2.0 * std::min(in_flight, 1e6)));
}

ImpairedTransport::ImpairedTransport(Transport& inner, const Clock& clock, InboundImpairment config)
    : inner_(inner), clock_(clock), config_(std::move(config)) {
  const auto ids = inner_.peer_ids();
  if (config_.peers.size() != ids.size()) {
    throw std::invalid_argument("impairment of robot '" + inner_.robot_id() + "': " + std::to_string(config_.peers.size()) +
                                " inbound links for " + std::to_string(ids.size()) + " peers");
  }
  if (config_.capacity == 0) throw std::invalid_argument("impairment: capacity must be at least 1 sample per link");
  for (const auto& w : config_.offline) {
    if (w.to <= w.from) throw std::invalid_argument("impairment: an offline window must end after it begins");
  }
  peers_.resize(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    validate(config_.peers[k], "impairment of link " + ids[k] + " -> " + inner_.robot_id());
    // The same seed derivation as SimNetwork: with the same swarm seed a link draws the same stream.
    peers_[k].link = LinkModel(config_.seed, ids[k], inner_.robot_id(), config_.peers[k]);
    peers_[k].pool.entries.resize(config_.capacity);
    peers_[k].pool.limit = config_.capacity;
  }
  validate(config_.desired, "impairment of link coordinator -> " + inner_.robot_id());
  desired_.link = LinkModel(config_.seed, SimNetwork::kCoordinatorId, inner_.robot_id(), config_.desired);
  desired_.pool.entries.resize(config_.capacity);
  desired_.pool.limit = config_.capacity;
}

template <class Message>
void ImpairedTransport::size_like(Inbound<Message>& in, const Message& proto) {
  in.scratch = proto;
  in.mailbox = proto;
  for (auto& e : in.pool.entries) e.msg = proto;
  if constexpr (std::is_same_v<Message, StateMessage>) {
    for (auto* m : {&in.scratch, &in.mailbox}) m->robot_id.reserve(64);
    for (auto& e : in.pool.entries) e.msg.robot_id.reserve(64);
  }
}

void ImpairedTransport::warm_up(const StateMessage& state_like, const DesiredMessage& desired_like) {
  StateMessage proto;
  for (std::size_t k = 0; k < peers_.size(); ++k) size_like(peers_[k], inner_.latest_peer_state(k, proto) ? proto : state_like);
  DesiredMessage d;
  size_like(desired_, inner_.latest_desired(d) ? d : desired_like);
}

bool ImpairedTransport::offline(TimeNs now) const noexcept {
  const TimeNs t = now - origin_;
  return std::any_of(config_.offline.begin(), config_.offline.end(), [t](const auto& w) { return t >= w.from && t < w.to; });
}

void ImpairedTransport::publish_state(const StateMessage& state) noexcept {
  if (offline(clock_.now())) {
    ++suppressed_;
    return;
  }
  inner_.publish_state(state);
}

namespace {

/// Looks at `inner`'s newest sample (via `fetch`), offers a new one to the link, releases what
/// is due. Shared by the peer and the desired streams.
template <class In, class Fetch>
void pump(In& in, TimeNs now, bool cut_off, Fetch&& fetch) noexcept {
  if (fetch(in.scratch) && is_new(in.scratch, in.seen_any, in.seen_incarnation, in.seen_sequence)) {
    in.seen_any = true;
    in.seen_incarnation = incarnation_of(in.scratch);
    in.seen_sequence = in.scratch.sequence;
    if (cut_off) {
      in.link.count_offline();
    } else {
      in.pool.send(in.link, now, in.scratch);
    }
  }
  TimeNs arrival = 0;
  if (const auto* m = in.pool.deliver_due(now, cut_off, in.link, arrival)) {
    in.mailbox = *m;
    in.has_mail = true;
  }
}

}  // namespace

bool ImpairedTransport::latest_peer_state(std::size_t slot, StateMessage& out) noexcept {
  if (slot >= peers_.size()) return false;
  auto& in = peers_[slot];
  const TimeNs now = clock_.now();
  pump(in, now, offline(now), [&](StateMessage& m) { return inner_.latest_peer_state(slot, m); });
  if (!in.has_mail) return false;
  out = in.mailbox;
  return true;
}

bool ImpairedTransport::latest_desired(DesiredMessage& out) noexcept {
  const TimeNs now = clock_.now();
  pump(desired_, now, offline(now), [&](DesiredMessage& m) { return inner_.latest_desired(m); });
  if (!desired_.has_mail) return false;
  out = desired_.mailbox;
  return true;
}

PeerLinkStats ImpairedTransport::peer_stats(std::size_t slot) const noexcept {
  PeerLinkStats s = inner_.peer_stats(slot);
  if (slot < peers_.size()) {
    const auto& l = peers_[slot].link.stats();
    s.lost += l.lost + l.dropped_offline + l.overflow;
  }
  return s;
}

ImpairedEndpoint::ImpairedEndpoint(std::unique_ptr<AgentEndpoint> inner, const Clock& clock, InboundImpairment config)
    : inner_(std::move(inner)), impaired_(*inner_, clock, std::move(config)) {}

}  // namespace robosync::transport
