// Raw Fast DDS ping-pong: robosync's wire type (robosync::wire::JointState), state topic and
// state QoS (fastdds_qos.hpp, shared with the backend), and nothing else of robosync in the path;
// or, `plain`, the vendor's plain path: the same type over UDPv4 with best effort, keep last 1,
// volatile and nothing else (no liveliness, no deadline, no data-sharing): the baseline.
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cstring>
#include <stdexcept>

#include "fastdds_qos.hpp"
#include "pingpong.hpp"
#include "robosync.h"
#include "robosync/agent/realtime.hpp"
#include "robosyncPubSubTypes.h"

namespace robosync::lab::latency {

namespace {

namespace dds = eprosima::fastdds::dds;
namespace fd = transport::fastdds_detail;
const auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

/// The plain path's entity QoS: the vendor's defaults but best effort, keep last 1, volatile (Fast
/// DDS's default writer is reliable and transient local) and no data-sharing (UDP only).
template <class Q>
Q plain_qos(Q q) {
  q.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  q.data_sharing().off();
  return q;
}

class RawFastDds final : public PingPong, public dds::DataReaderListener {
 public:
  RawFastDds(const EndpointOptions& o, bool shm, bool reply_in_listener, bool plain)
      : own_(o.role == Role::Ping ? "ping" : "echo"), reply_in_listener_(reply_in_listener && o.role == Role::Echo) {
    transport::DdsConfig c;
    c.domain_id = o.domain;
    c.partition = o.partition;
    c.lease_s = o.lease_s;
    c.transports = shm ? transport::DdsTransports::Shm : transport::DdsTransports::Udp;
    auto* factory = dds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(static_cast<dds::DomainId_t>(c.domain_id),
                                               fd::participant_qos(c, "latency-" + own_), nullptr, dds::StatusMask::none());
    if (participant_ == nullptr) throw std::runtime_error("Fast DDS refused a participant");
    dds::PublisherQos pq = dds::PUBLISHER_QOS_DEFAULT;
    dds::SubscriberQos sq = dds::SUBSCRIBER_QOS_DEFAULT;
    pq.partition().push_back(c.partition.c_str());
    sq.partition().push_back(c.partition.c_str());
    dds::TypeSupport type(new robosync::wire::JointStatePubSubType());
    type.register_type(participant_);
    dds::Topic* topic = participant_->create_topic("robosync_state", type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    dds::Publisher* pub = participant_->create_publisher(pq);
    dds::Subscriber* sub = participant_->create_subscriber(sq);
    if (topic == nullptr || pub == nullptr || sub == nullptr) throw std::runtime_error("Fast DDS refused topic or publisher");
    writer_ = pub->create_datawriter(topic, plain ? plain_qos(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT))
                                                  : fd::stream_qos(dds::DataWriterQos(dds::DATAWRITER_QOS_DEFAULT), c));
    reader_ = sub->create_datareader(topic,
                                     plain ? plain_qos(dds::DataReaderQos(dds::DATAREADER_QOS_DEFAULT))
                                           : fd::stream_qos(dds::DataReaderQos(dds::DATAREADER_QOS_DEFAULT), c),
                                     this, dds::StatusMask::data_available());
    if (writer_ == nullptr || reader_ == nullptr) throw std::runtime_error("Fast DDS refused the writer or reader");
    out_.robot_id(own_);
  }
  ~RawFastDds() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  RawFastDds(const RawFastDds&) = delete;
  RawFastDds& operator=(const RawFastDds&) = delete;

  void send(const Sample& s) override {
    std::lock_guard lock(write_mutex_);
    fill(s);
    writer_->write(&out_);
  }

  bool receive(Arrival& out, std::int64_t timeout_ns) override {
    if (!mailbox_.take(out, timeout_ns)) return false;
    if (!reply_in_listener_ && role_stamps_in_thread_) out.at_ns = agent::steady_now();
    return true;
  }
  [[nodiscard]] bool replies_itself() const override { return reply_in_listener_; }

  /// Thread variant: the application thread, woken, is where the sample counts as arrived.
  void stamp_in_thread(bool on) { role_stamps_in_thread_ = on; }

  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&in_, &info) == kOk) {
      const std::int64_t t = agent::steady_now();
      if (!info.valid_data || std::strcmp(in_.robot_id().c_str(), own_.c_str()) == 0) continue;  // the keyed topic echoes our own writes
      Arrival a{{in_.incarnation(), in_.seq(), in_.source_time_ns(), static_cast<int>(in_.q().size())}, t};
      if (reply_in_listener_) {
        std::lock_guard lock(write_mutex_);
        fill(a.sample);
        writer_->write(&out_);
      }
      mailbox_.put(a);
    }
  }

 private:
  void fill(const Sample& s) {
    out_.incarnation(s.segment);
    out_.seq(s.seq);
    out_.source_time_ns(s.stamp_ns);
    const auto n = static_cast<std::size_t>(s.joints);
    if (out_.q().size() != n) {
      out_.q().assign(n, 0.1);
      out_.qd().assign(n, 0.2);
      out_.qdd().assign(n, 0.3);
    }
  }

  std::string own_;
  bool reply_in_listener_;
  bool role_stamps_in_thread_ = false;
  dds::DomainParticipant* participant_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  std::mutex write_mutex_;
  robosync::wire::JointState in_, out_;
  Mailbox mailbox_;
};

}  // namespace

std::unique_ptr<PingPong> make_raw_fastdds(const EndpointOptions& o, bool shm, bool reply_in_listener, bool plain) {
  auto p = std::make_unique<RawFastDds>(o, shm, reply_in_listener, plain);
  p->stamp_in_thread(!reply_in_listener);
  return p;
}

}  // namespace robosync::lab::latency
