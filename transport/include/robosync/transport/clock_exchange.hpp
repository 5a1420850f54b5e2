#pragma once

// The swarm's clock check (docs/hosts.md, "Clock check"): the coordinator sends a probe stamped
// t1 on its swarm clock, an agent stamps its arrival t2 and its answer's departure t3 on its own,
// the coordinator stamps the answer's arrival t4. As in NTP (RFC 5905, 8): the agent's clock
// minus the coordinator's is θ = ((t2 − t1) + (t3 − t4)) / 2 and the round trip δ = (t4 − t1) −
// (t3 − t2); the true offset lies within θ ± δ/2 whatever the asymmetry of the two paths. No
// middleware here: the DDS backends carry the stamps, this file only does the arithmetic.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "robosync/transport/messages.hpp"

namespace robosync::transport {

class Clock;  // transport.hpp

/// One probe and its answer: the four stamps [ns, each on its side's swarm clock].
struct ClockExchange {
  std::string robot_id;
  std::uint64_t incarnation = 0;
  std::uint64_t seq = 0;  ///< the probe's number
  TimeNs t1 = 0;          ///< probe sent (coordinator)
  TimeNs t2 = 0;          ///< probe received (agent)
  TimeNs t3 = 0;          ///< answer sent (agent)
  TimeNs t4 = 0;          ///< answer received (coordinator)

  /// θ: the agent's clock minus the coordinator's.
  [[nodiscard]] TimeNs offset() const noexcept { return ((t2 - t1) + (t3 - t4)) / 2; }
  /// δ: time on the wire, both ways (the agent's time between t2 and t3 left out).
  [[nodiscard]] TimeNs round_trip() const noexcept { return (t4 - t1) - (t3 - t2); }
};

/// One agent's clock as the coordinator estimates it: NTP's clock filter, the offset of the
/// exchange with the smallest round trip among the last `window` (the least queued exchange has
/// the smallest error bound, δ/2). Exchanges that cannot be (δ < 0: a stamp from another
/// incarnation or a stepped clock) are dropped and counted.
class ClockFilter {
 public:
  static constexpr std::size_t kDefaultWindow = 8;
  /// Exchanges before the estimate is trusted: enough that one of them is rarely queued.
  static constexpr std::size_t kTrustedAfter = 4;

  ClockFilter() : ClockFilter(kDefaultWindow) {}
  explicit ClockFilter(std::size_t window);

  /// Returns false (and counts it) for an exchange that cannot be.
  bool add(const ClockExchange& e);

  [[nodiscard]] bool trusted() const noexcept { return samples_ >= kTrustedAfter; }
  [[nodiscard]] std::size_t samples() const noexcept { return samples_; }
  [[nodiscard]] std::size_t rejected() const noexcept { return rejected_; }
  /// The estimate (0 before the first exchange).
  [[nodiscard]] TimeNs offset() const noexcept;
  [[nodiscard]] TimeNs round_trip() const noexcept;
  /// How far beyond `tolerance` the offset is for certain: |θ| − δ/2 − tolerance (≤ 0: within,
  /// or not provably beyond it).
  [[nodiscard]] TimeNs excess(TimeNs tolerance) const noexcept;

 private:
  [[nodiscard]] const ClockExchange* best() const noexcept;
  std::size_t window_;
  std::vector<ClockExchange> recent_;  // a ring of window_ exchanges
  std::size_t next_ = 0;
  std::size_t samples_ = 0;
  std::size_t rejected_ = 0;
};

/// The coordinator's inbox of completed exchanges, for the DDS backends: the middleware's receive
/// thread stamps an answer's arrival t4 and files it, the coordinator's loop takes them.
class ClockExchangeInbox {
 public:
  /// The clock of t1 and t4; it must outlive the inbox and be safe to read from any thread.
  void use_clock(const Clock& clock) noexcept { clock_.store(&clock, std::memory_order_release); }
  [[nodiscard]] const Clock* clock() const noexcept { return clock_.load(std::memory_order_acquire); }
  /// Stamps t4 now and files the answer; ignored before use_clock().
  void file(const char* robot_id, std::uint64_t incarnation, std::uint64_t seq, TimeNs t1, TimeNs t2, TimeNs t3);
  /// Moves what was filed since the last call into `out` (appended), oldest first.
  void take(std::vector<ClockExchange>& out);

 private:
  std::atomic<const Clock*> clock_{nullptr};
  std::mutex mutex_;
  std::vector<ClockExchange> done_;
};

}  // namespace robosync::transport
