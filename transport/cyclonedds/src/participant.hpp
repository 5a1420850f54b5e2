#pragma once

// The Cyclone DDS participant every robosync endpoint creates (the swarm's backend and the ROS 2
// endpoints alike), with the per-process domain configuration they share (docs/dds.md).
// Internal to transport/cyclonedds/src.
#include <dds/dds.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>

#include "cyclonedds_qos.hpp"
#include "robosync/transport/cyclonedds.hpp"

namespace robosync::transport::cyclonedds_detail {

inline void check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error("Cyclone DDS refused " + what + ": " + dds_strretcode(e));
}

/// RAII for a dds_qos_t.
struct Qos {
  Qos() : q(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(q); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* q;
};

/// Domains this process configured with dds_create_domain, shared by its participants: Cyclone
/// configures a domain once per process, and it must outlive every participant in it.
class Domains {
 public:
  static void acquire(const DdsConfig& c) {
    std::lock_guard lock(mutex());
    auto& e = table()[c.domain_id];
    if (e.count++ > 0) return;
    const char* uri = std::getenv("CYCLONEDDS_URI");
    if (uri != nullptr && *uri != '\0') return;  // the user's configuration wins
    const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(c.domain_id), cyclonedds_domain_config(c).c_str());
    // PRECONDITION_NOT_MET: the domain exists already (a participant made it): use it as it is.
    if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) {
      --e.count;
      check(d, "domain " + std::to_string(c.domain_id));
    }
    e.domain = d > 0 ? d : 0;
  }
  static void release(int domain_id) {
    std::lock_guard lock(mutex());
    auto it = table().find(domain_id);
    if (it == table().end() || --it->second.count > 0) return;
    if (it->second.domain > 0) dds_delete(it->second.domain);
    table().erase(it);
  }

 private:
  struct Entry {
    dds_entity_t domain = 0;
    int count = 0;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static std::map<int, Entry>& table() {
    static std::map<int, Entry> t;
    return t;
  }
};

/// Owns a participant (deleting it deletes everything it created) and its domain reference.
class Participant {
 public:
  Participant(const DdsConfig& c, const std::string& /*name*/) : domain_id_(c.domain_id) {
    validate(c);
    Domains::acquire(c);
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(c.domain_id), nullptr, nullptr);
    if (participant_ < 0) {
      Domains::release(domain_id_);
      check(participant_, "a participant on domain " + std::to_string(c.domain_id));
    }
    try {
      Qos ps;
      if (!c.partition.empty()) dds_qset_partition1(ps.q, c.partition.c_str());
      publisher_ = dds_create_publisher(participant_, ps.q, nullptr);
      check(publisher_, "a publisher");
      subscriber_ = dds_create_subscriber(participant_, ps.q, nullptr);
      check(subscriber_, "a subscriber");
    } catch (...) {
      dds_delete(participant_);
      Domains::release(domain_id_);
      throw;
    }
  }
  ~Participant() {
    dds_delete(participant_);  // waits for listeners still running
    Domains::release(domain_id_);
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t topic(const dds_topic_descriptor_t& desc, const char* name) {
    const dds_entity_t t = dds_create_topic(participant_, &desc, name, nullptr, nullptr);
    check(t, std::string("topic ") + name);
    return t;
  }
  dds_entity_t writer(dds_entity_t topic, const dds_qos_t* q, const char* name) {
    const dds_entity_t w = dds_create_writer(publisher_, topic, q, nullptr);
    check(w, std::string("a writer on ") + name);
    return w;
  }
  dds_entity_t reader(dds_entity_t topic, const dds_qos_t* q, dds_listener_t* l, const char* name) {
    const dds_entity_t r = dds_create_reader(subscriber_, topic, q, l);
    dds_delete_listener(l);  // the reader keeps a copy
    check(r, std::string("a reader on ") + name);
    return r;
  }

 private:
  int domain_id_;
  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
};

}  // namespace robosync::transport::cyclonedds_detail
