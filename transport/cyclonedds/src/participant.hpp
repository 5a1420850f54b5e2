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
#include <vector>

#include "cyclonedds_qos.hpp"
#include "robosync/transport/cyclonedds.hpp"

namespace robosync::transport::cyclonedds_detail {

inline void check(dds_entity_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error("Cyclone DDS refused " + what + ": " + dds_strretcode(e));
}

/// The DDS Security plugins Debian's libddsc0debian ships (not on the loader's path: full names),
/// with `s`'s credentials, as participant QoS properties.
inline void security_qos(dds_qos_t* q, const DdsSecurity& s) {
  const auto uri = [](const std::string& path) { return "file:" + path; };
  const std::string dir = ROBOSYNC_CYCLONE_SECURITY_DIR;
  if (dir.empty()) {
    throw std::runtime_error("DDS Security on Cyclone DDS: this build found no Cyclone security plugins "
                             "(libdds_security_auth.so; Debian: package libddsc0debian): run the swarm on Fast DDS");
  }
  const struct {
    const char* name;
    std::string value;
  } props[] = {
      {"dds.sec.auth.library.path", dir + "/libdds_security_auth.so"},
      {"dds.sec.auth.library.init", "init_authentication"},
      {"dds.sec.auth.library.finalize", "finalize_authentication"},
      {"dds.sec.auth.identity_ca", uri(s.identity_ca)},
      {"dds.sec.auth.identity_certificate", uri(s.certificate)},
      {"dds.sec.auth.private_key", uri(s.private_key)},
      {"dds.sec.access.library.path", dir + "/libdds_security_ac.so"},
      {"dds.sec.access.library.init", "init_access_control"},
      {"dds.sec.access.library.finalize", "finalize_access_control"},
      {"dds.sec.access.permissions_ca", uri(s.permissions_ca)},
      {"dds.sec.access.governance", uri(s.governance)},
      {"dds.sec.access.permissions", uri(s.permissions)},
      {"dds.sec.crypto.library.path", dir + "/libdds_security_crypto.so"},
      {"dds.sec.crypto.library.init", "init_crypto"},
      {"dds.sec.crypto.library.finalize", "finalize_crypto"},
  };
  for (const auto& p : props) dds_qset_prop(q, p.name, p.value.c_str());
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
    if (c.security.enabled()) check_security(c.security);  // names the bad file; Cyclone would not
    secured_ = c.security.enabled();
    Domains::acquire(c);
    Qos pq;
    if (secured_) security_qos(pq.q, c.security);
    if (!c.participant_user_data.empty()) dds_qset_userdata(pq.q, c.participant_user_data.data(), c.participant_user_data.size());
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(c.domain_id), pq.q, nullptr);
    if (participant_ < 0) {
      Domains::release(domain_id_);
      check(participant_, "a participant on domain " + std::to_string(c.domain_id) +
                              (secured_ ? " (DDS Security: the plugins refused the governance or permissions document; "
                                          "Cyclone's log says which)"
                                        : ""));
    }
    try {
      publisher_ = publisher({c.partition});
      subscriber_ = subscriber({c.partition});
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

  [[nodiscard]] dds_entity_t entity() const { return participant_; }

  dds_entity_t topic(const dds_topic_descriptor_t& desc, const char* name) {
    const dds_entity_t t = dds_create_topic(participant_, &desc, name, nullptr, nullptr);
    check(t, std::string("topic ") + name);
    return t;
  }
  /// One more publisher or subscriber, in `partitions` (an empty name: the default partition).
  dds_entity_t publisher(const std::vector<std::string>& partitions) {
    Qos q;
    set_partitions(q.q, partitions);
    const dds_entity_t p = dds_create_publisher(participant_, q.q, nullptr);
    check(p, "a publisher");
    return p;
  }
  dds_entity_t subscriber(const std::vector<std::string>& partitions) {
    Qos q;
    set_partitions(q.q, partitions);
    const dds_entity_t s = dds_create_subscriber(participant_, q.q, nullptr);
    check(s, "a subscriber");
    return s;
  }

  /// A writer of the participant's publisher, or of `on`.
  dds_entity_t writer(dds_entity_t topic, const dds_qos_t* q, const char* name, dds_entity_t on = 0) {
    const dds_entity_t w = dds_create_writer(on != 0 ? on : publisher_, topic, q, nullptr);
    check(w, std::string("a writer on ") + name + refusal_hint());
    return w;
  }
  dds_entity_t reader(dds_entity_t topic, const dds_qos_t* q, dds_listener_t* l, const char* name, dds_entity_t on = 0) {
    const dds_entity_t r = dds_create_reader(on != 0 ? on : subscriber_, topic, q, l);
    dds_delete_listener(l);  // the reader keeps a copy
    check(r, std::string("a reader on ") + name + refusal_hint());
    return r;
  }

 private:
  static void set_partitions(dds_qos_t* q, const std::vector<std::string>& partitions) {
    std::vector<const char*> names;
    for (const auto& p : partitions) {
      if (!p.empty()) names.push_back(p.c_str());
    }
    if (!names.empty()) dds_qset_partition(q, static_cast<uint32_t>(names.size()), names.data());
  }
  /// Under DDS Security a refused entity is, nearly always, one the permissions do not grant.
  [[nodiscard]] std::string refusal_hint() const {
    return secured_ ? " (DDS Security: this participant's permissions do not grant it, docs/security.md)" : "";
  }

  bool secured_ = false;
  int domain_id_;
  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
};

}  // namespace robosync::transport::cyclonedds_detail
