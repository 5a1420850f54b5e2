// The floor: a joint-state-sized datagram over plain UDP sockets on 127.0.0.1.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "pingpong.hpp"
#include "robosync/agent/realtime.hpp"

namespace robosync::lab::latency {

namespace {

/// The datagram: the Sample header, then q, q̇, q̈ (3 x joints doubles), as big as the CDR
/// payload of the wire type without RTPS's headers.
struct Header {
  std::uint64_t segment;
  std::uint64_t seq;
  std::int64_t stamp_ns;
  std::uint32_t joints;
  char robot_id[28];
};

class Udp final : public PingPong {
 public:
  explicit Udp(const EndpointOptions& o) : role_(o.role), buf_(sizeof(Header) + 3 * 32 * sizeof(double)) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd_ < 0) throw std::runtime_error(std::string("udp socket: ") + std::strerror(errno));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // loopback only: nothing leaves the machine
    a.sin_port = 0;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      throw std::runtime_error(std::string("udp bind: ") + std::strerror(errno));
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    if (role_ == Role::Echo) {
      // The ping's port is known: say hello so it learns ours (its handshake waits for it).
      peer_.sin_family = AF_INET;
      peer_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      peer_.sin_port = htons(static_cast<std::uint16_t>(o.udp_port));
      have_peer_ = true;
      send(Sample{0, 0, agent::steady_now(), 0});
    }
  }
  ~Udp() override { ::close(fd_); }
  Udp(const Udp&) = delete;
  Udp& operator=(const Udp&) = delete;

  void send(const Sample& s) override {
    if (!have_peer_) return;
    Header h{s.segment, s.seq, s.stamp_ns, static_cast<std::uint32_t>(s.joints), {}};
    std::memcpy(h.robot_id, role_ == Role::Ping ? "ping" : "echo", 5);
    std::memcpy(buf_.data(), &h, sizeof h);
    auto* q = reinterpret_cast<double*>(buf_.data() + sizeof h);
    for (int i = 0; i < 3 * s.joints; ++i) q[i] = 0.1 * i;
    const std::size_t n = sizeof h + 3 * static_cast<std::size_t>(s.joints) * sizeof(double);
    ::sendto(fd_, buf_.data(), n, 0, reinterpret_cast<const sockaddr*>(&peer_), sizeof peer_);
  }

  bool receive(Arrival& out, std::int64_t timeout_ns) override {
    pollfd p{fd_, POLLIN, 0};
    const int ms = static_cast<int>(std::max<std::int64_t>(0, (timeout_ns + 999'999) / 1'000'000));
    if (::poll(&p, 1, ms) <= 0) return false;
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_, buf_.data(), buf_.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
    out.at_ns = agent::steady_now();
    if (n < static_cast<ssize_t>(sizeof(Header))) return false;
    if (!have_peer_) {
      peer_ = from;
      have_peer_ = true;
    }
    Header h{};
    std::memcpy(&h, buf_.data(), sizeof h);
    out.sample = {h.segment, h.seq, h.stamp_ns, static_cast<int>(h.joints)};
    return true;
  }

  [[nodiscard]] int port() const override { return port_; }

 private:
  Role role_;
  int fd_ = -1;
  int port_ = 0;
  sockaddr_in peer_{};
  bool have_peer_ = false;
  std::vector<char> buf_;
};

}  // namespace

std::unique_ptr<PingPong> make_udp(const EndpointOptions& o) { return std::make_unique<Udp>(o); }

}  // namespace robosync::lab::latency
