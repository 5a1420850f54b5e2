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

#include "fastdds_qos.hpp"
#include "robosync/transport/dds.hpp"

namespace robosync::transport::fastdds_detail {

/// Owns a participant and deletes everything it created, in order.
class Participant {
 public:
  Participant(const DdsConfig& c, const std::string& name) {
    validate(c);
    const dds::DomainParticipantQos pqos = participant_qos(c, name);
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<dds::DomainId_t>(c.domain_id), pqos, nullptr, dds::StatusMask::none());
    if (participant_ == nullptr) {
      throw std::runtime_error("Fast DDS refused to create a participant on domain " + std::to_string(c.domain_id));
    }
    dds::PublisherQos pub = dds::PUBLISHER_QOS_DEFAULT;
    dds::SubscriberQos sub = dds::SUBSCRIBER_QOS_DEFAULT;
    if (!c.partition.empty()) {
      pub.partition().push_back(c.partition.c_str());
      sub.partition().push_back(c.partition.c_str());
    }
    publisher_ = participant_->create_publisher(pub);
    subscriber_ = participant_->create_subscriber(sub);
    if (publisher_ == nullptr || subscriber_ == nullptr) throw std::runtime_error("Fast DDS refused a publisher or subscriber");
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

  /// The publisher's and subscriber's defaults: the XML profile's when there is one.
  [[nodiscard]] dds::DataWriterQos default_writer_qos() const { return publisher_->get_default_datawriter_qos(); }
  [[nodiscard]] dds::DataReaderQos default_reader_qos() const { return subscriber_->get_default_datareader_qos(); }

  dds::DataWriter* writer(dds::Topic* t, const dds::DataWriterQos& q) {
    dds::DataWriter* w = publisher_->create_datawriter(t, q);
    if (w == nullptr) throw std::runtime_error("Fast DDS refused a writer on " + t->get_name());
    return w;
  }

  dds::DataReader* reader(dds::Topic* t, const dds::DataReaderQos& q, dds::DataReaderListener* l) {
    dds::DataReader* r = subscriber_->create_datareader(t, q, l, dds::StatusMask::all());
    if (r == nullptr) throw std::runtime_error("Fast DDS refused a reader on " + t->get_name());
    return r;
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};


}  // namespace robosync::transport::fastdds_detail
