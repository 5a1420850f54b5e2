#pragma once

// One ping-pong endpoint per measured path (`robosync latency`, docs/latency.md). Every path
// carries the same payload, a joint state of `joints` joints (q, q̇, q̈ and the header), and
// answers to the same small interface, so one ping loop and one echo loop measure them all:
//   udp                  plain sockets on 127.0.0.1 (the floor)
//   fastdds-udp|-shm     raw Fast DDS: robosync's wire type, topic and state QoS, UDPv4 only or
//                        shared memory; reply written from the listener
//   fastdds-udp-thread   the same, reply from (and arrival stamped on) an application thread
//   fastdds-plain        the vendor's plain path, the baseline: the same type over UDPv4, best
//                        effort, keep last 1, volatile, nothing else; reply from the listener
//   cyclonedds[-thread]  raw Cyclone DDS, likewise; cyclonedds-plain its plain path
//   robosync-fastdds|-cyclonedds  robosync's own path: make_dds_agent, publish_state,
//                        wait_peer_sample + latest_peer_state (the controller's calls)
//   robosync-mixed       robosync's path across vendors: ping on Fast DDS, echo on Cyclone DDS
// Nothing of robosync's transport code runs in the raw paths; they share only the QoS
// constructors with the backends (so "the same QoS" holds by construction).

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace robosync::lab::latency {

/// What travels: a tag of the measurement segment (joints x rate), a number within it, the
/// sender's CLOCK_MONOTONIC stamp (an echo sends the ping's stamp back) and the joint count.
struct Sample {
  std::uint64_t segment = 0;  ///< 0: handshake
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  int joints = 0;
};

struct Arrival {
  Sample sample;
  std::int64_t at_ns = 0;  ///< when the application had it (listener or woken thread, per path)
};

enum class Role { Ping, Echo };

struct EndpointOptions {
  Role role = Role::Ping;
  int domain = 0;
  std::string partition;
  int udp_port = 0;  ///< udp: the ping's port (the echo sends to it)
  double lease_s = 0.5;
};

class PingPong {
 public:
  virtual ~PingPong() = default;
  virtual void send(const Sample& s) = 0;
  /// The partner's next sample, or false after `timeout_ns`.
  virtual bool receive(Arrival& out, std::int64_t timeout_ns) = 0;
  /// Whether this endpoint's own listener already answered (echo paths that reply in the
  /// listener): the echo loop then only records.
  [[nodiscard]] virtual bool replies_itself() const { return false; }
  /// The UDP port bound (udp ping only), for the echo's command line.
  [[nodiscard]] virtual int port() const { return 0; }
};

/// Every path name, in the order they run.
[[nodiscard]] const std::vector<std::string>& path_names();
/// Throws std::invalid_argument for an unknown path, std::runtime_error when the vendor refuses.
[[nodiscard]] std::unique_ptr<PingPong> make_pingpong(const std::string& path, const EndpointOptions& o);

std::unique_ptr<PingPong> make_udp(const EndpointOptions& o);
std::unique_ptr<PingPong> make_raw_fastdds(const EndpointOptions& o, bool shm, bool reply_in_listener, bool plain = false);
std::unique_ptr<PingPong> make_raw_cyclonedds(const EndpointOptions& o, bool reply_in_listener, bool plain = false);
std::unique_ptr<PingPong> make_robosync(const EndpointOptions& o, bool cyclone);

/// A one-slot hand-over from a vendor's listener thread to the application thread (one sample
/// is in flight at a time in a ping-pong; a newer arrival overwrites an unread one).
class Mailbox {
 public:
  void put(const Arrival& a) {
    {
      std::lock_guard lock(mutex_);
      box_ = a;
      full_ = true;
    }
    cv_.notify_one();
  }
  bool take(Arrival& out, std::int64_t timeout_ns) {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, std::chrono::nanoseconds(timeout_ns), [&] { return full_; })) return false;
    out = box_;
    full_ = false;
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  Arrival box_;
  bool full_ = false;
};

}  // namespace robosync::lab::latency
