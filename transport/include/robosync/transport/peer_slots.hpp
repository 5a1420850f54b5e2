#pragma once

// The receive-side bookkeeping every DDS backend shares, vendor-neutral: peer slots by robot id
// (own samples ignored, unknown ids counted), losses from sequence gaps within an incarnation,
// Up/Down events, deadline misses, the newest sample of an unkeyed topic, the status table;
// and the refusals only the receive side can make: a second writer claiming a peer's id
// (duplicate robot id) and a sequence number that does not advance (replay, reordering).
// A backend converts its wire sample to the plain message and hands it over; `Handle` is the
// vendor's instance/publication handle type (it only needs ==).

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "robosync/transport/transport.hpp"

namespace robosync::transport {

template <class Handle>
class PeerSlots {
 public:
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);

  /// `owner_lease_s`: how long a writer that owns a slot may be silent before another writer
  /// claiming the same id may take it over (a restarted agent); the swarm's lease (`dds.lease`).
  /// Before that, or while the owner is alive, the other writer's samples are duplicates.
  ///
  /// `watch`: the slots themselves take a peer silent for `owner_lease_s` down and count a
  /// missed deadline for each `deadline_s` without a sample (0: none), checked when events are
  /// polled (the control step, every period). The DDS backends' state streams ask the middleware
  /// for neither liveliness nor deadline: on Fast DDS 2.9.1 each re-arms a timer of the
  /// participant's event thread, and so wakes that thread, on every sample written and received
  /// (docs/scale.md, "Wake-ups"). What the middleware would have reported is reported the same
  /// way: a Down event, `deadline_missed`.
  struct Watch {
    bool silence = false;
    double deadline_s = 0.0;
  };
  PeerSlots(std::string own_id, const std::vector<std::string>& peers, double owner_lease_s = 0.5, Watch watch = {})
      : own_id_(std::move(own_id)),
        peers_(peers),
        slots_(peers.size()),
        owner_lease_ns_(static_cast<std::int64_t>(owner_lease_s * 1e9)),
        watch_silence_(watch.silence && owner_lease_s > 0.0),
        deadline_ns_(static_cast<std::int64_t>(watch.deadline_s * 1e9)) {}

  /// Files a valid state sample. `instance` and `publication` are remembered with the slot so
  /// later liveliness, instance-state and deadline notifications (which name only a handle)
  /// find it.
  void accept(const StateMessage& m, const Handle& instance, const Handle& publication) {
    file(m.robot_id, m.incarnation, m.sequence, m.source_time, instance, publication, [&](StateMessage& slot) {
      slot.q = m.q;
      slot.qd = m.qd;
      slot.qdd = m.qdd;
      slot.x = m.x;
      slot.xd = m.xd;
      slot.xdd = m.xdd;
    });
  }

  /// The same, converting straight from the wire sample into the slot: `vectors(StateMessage&)`
  /// writes q, qd, qdd, x, xd, xdd under the slot lock (the header fields are set here). A
  /// backend's receive path then copies each sample once, not twice (wire -> scratch -> slot).
  template <class Vectors>
  void file(std::string_view robot_id, std::uint64_t incarnation, std::uint64_t sequence, TimeNs source_time,
            const Handle& instance, const Handle& publication, Vectors&& vectors) {
    const std::size_t s = slot_of(robot_id);
    if (s == npos) {
      if (robot_id != own_id_) unknown_.fetch_add(1, std::memory_order_relaxed);  // own: matched locally
      return;
    }
    bool new_instance = false;
    bool new_publication = false;
    const std::int64_t now = steady_ns();
    {
      std::lock_guard lock(mutex_);
      Slot& slot = slots_[s];
      ++slot.stats.received;
      if (slot.has && !(slot.publication == publication)) {
        // Another writer for this id. The owner gone (liveliness lost, or silent for a lease):
        // a restarted agent takes over. The owner alive: two sources claim one robot, and
        // averaging them would couple to a fiction: keep the owner, drop and count the other.
        const bool owner_gone = slot.owner_down || now - slot.heard_ns > owner_lease_ns_;
        if (!owner_gone) {
          ++slot.stats.duplicate;
          return;
        }
      } else if (slot.has && incarnation == slot.msg.incarnation && sequence <= slot.msg.sequence) {
        ++slot.stats.backwards;
        return;
      }
      slot.heard_ns = now;
      slot.deadlines_counted = 0;
      slot.owner_down = false;
      // The handles change only when a writer (re)appears: file them then, not every sample.
      new_instance = !slot.has || !(slot.instance == instance);
      new_publication = !slot.has || !(slot.publication == publication);
      slot.instance = instance;
      slot.publication = publication;
      if (slot.has && incarnation == slot.msg.incarnation && sequence > slot.msg.sequence + 1) {
        slot.stats.lost += sequence - slot.msg.sequence - 1;
      }
      if (slot.msg.robot_id != robot_id) slot.msg.robot_id.assign(robot_id);
      slot.msg.incarnation = incarnation;
      slot.msg.sequence = sequence;
      slot.msg.source_time = source_time;
      vectors(slot.msg);  // same sizes every period: Eigen reuses the storage
      slot.has = true;
      if (!slot.up) {
        slot.up = true;
        events_.push_back({s, PeerEventKind::Up, source_time});
      }
      ++filed_;
    }
    // Without a waiter this is a user-space check only (glibc): the receive path pays nothing.
    filed_cv_.notify_all();
    if (new_instance) remember(instance, s);
    if (new_publication) remember(publication, s);
  }

  /// No writer alive for the instance or writer `h` any more (liveliness lost, writer gone).
  void down(const Handle& h) {
    const std::size_t s = slot_of(h);
    if (s == npos) return;
    std::lock_guard lock(mutex_);
    // Only the owner's (or the whole instance's) loss takes the peer down: a replaced writer of
    // a restarted agent, or a duplicate, going away leaves the live owner in place.
    if (!(slots_[s].publication == h) && !(slots_[s].instance == h)) return;
    slots_[s].owner_down = true;
    if (!slots_[s].up) return;
    slots_[s].up = false;
    events_.push_back({s, PeerEventKind::Down, 0});
  }

  bool latest(std::size_t s, StateMessage& out) {
    std::lock_guard lock(mutex_);
    if (s >= slots_.size() || !slots_[s].has) return false;
    out = slots_[s].msg;
    return true;
  }

  /// Waits until more than `seen` samples were filed (any peer) or `timeout_ns` passed.
  bool wait(std::uint64_t& seen, std::int64_t timeout_ns) {
    std::unique_lock lock(mutex_);
    const bool got = filed_cv_.wait_for(lock, std::chrono::nanoseconds(timeout_ns), [&] { return filed_ > seen; });
    seen = filed_;
    return got;
  }

  bool pop_event(PeerEvent& out) {
    std::lock_guard lock(mutex_);
    if (events_.empty() && (watch_silence_ || deadline_ns_ > 0)) watch(steady_ns());
    if (events_.empty()) return false;
    out = events_.front();
    events_.pop_front();
    return true;
  }

  PeerLinkStats stats(std::size_t s) {
    std::lock_guard lock(mutex_);
    return s < slots_.size() ? slots_[s].stats : PeerLinkStats{};
  }

  std::uint32_t heard() {
    std::lock_guard lock(mutex_);
    std::uint32_t n = 0;
    for (const auto& s : slots_) n += s.has ? 1 : 0;
    return n;
  }

  [[nodiscard]] std::uint64_t unknown() const { return unknown_.load(std::memory_order_relaxed); }

 private:
  struct Slot {
    StateMessage msg;
    Handle instance{};     // of the newest sample, valid once `has`
    Handle publication{};
    bool has = false;
    bool up = false;
    bool owner_down = false;      // the owning writer's liveliness was lost
    std::int64_t heard_ns = 0;    // steady clock, the owner's last filed sample
    std::int64_t deadlines_counted = 0;  // Watch: misses counted since heard_ns
    PeerLinkStats stats;
  };

  /// Watch (under mutex_): silence past the lease takes a peer down, as a lost liveliness does;
  /// a deadline miss per deadline period without a sample, as the DDS deadline counts them.
  void watch(std::int64_t now) {
    for (std::size_t s = 0; s < slots_.size(); ++s) {
      Slot& slot = slots_[s];
      if (!slot.has) continue;
      const std::int64_t silent = now - slot.heard_ns;
      if (deadline_ns_ > 0) {
        const std::int64_t misses = silent / deadline_ns_;
        if (misses > slot.deadlines_counted) {
          slot.stats.deadline_missed += static_cast<std::uint64_t>(misses - slot.deadlines_counted);
          slot.deadlines_counted = misses;
        }
      }
      if (watch_silence_ && slot.up && silent > owner_lease_ns_) {
        slot.up = false;
        slot.owner_down = true;
        events_.push_back({s, PeerEventKind::Down, 0});
      }
    }
  }

  static std::int64_t steady_ns() noexcept {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }

  std::size_t slot_of(std::string_view id) const {
    for (std::size_t i = 0; i < peers_.size(); ++i) {
      if (peers_[i] == id) return i;
    }
    return npos;
  }
  std::size_t slot_of(const Handle& h) {
    std::lock_guard lock(handles_mutex_);
    for (const auto& [handle, slot] : handles_) {
      if (handle == h) return slot;
    }
    return npos;
  }
  void remember(const Handle& h, std::size_t s) {
    std::lock_guard lock(handles_mutex_);
    for (const auto& [handle, slot] : handles_) {
      if (handle == h) return;
    }
    handles_.emplace_back(h, s);
  }

  std::string own_id_;
  const std::vector<std::string>& peers_;
  std::mutex mutex_;
  std::condition_variable filed_cv_;
  std::uint64_t filed_ = 0;  // samples filed, all slots (guarded by mutex_)
  std::vector<Slot> slots_;
  std::deque<PeerEvent> events_;
  std::mutex handles_mutex_;
  std::vector<std::pair<Handle, std::size_t>> handles_;
  std::atomic<std::uint64_t> unknown_{0};
  std::int64_t owner_lease_ns_;
  bool watch_silence_;
  std::int64_t deadline_ns_;
};

/// The newest sample of an unkeyed topic (desired, command), and how many writers match.
template <class Plain>
class Latest {
 public:
  void set(const Plain& p) {
    std::lock_guard lock(mutex_);
    latest_ = p;
    has_ = true;
  }
  bool get(Plain& out) {
    std::lock_guard lock(mutex_);
    if (!has_) return false;
    out = latest_;
    return true;
  }
  void set_matched(int n) { matched_.store(n, std::memory_order_relaxed); }
  [[nodiscard]] int matched() const { return matched_.load(std::memory_order_relaxed); }

 private:
  std::mutex mutex_;
  Plain latest_;
  bool has_ = false;
  std::atomic<int> matched_{0};
};

/// The coordinator's table of the newest status per robot.
class StatusTable {
 public:
  void set(const AgentStatus& s) {
    std::lock_guard lock(mutex_);
    latest_[s.robot_id] = s;
  }
  std::vector<AgentStatus> all() {
    std::lock_guard lock(mutex_);
    std::vector<AgentStatus> out;
    for (const auto& [id, s] : latest_) out.push_back(s);
    return out;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, AgentStatus> latest_;
};

/// What the coordinator's status and clock-answer readers file into. Under security there is one
/// reader of each per robot, in that robot's partition, the only one its permissions let it write
/// to: a sample there naming another robot is a robot speaking for another (its genuine key, a
/// forged id) and is dropped and counted, as the agents' state readers do (docs/security.md).
struct CoordinatorInbox {
  StatusTable statuses;
  ClockExchangeInbox answers;
  std::atomic<std::uint64_t> impersonating{0};

  /// Whether a sample naming `id` that came by the reader of robot `partition_robot`'s partition
  /// (empty: a reader of every partition, no binding to check) is taken.
  bool admits(const std::string& partition_robot, std::string_view id) noexcept {
    if (partition_robot.empty() || partition_robot == id) return true;
    impersonating.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
};

}  // namespace robosync::transport
