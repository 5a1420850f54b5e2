// robosync's own path: an AgentEndpoint from make_dds_agent (either backend), driven through the
// Transport calls an agent makes: publish_state() out, latest_peer_state() in. The controller
// polls at its period; here a thread waits on wait_peer_sample() instead of spinning, so the
// round trip holds robosync's conversions, slot bookkeeping and one thread hand-over per side.
#include <stdexcept>

#include "pingpong.hpp"
#include "robosync/agent/realtime.hpp"
#include "robosync/transport/dds.hpp"
#include "robosync/transport/dds_factory.hpp"

namespace robosync::lab::latency {

namespace {

class Robosync final : public PingPong {
 public:
  Robosync(const EndpointOptions& o, bool cyclone) {
    transport::DdsConfig c;
    c.domain_id = o.domain;
    c.partition = o.partition;
    c.lease_s = o.lease_s;
    c.transports = transport::DdsTransports::Udp;  // robosync's default
    const std::string own = o.role == Role::Ping ? "ping" : "echo";
    const std::string peer = o.role == Role::Ping ? "echo" : "ping";
    endpoint_ = transport::make_dds_agent(cyclone ? transport::Middleware::CycloneDds : transport::Middleware::FastDds, c,
                                          own, {peer});
    out_.robot_id = own;
  }

  void send(const Sample& s) override {
    out_.incarnation = s.segment;
    out_.sequence = s.seq;
    out_.source_time = s.stamp_ns;
    if (out_.q.size() != s.joints) {
      out_.q = transport::Vector::Constant(s.joints, 0.1);
      out_.qd = transport::Vector::Constant(s.joints, 0.2);
      out_.qdd = transport::Vector::Constant(s.joints, 0.3);
    }
    endpoint_->publish_state(out_);
  }

  bool receive(Arrival& out, std::int64_t timeout_ns) override {
    const std::int64_t until = agent::steady_now() + timeout_ns;
    for (;;) {
      const std::int64_t left = until - agent::steady_now();
      if (left <= 0) return false;
      endpoint_->wait_peer_sample(seen_, left);
      if (!endpoint_->latest_peer_state(0, in_)) continue;
      if (have_last_ && in_.incarnation == last_incarnation_ && in_.sequence == last_sequence_) continue;
      out.at_ns = agent::steady_now();
      have_last_ = true;
      last_incarnation_ = in_.incarnation;
      last_sequence_ = in_.sequence;
      out.sample = {in_.incarnation, in_.sequence, in_.source_time, static_cast<int>(in_.q.size())};
      return true;
    }
  }

 private:
  std::unique_ptr<transport::AgentEndpoint> endpoint_;
  transport::StateMessage out_, in_;
  std::uint64_t seen_ = 0;
  bool have_last_ = false;
  std::uint64_t last_incarnation_ = 0, last_sequence_ = 0;
};

}  // namespace

std::unique_ptr<PingPong> make_robosync(const EndpointOptions& o, bool cyclone) {
  return std::make_unique<Robosync>(o, cyclone);
}

const std::vector<std::string>& path_names() {
  static const std::vector<std::string> names{"udp",           "fastdds-plain",    "fastdds-udp",      "fastdds-udp-thread",
                                              "fastdds-shm",   "cyclonedds-plain", "cyclonedds",       "cyclonedds-thread",
                                              "robosync-fastdds", "robosync-cyclonedds", "robosync-mixed"};
  return names;
}

std::unique_ptr<PingPong> make_pingpong(const std::string& path, const EndpointOptions& o) {
  if (path == "udp") return make_udp(o);
#ifdef ROBOSYNC_HAVE_FASTDDS
  if (path == "fastdds-plain") return make_raw_fastdds(o, false, true, true);
  if (path == "fastdds-udp") return make_raw_fastdds(o, false, true);
  if (path == "fastdds-udp-thread") return make_raw_fastdds(o, false, false);
  if (path == "fastdds-shm") return make_raw_fastdds(o, true, true);
#endif
#ifdef ROBOSYNC_HAVE_CYCLONEDDS
  if (path == "cyclonedds-plain") return make_raw_cyclonedds(o, true, true);
  if (path == "cyclonedds") return make_raw_cyclonedds(o, true);
  if (path == "cyclonedds-thread") return make_raw_cyclonedds(o, false);
#endif
  if (path == "robosync-fastdds") return make_robosync(o, false);
  if (path == "robosync-cyclonedds") return make_robosync(o, true);
  // A mixed-vendor swarm's link: the ping on Fast DDS, the echo on Cyclone DDS, over RTPS.
  if (path == "robosync-mixed") return make_robosync(o, o.role == Role::Echo);
  std::string all;
  for (const auto& n : path_names()) all += (all.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown latency path '" + path + "' (" + all + ")");
}

}  // namespace robosync::lab::latency
