#pragma once

// The per-link network model shared by the simulated network (`robosync sim`, SimNetwork) and
// the impairment layer that wraps a real backend (ImpairedTransport, `network.apply_to_dds`):
// one model, so a sim run and a real run with the same swarm file apply the same impairment.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "robosync/transport/messages.hpp"

namespace robosync::transport {

/// Impairment of one directed link.
struct LinkImpairment {
  double delay_s = 0.0;   ///< fixed one-way delay
  double jitter_s = 0.0;  ///< extra delay, uniform in [0, jitter_s)
  double loss = 0.0;      ///< probability that a sample is lost, in [0, 1]
  bool reorder = false;   ///< false: a sample never overtakes an earlier one on the same link

  /// The longest a sample can be held: delay + jitter.
  [[nodiscard]] double max_delay_s() const noexcept { return delay_s + jitter_s; }
};

/// Throws std::invalid_argument naming the field when a value is negative, not finite, or
/// loss is outside [0, 1].
void validate(const LinkImpairment& link, const std::string& where);

/// Per-link counters.
struct LinkStats {
  std::uint64_t sent = 0;       ///< samples offered to the link
  std::uint64_t lost = 0;       ///< lost by the loss draw
  std::uint64_t delivered = 0;
  std::uint64_t dropped_offline = 0;  ///< not sent or not received because an end was offline
  std::uint64_t overflow = 0;   ///< dropped because the held-sample ring was full (impairment layer only)
};

/// The seed of the directed link from → to in a network seeded with `seed`: changing one link's
/// settings, or adding a robot, leaves every other link's draws alone.
[[nodiscard]] std::uint64_t link_seed(std::uint64_t seed, const std::string& from, const std::string& to) noexcept;

/// One directed link: its impairment, its own generator and counters. schedule() draws the
/// fate of one sample. Timing model: a sample offered at t arrives at t + delay + jitter·u,
/// u uniform in [0, 1); without `reorder` never before the previous arrival on the link.
class LinkModel {
 public:
  LinkModel() = default;
  LinkModel(std::uint64_t seed, const std::string& from, const std::string& to, const LinkImpairment& impairment);

  /// A link that starts drawing catches up on the draws it skipped (schedule()), so its stream
  /// is where it would have been had it drawn all along.
  void set_impairment(const LinkImpairment& impairment) noexcept;
  [[nodiscard]] const LinkImpairment& impairment() const noexcept { return impairment_; }
  [[nodiscard]] const LinkStats& stats() const noexcept { return stats_; }

  /// Draws the fate of one sample offered at `now`: false when lost, else its arrival time.
  bool schedule(TimeNs now, TimeNs& arrival) noexcept;
  /// A sequence number for samples in flight (ties in arrival are broken by it).
  std::uint64_t next_order() noexcept { return next_order_++; }

  void count_offline() noexcept { ++stats_.sent; ++stats_.dropped_offline; }
  void count_dropped_at_receiver() noexcept { ++stats_.dropped_offline; }
  void count_delivered() noexcept { ++stats_.delivered; }
  void count_overflow() noexcept { ++stats_.overflow; }

 private:
  LinkImpairment impairment_;
  std::mt19937_64 rng_;
  std::uint64_t owed_draws_ = 0;  ///< draws skipped while the link had neither loss nor jitter
  TimeNs last_arrival_ = 0;
  std::uint64_t next_order_ = 0;
  LinkStats stats_;
};

/// Samples in flight on one link. Entries are reused, so once warmed up sending and delivering
/// copy into existing storage. With a `limit` (> 0) the pool never grows past it (the impairment
/// layer preallocates it and counts what does not fit); without, it grows as needed (the
/// simulation: it reaches its steady size in the first periods).
template <class Message>
struct InFlightPool {
  struct Entry {
    bool used = false;
    TimeNs arrival = 0;
    std::uint64_t order = 0;
    Message msg;
  };
  std::vector<Entry> entries;
  std::size_t limit = 0;

  /// A free entry, or nullptr when the pool is full and may not grow.
  Entry* acquire() {
    for (auto& e : entries) {
      if (!e.used) return &e;
    }
    if (limit > 0 && entries.size() >= limit) return nullptr;
    entries.emplace_back();
    return &entries.back();
  }

  /// Offers `msg` to `link` at `now`: lost, dropped for want of room, or held until its arrival.
  void send(LinkModel& link, TimeNs now, const Message& msg) {
    TimeNs arrival = 0;
    if (!link.schedule(now, arrival)) return;
    Entry* e = acquire();
    if (e == nullptr) {
      link.count_overflow();
      return;
    }
    e->used = true;
    e->arrival = arrival;
    e->order = link.next_order();
    e->msg = msg;
  }

  /// Takes every entry due by `now` off the pool; returns the newest-arriving one (nullptr if
  /// none) and counts the rest as delivered. An offline receiver loses what arrives.
  const Message* deliver_due(TimeNs now, bool receiver_offline, LinkModel& link, TimeNs& newest_arrival) noexcept {
    const Entry* newest = nullptr;
    for (auto& e : entries) {
      if (!e.used || e.arrival > now) continue;
      e.used = false;
      if (receiver_offline) {
        link.count_dropped_at_receiver();
        continue;
      }
      link.count_delivered();
      if (newest == nullptr || e.arrival > newest->arrival || (e.arrival == newest->arrival && e.order > newest->order)) {
        newest = &e;
      }
    }
    if (newest == nullptr) return nullptr;
    newest_arrival = newest->arrival;
    return &newest->msg;
  }
};

}  // namespace robosync::transport
