// The swarm's traffic over plain UDP, one process per robot (udp_floor.hpp).
#include "robosync/lab/udp_floor.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>

#include "robosync/agent/realtime.hpp"
#include "robosync/swarm/measure.hpp"

namespace robosync::lab {

namespace {

using nlohmann::json;

/// What a datagram carries before its q, q̇, q̈: who sent it, its sequence, when it was sent.
struct Header {
  std::uint32_t sender;
  std::uint32_t last;  ///< 1: the process's own wake-up of its receive thread at the end
  std::uint64_t seq;
  std::int64_t stamp_ns;
};

/// One process's counts, sent to the parent through a pipe (plain data: the child cannot
/// allocate a JSON for it safely after fork).
struct Result {
  std::uint64_t steps = 0, overruns = 0, received = 0, lost = 0;
  std::uint64_t wakeups = 0, switches = 0, control_wakeups = 0;
  double cpu_s = 0, wall_s = 0, age_p50_us = NAN, age_p99_us = NAN;
  char refused[200] = {};
};

struct Socket {
  int fd = -1;
  std::uint16_t port = 0;
};

Socket bound_socket() {
  Socket s;
  s.fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (s.fd < 0) throw std::runtime_error(std::string("udp floor: socket: ") + std::strerror(errno));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // loopback only: nothing leaves the machine
  if (::bind(s.fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    throw std::runtime_error(std::string("udp floor: bind: ") + std::strerror(errno));
  }
  socklen_t len = sizeof a;
  ::getsockname(s.fd, reinterpret_cast<sockaddr*>(&a), &len);
  s.port = ntohs(a.sin_port);
  return s;
}

sockaddr_in loopback(std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  return a;
}

double cpu_of(const rusage& u) {
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

/// The newest stamp heard from each sender, and its sequence gaps: written by whoever receives
/// (the loop itself or the receive thread), read by the loop.
class Inbox {
 public:
  explicit Inbox(std::size_t senders) : newest_(senders), last_seq_(senders, 0) {
    for (auto& n : newest_) n.store(0, std::memory_order_relaxed);
  }
  void take(const Header& h) {
    if (h.sender >= newest_.size()) return;
    newest_[h.sender].store(h.stamp_ns, std::memory_order_relaxed);
    auto& last = last_seq_[h.sender];
    if (last != 0 && h.seq > last + 1) lost_.fetch_add(h.seq - last - 1, std::memory_order_relaxed);
    last = std::max(last, h.seq);
    received_.fetch_add(1, std::memory_order_relaxed);
  }
  [[nodiscard]] std::int64_t newest(std::size_t sender) const { return newest_[sender].load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t received() const { return received_.load(); }
  [[nodiscard]] std::uint64_t lost() const { return lost_.load(); }

 private:
  std::vector<std::atomic<std::int64_t>> newest_;
  std::vector<std::uint64_t> last_seq_;  // the receiving thread's only
  std::atomic<std::uint64_t> received_{0}, lost_{0};
};

/// Agent `self` (or the coordinator, self == N): its loop from `start` for `steps` steps.
Result run_process(const UdpFloorOptions& o, int self, const std::vector<Socket>& sockets, std::int64_t start) {
  const int n = static_cast<int>(o.peers.size());
  const bool coordinator = self == n;
  const int fd = sockets[static_cast<std::size_t>(self)].fd;
  const std::int64_t period = std::llround(1e9 / o.rate_hz);
  const long steps = std::lround(o.duration_s * o.rate_hz) + 1;  // k = 0 .. last, as an agent's loop
  std::vector<sockaddr_in> to;
  if (coordinator) {
    for (int i = 0; i < n; ++i) to.push_back(loopback(sockets[static_cast<std::size_t>(i)].port));
  } else {
    for (const int j : o.peers[static_cast<std::size_t>(self)]) to.push_back(loopback(sockets[static_cast<std::size_t>(j)].port));
  }
  std::vector<char> out(sizeof(Header) + 3 * static_cast<std::size_t>(o.joints) * sizeof(double), 0);
  Inbox inbox(static_cast<std::size_t>(n) + 1);
  std::vector<char> in(out.size() + 64);  // one receiver only: the loop or the thread
  std::atomic<bool> stopping{false};
  auto receive = [&](int flags) {
    for (;;) {
      const ssize_t got = ::recv(fd, in.data(), in.size(), flags);
      if (got < 0 && errno == EINTR) continue;
      // The thread's recv times out (SO_RCVTIMEO below) so that it ends even when the datagram
      // that says so was lost to a full buffer.
      if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && flags == 0 && !stopping.load()) continue;
      if (got < static_cast<ssize_t>(sizeof(Header))) return;  // the loop's drain is done, or an error
      Header h{};
      std::memcpy(&h, in.data(), sizeof h);
      if (h.last == 1) return;
      inbox.take(h);
    }
  };
  // The receive thread first: it keeps normal scheduling, as the vendors' threads do in
  // `robosync scale`'s +fifo variants.
  std::thread receiver;
  if (o.receive_thread && !coordinator) {
    const timeval wait{0, 50'000};
    (void)::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &wait, sizeof wait);
    receiver = std::thread([&] { receive(0); });
  }
  Result r;
  const auto refused = agent::apply_realtime({o.fifo_priority, false, -1});
  if (!refused.empty()) std::snprintf(r.refused, sizeof r.refused, "%s", refused.front().c_str());
  std::vector<double> ages;
  ages.reserve(static_cast<std::size_t>(steps) * to.size());
  rusage u0{}, t0{};
  ::getrusage(RUSAGE_SELF, &u0);
  ::getrusage(RUSAGE_THREAD, &t0);
  const std::int64_t wall0 = agent::steady_now();
  std::uint64_t seq = 0;
  for (long k = 0; k < steps; ++k) {
    const std::int64_t deadline = start + k * period;
    agent::sleep_until(deadline);
    if (!coordinator) {
      if (!o.receive_thread) receive(MSG_DONTWAIT);
      const std::int64_t now = agent::steady_now();
      for (const int j : o.peers[static_cast<std::size_t>(self)]) {
        const std::int64_t at = inbox.newest(static_cast<std::size_t>(j));
        if (at > 0) ages.push_back(static_cast<double>(now - at));
      }
    }
    if (k % (coordinator ? o.desired_every : o.state_every) == 0) {
      const Header h{static_cast<std::uint32_t>(self), 0, ++seq, agent::steady_now()};
      std::memcpy(out.data(), &h, sizeof h);
      for (const auto& a : to) {
        (void)::sendto(fd, out.data(), out.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
      }
    }
    ++r.steps;
    if (agent::steady_now() > deadline + period) ++r.overruns;  // as the agents count it
  }
  rusage u1{}, t1{};
  ::getrusage(RUSAGE_SELF, &u1);
  ::getrusage(RUSAGE_THREAD, &t1);
  r.wall_s = static_cast<double>(agent::steady_now() - wall0) * 1e-9;
  r.cpu_s = cpu_of(u1) - cpu_of(u0);
  r.wakeups = static_cast<std::uint64_t>(u1.ru_nvcsw - u0.ru_nvcsw);
  r.switches = r.wakeups + static_cast<std::uint64_t>(u1.ru_nivcsw - u0.ru_nivcsw);
  r.control_wakeups = static_cast<std::uint64_t>(t1.ru_nvcsw - t0.ru_nvcsw);
  if (receiver.joinable()) {
    stopping.store(true);
    const Header stop{static_cast<std::uint32_t>(self), 1, 0, 0};
    const auto me = loopback(sockets[static_cast<std::size_t>(self)].port);
    (void)::sendto(fd, &stop, sizeof stop, 0, reinterpret_cast<const sockaddr*>(&me), sizeof me);
    receiver.join();
  }
  r.received = inbox.received();
  r.lost = inbox.lost();
  if (!ages.empty()) {
    const auto d = swarm::Distribution::of(ages, 1e-3);
    r.age_p50_us = d.p50;
    r.age_p99_us = d.p99;
  }
  return r;
}

}  // namespace

json run_udp_floor(const UdpFloorOptions& o) {
  // The same reductions as the real swarms' rows (scale.cpp): upper-middle medians, NaN as null.
  using swarm::median_of;
  constexpr auto finite = swarm::finite_or_null;
  const int n = static_cast<int>(o.peers.size());
  if (n < 1 || o.rate_hz < 1 || o.desired_every < 1 || o.state_every < 1) {
    throw std::invalid_argument("udp floor: no agents, rate, desired or state period");
  }
  std::vector<Socket> sockets;
  for (int i = 0; i <= n; ++i) sockets.push_back(bound_socket());
  // Time for every fork before the first deadline: the processes start together.
  const std::int64_t start = agent::steady_now() + 300'000'000 + 2'000'000 * n;
  std::vector<pid_t> pids;
  std::vector<int> pipes;
  for (int i = 0; i <= n; ++i) {
    int p[2];
    if (::pipe(p) != 0) throw std::runtime_error(std::string("udp floor: pipe: ") + std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error(std::string("udp floor: fork: ") + std::strerror(errno));
    if (pid == 0) {
      ::close(p[0]);
      int status = 0;
      try {
        const Result r = run_process(o, i, sockets, start);
        status = ::write(p[1], &r, sizeof r) == static_cast<ssize_t>(sizeof r) ? 0 : 2;
      } catch (...) {
        status = 3;
      }
      ::_exit(status);  // not exit(): the parent's atexit handlers and buffers are not the child's
    }
    ::close(p[1]);
    pids.push_back(pid);
    pipes.push_back(p[0]);
  }
  std::vector<Result> results(static_cast<std::size_t>(n) + 1);
  bool ok = true;
  for (int i = 0; i <= n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ok = ::read(pipes[k], &results[k], sizeof(Result)) == static_cast<ssize_t>(sizeof(Result)) && ok;
    ::close(pipes[k]);
    int status = 0;
    ::waitpid(pids[k], &status, 0);
    ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  for (const auto& s : sockets) ::close(s.fd);

  double steps = 0, overruns = 0, received = 0, lost = 0;
  std::vector<double> cpu, wakeups, switches, control, age50, age99;
  std::set<std::string> refused;
  for (int i = 0; i < n; ++i) {
    const Result& r = results[static_cast<std::size_t>(i)];
    steps += static_cast<double>(r.steps);
    overruns += static_cast<double>(r.overruns);
    received += static_cast<double>(r.received);
    lost += static_cast<double>(r.lost);
    if (r.wall_s > 0) cpu.push_back(100.0 * r.cpu_s / r.wall_s);
    if (r.steps > 0) {
      const auto per = [&](std::uint64_t x) { return static_cast<double>(x) / static_cast<double>(r.steps); };
      wakeups.push_back(per(r.wakeups));
      switches.push_back(per(r.switches));
      control.push_back(per(r.control_wakeups));
    }
    if (std::isfinite(r.age_p50_us)) age50.push_back(r.age_p50_us);
    if (std::isfinite(r.age_p99_us)) age99.push_back(r.age_p99_us);
    if (r.refused[0] != '\0') refused.insert(std::string(r.refused, ::strnlen(r.refused, sizeof r.refused)));
  }
  const Result& c = results[static_cast<std::size_t>(n)];
  return {{"ok", ok},
          {"steps", steps},
          {"overruns", overruns},
          {"overrun_pct", finite(steps > 0 ? 100.0 * overruns / steps : NAN)},
          {"samples_received", received},
          {"samples_lost", lost},
          {"lost_pct", finite(received + lost > 0 ? 100.0 * lost / (received + lost) : NAN)},
          {"cpu_pct_per_agent", {{"median", finite(median_of(cpu))}, {"max", finite(cpu.empty() ? NAN : *std::max_element(cpu.begin(), cpu.end()))}}},
          {"coordinator_cpu_pct", finite(c.wall_s > 0 ? 100.0 * c.cpu_s / c.wall_s : NAN)},
          {"per_step", {{"wakeups", finite(median_of(wakeups))}, {"switches", finite(median_of(switches))}, {"control_wakeups", finite(median_of(control))}}},
          {"peer_age_us", {{"p50", finite(median_of(age50))}, {"p99", finite(median_of(age99))},
                           {"p99_max", finite(age99.empty() ? NAN : *std::max_element(age99.begin(), age99.end()))}}},
          {"realtime_refused", refused}};
}

}  // namespace robosync::lab
