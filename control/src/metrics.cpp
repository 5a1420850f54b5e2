#include "robosync/control/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace robosync::control {

double max_or_nan(double a, double b) noexcept { return std::isnan(a) || std::isnan(b) ? std::nan("") : std::max(a, b); }

void ErrorStats::add(double e) noexcept {
  final = e;
  max = samples == 0 ? e : max_or_nan(max, e);
  sum_squares += e * e;
  ++samples;
}

double ErrorStats::rms() const noexcept {
  return samples > 0 ? std::sqrt(sum_squares / static_cast<double>(samples)) : 0.0;
}

SwarmMetrics::SwarmMetrics(const CouplingGraph& graph) {
  const int p = graph.robots();
  if (p < 1) throw std::invalid_argument("SwarmMetrics: the graph has no robots (need >= 1)");
  for (const auto& e : graph.edges()) {
    const std::pair<int, int> key{std::min(e.robot, e.peer), std::max(e.robot, e.peer)};
    if (std::find(edges_.begin(), edges_.end(), key) == edges_.end()) edges_.push_back(key);
  }
  std::sort(edges_.begin(), edges_.end());
  const auto n = static_cast<std::size_t>(p);
  tracking_.resize(n);
  sync_.resize(n);
  last_sync_.assign(n, 0.0);
  last_tracking_.assign(n, 0.0);
}

void SwarmMetrics::add(const std::vector<Vector>& q, const std::vector<Vector>& desired) {
  const std::size_t p = tracking_.size();
  if (q.size() != p || desired.size() != p) {
    std::ostringstream os;
    os << "SwarmMetrics::add: got " << q.size() << " positions and " << desired.size()
       << " desired positions, expected one per robot (" << p << ")";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 0; i < p; ++i) {
    if (q[i].size() != desired[i].size() || q[i].size() != q[0].size()) {
      std::ostringstream os;
      os << "SwarmMetrics::add: robot " << i << " has q of size " << q[i].size() << " and desired of size "
         << desired[i].size() << " (all must equal " << q[0].size() << ")";
      throw std::invalid_argument(os.str());
    }
  }
  std::fill(last_sync_.begin(), last_sync_.end(), 0.0);
  double swarm = 0.0;
  for (const auto& [i, j] : edges_) {
    const auto a = static_cast<std::size_t>(i);
    const auto b = static_cast<std::size_t>(j);
    const double e = (q[a] - q[b]).norm();
    last_sync_[a] = max_or_nan(last_sync_[a], e);
    last_sync_[b] = max_or_nan(last_sync_[b], e);
    swarm = max_or_nan(swarm, e);
  }
  for (std::size_t i = 0; i < p; ++i) {
    last_tracking_[i] = (q[i] - desired[i]).norm();
    tracking_[i].add(last_tracking_[i]);
    sync_[i].add(last_sync_[i]);
  }
  swarm_sync_.add(swarm);
}

}  // namespace robosync::control
