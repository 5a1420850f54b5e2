#pragma once

// The Fast DDS participant every robosync endpoint creates (the swarm's backend and the ROS 2
// endpoints alike); its QoS (discovery, lease, transports) is fastdds_qos.hpp's participant_qos.
// Internal to transport/fastdds/src.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "fastdds_qos.hpp"
#include "robosync/transport/dds.hpp"

namespace robosync::transport::fastdds_detail {

/// Owns a participant and deletes everything it created, in order.
class Participant {
 public:
  Participant(const DdsConfig& c, const std::string& name) {
    validate(c);
    if (c.security.enabled()) check_security(c.security);  // names the bad file; Fast DDS would not
    const dds::DomainParticipantQos pqos = participant_qos(c, name);
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<dds::DomainId_t>(c.domain_id), pqos, nullptr, dds::StatusMask::none());
    if (participant_ == nullptr) {
      throw std::runtime_error("Fast DDS refused to create a participant on domain " + std::to_string(c.domain_id) +
                               (c.security.enabled() ? " (DDS Security: the plugins refused the governance or permissions "
                                                       "document; Fast DDS's log above says which)"
                                                     : ""));
    }
    secured_ = c.security.enabled();
    publisher_ = publisher({c.partition});
    subscriber_ = subscriber({c.partition});
  }

  ~Participant() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  template <class PubSubType>
  dds::Topic* topic(const char* name) {
    dds::TypeSupport type(new PubSubType());
    type.register_type(participant_);
    dds::Topic* t = participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error(std::string("Fast DDS refused topic ") + name);
    return t;
  }

  [[nodiscard]] eprosima::fastrtps::rtps::GUID_t guid() const { return participant_->guid(); }

  /// The publisher's and subscriber's defaults: the XML profile's when there is one.
  [[nodiscard]] dds::DataWriterQos default_writer_qos() const { return publisher_->get_default_datawriter_qos(); }
  [[nodiscard]] dds::DataReaderQos default_reader_qos() const { return subscriber_->get_default_datareader_qos(); }

  /// One more publisher, in `partitions` (an empty name: the default partition).
  dds::Publisher* publisher(const std::vector<std::string>& partitions) {
    dds::PublisherQos q = dds::PUBLISHER_QOS_DEFAULT;
    for (const auto& p : partitions) {
      if (!p.empty()) q.partition().push_back(p.c_str());
    }
    dds::Publisher* pub = participant_->create_publisher(q);
    if (pub == nullptr) throw std::runtime_error("Fast DDS refused a publisher");
    return pub;
  }
  dds::Subscriber* subscriber(const std::vector<std::string>& partitions) {
    dds::SubscriberQos q = dds::SUBSCRIBER_QOS_DEFAULT;
    for (const auto& p : partitions) {
      if (!p.empty()) q.partition().push_back(p.c_str());
    }
    dds::Subscriber* sub = participant_->create_subscriber(q);
    if (sub == nullptr) throw std::runtime_error("Fast DDS refused a subscriber");
    return sub;
  }

  /// A writer of the participant's publisher, or of `on`.
  dds::DataWriter* writer(dds::Topic* t, const dds::DataWriterQos& q, dds::Publisher* on = nullptr) {
    dds::Publisher* pub = on != nullptr ? on : publisher_;
    dds::DataWriter* w = pub->create_datawriter(t, q);
    if (w == nullptr) throw std::runtime_error("Fast DDS refused a writer on " + t->get_name() + refusal_hint(pub->get_qos().partition()));
    return w;
  }

  dds::DataReader* reader(dds::Topic* t, const dds::DataReaderQos& q, dds::DataReaderListener* l, dds::Subscriber* on = nullptr) {
    dds::Subscriber* sub = on != nullptr ? on : subscriber_;
    dds::DataReader* r = sub->create_datareader(t, q, l, dds::StatusMask::all());
    if (r == nullptr) throw std::runtime_error("Fast DDS refused a reader on " + t->get_name() + refusal_hint(sub->get_qos().partition()));
    return r;
  }

 private:
  /// Under DDS Security a refused entity is, nearly always, one the permissions do not grant.
  [[nodiscard]] std::string refusal_hint(const dds::PartitionQosPolicy& partitions) const {
    if (!secured_) return "";
    std::string names;
    for (auto it = partitions.begin(); it != partitions.end(); ++it) names += (names.empty() ? "" : ", ") + std::string(it->name());
    return " in partition(s) [" + names + "]: DDS Security: this participant's permissions do not grant it (docs/security.md)";
  }

  bool secured_ = false;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};


}  // namespace robosync::transport::fastdds_detail
