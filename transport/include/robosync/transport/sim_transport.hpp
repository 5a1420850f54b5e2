#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "robosync/transport/link_model.hpp"
#include "robosync/transport/transport.hpp"

namespace robosync::transport {

class SimEndpoint;

/// An in-process network for `robosync sim`: every robot gets an endpoint, the coordinator
/// publishes desired samples, and deliver_until() moves the samples whose arrival time has come
/// into the receivers' mailboxes. Delay, jitter and loss are drawn from one generator per
/// directed link, seeded from the network seed and the link's endpoints' names, so a run is
/// bit-for-bit reproducible and changing one link's settings leaves the others' draws alone.
///
/// Timing model: a sample published at t with delay d arrives at t + d and is visible from the
/// first deliver_until(T) with T ≥ t + d. The simulation delivers before the agents step and
/// they publish after computing, so a peer sample is at least one control period old.
///
/// Liveliness: a peer is Up from the first sample that arrives and Down when nothing arrived
/// for `lease` (as a DDS liveliness lease would). A robot set offline neither sends nor receives
/// (a crashed or cut-off agent).
class SimNetwork {
 public:
  static constexpr const char* kCoordinatorId = "coordinator";

  SimNetwork(std::uint64_t seed, double lease_s, LinkImpairment default_link = {});
  ~SimNetwork();
  SimNetwork(const SimNetwork&) = delete;
  SimNetwork& operator=(const SimNetwork&) = delete;

  /// Overrides the impairment of the directed link from → to (either may be kCoordinatorId).
  void set_link(const std::string& from, const std::string& to, const LinkImpairment& link);

  /// Creates the endpoint of robot `id`, coupled to `peers` (in slot order). Its lifetime must
  /// not exceed the network's. Throws std::invalid_argument on a duplicate id.
  std::unique_ptr<Transport> connect(const std::string& id, std::vector<std::string> peers);

  /// The coordinator's publisher (reaches every connected robot).
  [[nodiscard]] DesiredPublisher& coordinator() noexcept;

  /// Takes robot `id` off the network (true) or back on (false).
  void set_offline(const std::string& id, bool offline);
  [[nodiscard]] bool offline(const std::string& id) const;

  /// Delivers every sample due by `now` and raises liveliness events.
  void deliver_until(TimeNs now);

  /// Counters of the directed link from → to (zeros if that link never carried anything).
  [[nodiscard]] LinkStats stats(const std::string& from, const std::string& to) const;

 private:
  friend class SimEndpoint;
  struct Link;
  struct Node;
  class Coordinator;

  Link& link(const std::string& from, const std::string& to);
  void send_state(Node& from, const StateMessage& msg);

  std::uint64_t seed_;
  TimeNs lease_;
  LinkImpairment default_link_;
  std::map<std::pair<std::string, std::string>, LinkImpairment> overrides_;
  std::map<std::pair<std::string, std::string>, std::unique_ptr<Link>> links_;
  std::vector<std::unique_ptr<Node>> nodes_;
  std::unordered_map<std::string, Node*> by_id_;
  /// Who listens to a robot id: (receiver, its slot), in the order the receivers connected.
  std::unordered_map<std::string, std::vector<std::pair<Node*, std::size_t>>> listeners_;
  std::unique_ptr<Coordinator> coordinator_;
  TimeNs now_ = 0;
};

}  // namespace robosync::transport
