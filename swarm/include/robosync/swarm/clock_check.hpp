#pragma once

// The coordinator's check of the swarm's clocks (docs/hosts.md, "Clock check"): from the
// four-stamp exchanges (transport/clock_exchange.hpp) an estimate per robot, the refusal to start
// when a robot's clock is beyond `clock.tolerance`, the news during the run when one drifts past
// it and back, and what coordinator.json and summary.json say about it. No middleware here: the
// coordinator feeds it what its channel received.

#include <array>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "robosync/swarm/swarm_spec.hpp"
#include "robosync/transport/clock_exchange.hpp"

namespace robosync::swarm {

class ClockCheck {
 public:
  /// Exchanges kept per robot for coordinator.json (the figures of docs/hosts.md come from them).
  static constexpr std::size_t kKeptExchanges = 4096;

  explicit ClockCheck(const SwarmSpec& spec);

  /// Files the exchanges of the coordinator's channel; `now` is the coordinator's swarm time.
  /// Exchanges of robots not in the swarm, and answers to probes this coordinator did not send
  /// (another coordinator's, or older than the last kRememberedProbes), are counted and dropped;
  /// a robot's new incarnation (a restarted agent, perhaps on another host) starts its estimate
  /// over.
  void add(const std::vector<transport::ClockExchange>& exchanges, transport::TimeNs now);
  /// Probe `seq` went out stamped `t1` (the first one starts the clock of the time to a trusted
  /// estimate).
  void probe_sent(std::uint64_t seq, transport::TimeNs t1);
  static constexpr std::size_t kRememberedProbes = 64;

  /// Robots without a trusted estimate yet (ClockFilter::kTrustedAfter exchanges), in swarm order.
  [[nodiscard]] std::vector<std::string> untrusted() const;
  /// One line per robot whose clock is beyond the tolerance for certain (|θ| − δ/2 > tolerance):
  /// the robot, its offset and what to do. Empty: the run may start.
  [[nodiscard]] std::vector<std::string> refusals() const;
  /// During the run: a line for every robot that went beyond the tolerance or came back within
  /// it since the last call (`t_s`: the run's time, for the log).
  [[nodiscard]] std::vector<std::string> news(double t_s);

  /// coordinator.json's "clock" (swarm-wide) and agents.<id>.clock (per robot).
  [[nodiscard]] nlohmann::json swarm_json() const;
  [[nodiscard]] nlohmann::json robot_json(const std::string& id) const;

 private:
  struct Robot {
    transport::ClockFilter filter;
    std::uint64_t incarnation = 0;
    std::optional<transport::TimeNs> first_answer_at;  // coordinator swarm time
    std::optional<transport::TimeNs> trusted_at;
    transport::TimeNs max_abs_offset = 0;         // of the trusted estimate, over the run
    bool beyond = false;                          // as last reported by news()
    std::uint64_t beyond_reports = 0;
    // [t since the first probe s, offset µs, round trip µs, the agent's t3 − t2 µs]
    std::vector<std::array<double, 4>> kept;
  };
  [[nodiscard]] std::string describe(const std::string& id, const Robot& r) const;

  std::vector<std::string> order_;
  std::map<std::string, Robot> robots_;
  transport::TimeNs tolerance_;
  std::optional<transport::TimeNs> first_probe_;
  std::map<std::uint64_t, transport::TimeNs> sent_;  // the last kRememberedProbes: seq → t1
  std::uint64_t probes_ = 0;
  std::uint64_t foreign_ = 0;
  std::uint64_t stale_ = 0;
};

}  // namespace robosync::swarm
