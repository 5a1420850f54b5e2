// Raw Cyclone DDS ping-pong (C API): robosync's wire type from idlc, state topic and state QoS
// (cyclonedds_qos.hpp, shared with the backend), the backend's loopback domain configuration,
// and nothing else of robosync in the path; or, `plain`, the vendor's plain path: best effort,
// keep last 1, volatile and nothing else (no liveliness, no deadline): the baseline.
#include <dds/dds.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "cyclonedds_qos.hpp"
#include "pingpong.hpp"
#include "robosync.h"
#include "robosync/agent/realtime.hpp"
#include "robosync/transport/cyclonedds.hpp"

namespace robosync::lab::latency {

namespace {

void check(dds_entity_t e, const char* what) {
  if (e < 0) throw std::runtime_error(std::string("Cyclone DDS refused ") + what + ": " + dds_strretcode(e));
}

class RawCyclone final : public PingPong {
 public:
  RawCyclone(const EndpointOptions& o, bool reply_in_listener, bool plain)
      : own_(o.role == Role::Ping ? "ping" : "echo"), reply_in_listener_(reply_in_listener && o.role == Role::Echo),
        stamp_in_thread_(!reply_in_listener) {
    transport::DdsConfig c;
    c.domain_id = o.domain;
    c.partition = o.partition;
    c.lease_s = o.lease_s;
    const char* uri = std::getenv("CYCLONEDDS_URI");
    if (uri == nullptr || *uri == '\0') {
      domain_ = dds_create_domain(static_cast<dds_domainid_t>(c.domain_id), transport::cyclonedds_domain_config(c).c_str());
      check(domain_, "the domain");
    }
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(c.domain_id), nullptr, nullptr);
    check(participant_, "a participant");
    dds_qos_t* pq = dds_create_qos();
    dds_qset_partition1(pq, c.partition.c_str());
    const dds_entity_t pub = dds_create_publisher(participant_, pq, nullptr);
    const dds_entity_t sub = dds_create_subscriber(participant_, pq, nullptr);
    dds_delete_qos(pq);
    check(pub, "a publisher");
    check(sub, "a subscriber");
    const dds_entity_t topic = dds_create_topic(participant_, &robosync_wire_JointState_desc, "robosync_state", nullptr, nullptr);
    check(topic, "the topic");
    dds_qos_t* q = dds_create_qos();
    if (plain) {  // spelled out here, not robosync's: the baseline must not move with robosync's QoS
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      writer_ = dds_create_writer(pub, topic, q, nullptr);
    } else {
      transport::cyclonedds_detail::stream_qos(q, c);  // the readers' ask
      dds_qos_t* wq = dds_create_qos();
      transport::cyclonedds_detail::state_writer_qos(wq, c);
      writer_ = dds_create_writer(pub, topic, wq, nullptr);
      dds_delete_qos(wq);
    }
    // Own samples are not delivered to our own reader: Cyclone delivers a local write
    // synchronously, so a reply written from the listener would re-enter it and deadlock. (The
    // backend's agents read their own samples and drop them in PeerSlots; not on the wire.)
    dds_qset_ignorelocal(q, DDS_IGNORELOCAL_PARTICIPANT);
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, [](dds_entity_t rd, void* arg) { static_cast<RawCyclone*>(arg)->on_data(rd); });
    reader_ = dds_create_reader(sub, topic, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    check(writer_, "the writer");
    check(reader_, "the reader");
    std::memcpy(out_.robot_id, own_.c_str(), own_.size() + 1);
  }
  ~RawCyclone() override {
    // Detach the listener first (this waits for a callback under way): Cyclone 0.10 deadlocks
    // deleting a participant while its reader's listener is writing a reply.
    stopping_ = true;
    dds_set_listener(reader_, nullptr);
    dds_delete(participant_);
    if (domain_ > 0) dds_delete(domain_);
  }
  RawCyclone(const RawCyclone&) = delete;
  RawCyclone& operator=(const RawCyclone&) = delete;

  void send(const Sample& s) override {
    std::lock_guard lock(write_mutex_);
    fill(s);
    dds_write(writer_, &out_);
  }
  bool receive(Arrival& out, std::int64_t timeout_ns) override {
    if (!mailbox_.take(out, timeout_ns)) return false;
    if (stamp_in_thread_) out.at_ns = agent::steady_now();
    return true;
  }
  [[nodiscard]] bool replies_itself() const override { return reply_in_listener_; }

 private:
  void on_data(dds_entity_t rd) {
    void* buf[1] = {nullptr};
    dds_sample_info_t info[1];
    while (dds_take(rd, buf, info, 1, 1) > 0) {
      const std::int64_t t = agent::steady_now();
      const auto& w = *static_cast<const robosync_wire_JointState*>(buf[0]);
      if (info[0].valid_data && std::strcmp(w.robot_id, own_.c_str()) != 0) {
        Arrival a{{w.incarnation, w.seq, w.source_time_ns, static_cast<int>(w.q._length)}, t};
        if (reply_in_listener_ && !stopping_) {
          std::lock_guard lock(write_mutex_);
          fill(a.sample);
          dds_write(writer_, &out_);
        }
        mailbox_.put(a);
      }
      dds_return_loan(rd, buf, 1);
      buf[0] = nullptr;
    }
  }

  void fill(const Sample& s) {
    out_.incarnation = s.segment;
    out_.seq = s.seq;
    out_.source_time_ns = s.stamp_ns;
    const auto n = static_cast<std::size_t>(s.joints);
    if (q_.size() != n) {
      q_.assign(n, 0.1);
      qd_.assign(n, 0.2);
      qdd_.assign(n, 0.3);
    }
    auto point = [](dds_sequence_double& seq, std::vector<double>& v) {
      seq._length = seq._maximum = static_cast<std::uint32_t>(v.size());
      seq._buffer = v.data();
      seq._release = false;
    };
    point(out_.q, q_);
    point(out_.qd, qd_);
    point(out_.qdd, qdd_);
  }

  std::string own_;
  bool reply_in_listener_;
  bool stamp_in_thread_;
  std::atomic<bool> stopping_{false};
  dds_entity_t domain_ = 0;
  dds_entity_t participant_ = 0;
  dds_entity_t writer_ = 0;
  dds_entity_t reader_ = 0;
  std::mutex write_mutex_;
  robosync_wire_JointState out_{};
  std::vector<double> q_, qd_, qdd_;
  Mailbox mailbox_;
};

}  // namespace

std::unique_ptr<PingPong> make_raw_cyclonedds(const EndpointOptions& o, bool reply_in_listener, bool plain) {
  return std::make_unique<RawCyclone>(o, reply_in_listener, plain);
}

}  // namespace robosync::lab::latency
