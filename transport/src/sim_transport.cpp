#include "robosync/transport/sim_transport.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace robosync::transport {

struct SimNetwork::Link : LinkModel {
  using LinkModel::LinkModel;
};

struct SimNetwork::Node {
  std::string id;
  std::vector<std::string> peers;
  bool offline = false;
  std::uint64_t published = 0;

  // Mailboxes, one per peer slot.
  std::vector<StateMessage> mailbox;
  std::vector<bool> has_mail;
  std::vector<TimeNs> last_arrival;
  std::vector<bool> up;
  DesiredMessage desired;
  bool has_desired = false;

  // Liveliness events: a ring buffer sized once; on overflow the oldest event is overwritten.
  std::vector<PeerEvent> events;
  std::size_t event_head = 0;
  std::size_t event_count = 0;

  // Where this node's samples go: (receiver, slot there, link).
  struct Route {
    Node* to;
    std::size_t slot;
    Link* link;
    InFlightPool<StateMessage>* pool;
  };
  std::vector<Route> routes;
  // Samples in flight towards this node, per slot, and the desired samples.
  std::vector<InFlightPool<StateMessage>> inbound;
  std::vector<Link*> inbound_link;  // nullptr until the peer has connected
  InFlightPool<DesiredMessage> inbound_desired;
  Link* desired_link = nullptr;

  void push_event(const PeerEvent& e) {
    if (event_count == events.size()) {
      event_head = (event_head + 1) % events.size();
      --event_count;
    }
    events[(event_head + event_count) % events.size()] = e;
    ++event_count;
  }
};

class SimNetwork::Coordinator final : public DesiredPublisher {
 public:
  explicit Coordinator(SimNetwork& net) : net_(net) {}
  void publish_desired(const DesiredMessage& sample) noexcept override {
    for (auto& node : net_.nodes_) {
      Link& l = *node->desired_link;
      if (node->offline) {
        l.count_offline();
        continue;
      }
      node->inbound_desired.send(l, net_.now_, sample);
    }
  }

 private:
  SimNetwork& net_;
};

class SimEndpoint final : public Transport {
 public:
  SimEndpoint(SimNetwork& net, SimNetwork::Node& node) : net_(net), node_(node) {}

  [[nodiscard]] const std::string& robot_id() const noexcept override { return node_.id; }
  [[nodiscard]] std::span<const std::string> peer_ids() const noexcept override { return node_.peers; }

  void publish_state(const StateMessage& state) noexcept override { net_.send_state(node_, state); }

  bool latest_peer_state(std::size_t slot, StateMessage& out) noexcept override {
    if (slot >= node_.mailbox.size() || !node_.has_mail[slot]) return false;
    out = node_.mailbox[slot];
    return true;
  }

  bool poll_peer_event(PeerEvent& out) noexcept override {
    if (node_.event_count == 0) return false;
    out = node_.events[node_.event_head];
    node_.event_head = (node_.event_head + 1) % node_.events.size();
    --node_.event_count;
    return true;
  }

  bool latest_desired(DesiredMessage& out) noexcept override {
    if (!node_.has_desired) return false;
    out = node_.desired;
    return true;
  }

 private:
  SimNetwork& net_;
  SimNetwork::Node& node_;
};

SimNetwork::SimNetwork(std::uint64_t seed, double lease_s, LinkImpairment default_link)
    : seed_(seed), lease_(from_seconds(lease_s)), default_link_(default_link),
      coordinator_(std::make_unique<Coordinator>(*this)) {
  if (!std::isfinite(lease_s) || lease_s <= 0.0) {
    throw std::invalid_argument("network lease must be a finite number > 0 s, got " + std::to_string(lease_s));
  }
  validate(default_link, "network default link");
}

SimNetwork::~SimNetwork() = default;

void SimNetwork::set_link(const std::string& from, const std::string& to, const LinkImpairment& l) {
  validate(l, "network link " + from + " -> " + to);
  overrides_[{from, to}] = l;
  if (auto it = links_.find({from, to}); it != links_.end()) it->second->set_impairment(l);
}

SimNetwork::Link& SimNetwork::link(const std::string& from, const std::string& to) {
  auto& slot = links_[{from, to}];
  if (!slot) {
    auto it = overrides_.find({from, to});
    slot = std::make_unique<Link>(seed_, from, to, it != overrides_.end() ? it->second : default_link_);
  }
  return *slot;
}

std::unique_ptr<Transport> SimNetwork::connect(const std::string& id, std::vector<std::string> peers) {
  if (id == kCoordinatorId) throw std::invalid_argument("robot id '" + id + "' is reserved for the coordinator");
  if (by_id_.count(id) != 0) throw std::invalid_argument("robot id '" + id + "' is connected twice");
  auto node = std::make_unique<Node>();
  node->id = id;
  node->peers = std::move(peers);
  const std::size_t slots = node->peers.size();
  node->mailbox.resize(slots);
  node->has_mail.assign(slots, false);
  node->last_arrival.assign(slots, 0);
  node->up.assign(slots, false);
  node->inbound.resize(slots);
  node->inbound_link.assign(slots, nullptr);
  node->events.resize(4 * slots + 16);
  node->desired_link = &link(kCoordinatorId, id);
  Node* me = node.get();
  nodes_.push_back(std::move(node));
  by_id_[id] = me;

  // The routes this node completes, in O(its degree) rather than by rebuilding all of them
  // (O(N²) per connect, minutes for 1,000 robots). Each sender's routes stay in the order of
  // the receivers' connection, as a full rebuild would put them.
  auto route = [&](Node& from, Node& to, std::size_t slot) {
    Link* l = &link(from.id, to.id);
    from.routes.push_back({&to, slot, l, &to.inbound[slot]});
    to.inbound_link[slot] = l;
  };
  for (std::size_t s = 0; s < slots; ++s) {
    listeners_[me->peers[s]].emplace_back(me, s);
    if (auto it = by_id_.find(me->peers[s]); it != by_id_.end() && it->second != me) route(*it->second, *me, s);
  }
  if (auto it = listeners_.find(id); it != listeners_.end()) {
    for (const auto& [to, slot] : it->second) route(*me, *to, slot);  // itself too, if it listens to itself
  }
  return std::make_unique<SimEndpoint>(*this, *me);
}

DesiredPublisher& SimNetwork::coordinator() noexcept { return *coordinator_; }

void SimNetwork::set_offline(const std::string& id, bool is_offline) {
  for (auto& n : nodes_) {
    if (n->id == id) {
      n->offline = is_offline;
      return;
    }
  }
  throw std::invalid_argument("no robot '" + id + "' on the simulated network");
}

bool SimNetwork::offline(const std::string& id) const {
  for (const auto& n : nodes_) {
    if (n->id == id) return n->offline;
  }
  throw std::invalid_argument("no robot '" + id + "' on the simulated network");
}

void SimNetwork::send_state(Node& from, const StateMessage& msg) {
  ++from.published;
  for (auto& r : from.routes) {
    if (from.offline) {
      r.link->count_offline();
      continue;
    }
    r.pool->send(*r.link, now_, msg);
  }
}

void SimNetwork::deliver_until(TimeNs now) {
  now_ = now;
  for (auto& node : nodes_) {
    for (std::size_t s = 0; s < node->peers.size(); ++s) {
      TimeNs arrival = 0;
      const StateMessage* m = nullptr;
      if (Link* l = node->inbound_link[s]) m = node->inbound[s].deliver_due(now, node->offline, *l, arrival);
      if (m != nullptr) {
        node->mailbox[s] = *m;
        node->has_mail[s] = true;
        node->last_arrival[s] = arrival;
        if (!node->up[s]) {
          node->up[s] = true;
          node->push_event({s, PeerEventKind::Up, now});
        }
      }
      if (node->up[s] && now - node->last_arrival[s] > lease_) {
        node->up[s] = false;
        node->push_event({s, PeerEventKind::Down, now});
      }
    }
    TimeNs arrival = 0;
    if (const DesiredMessage* d = node->inbound_desired.deliver_due(now, node->offline, *node->desired_link, arrival)) {
      node->desired = *d;
      node->has_desired = true;
    }
  }
}

LinkStats SimNetwork::stats(const std::string& from, const std::string& to) const {
  auto it = links_.find({from, to});
  return it == links_.end() ? LinkStats{} : it->second->stats();
}

}  // namespace robosync::transport
