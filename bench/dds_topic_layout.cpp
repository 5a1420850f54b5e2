// robosync_dds_topic_layout: one keyed state topic vs one unkeyed topic per robot, measured.
//
// A measurement tool, not product code. The parent process runs a list of cases; for each case it
// starts N copies of itself ("agents", `--role agent`) on a private Fast DDS domain restricted to
// 127.0.0.1. Every agent publishes a ~430-byte joint state (3 x 16 doubles + header) at --rate Hz
// on absolute deadlines (clock_nanosleep TIMER_ABSTIME, CLOCK_MONOTONIC) and reads all its peers:
//   keyed      one topic keyed by robot_id (robosync::wire::JointState, the product's type and
//              layout): one writer and one reader per agent; the reader also gets its own samples.
//   per-robot  one unkeyed topic per robot (bench/layout.idl): one writer, N-1 readers per agent.
// each over "udp" (UDPv4 only, data-sharing off) and over "shm" (shared-memory transport + UDPv4
// on loopback, data-sharing AUTO: Fast DDS picks; the product's Shm setting); optionally over
// "shmonly" (shared-memory transport alone, discovery included; data-sharing AUTO). QoS is the product's state QoS: best effort,
// keep last 1, volatile, MANUAL_BY_TOPIC liveliness with the lease.
//
// Per case: one-way latency (take() time - source stamp, both CLOCK_MONOTONIC) min/p50/p99/p99.9/
// max, samples lost, CPU per agent (getrusage, during the window and in total), discovery time
// (participant creation -> all writers and readers matched), publisher late wake-ups, and what
// carried the data (data-sharing segments mapped in the agents, UDP datagrams sent on the host).
// Cases alternate order between repeats; ratios per-robot/keyed are taken within one repeat.
// Writes DIR/cases.csv, DIR/summary.json, prints a table.
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "layout.h"
#include "layoutPubSubTypes.h"
#include "robosync.h"
#include "robosyncPubSubTypes.h"

namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using json = nlohmann::json;

const auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
constexpr int kJoints = 16;  // 3 x 16 doubles + header: the ~400-byte state of dds-notes.md

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until(std::int64_t t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

double cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

Duration_t duration(double s) {
  const auto sec = static_cast<std::int32_t>(std::floor(s));
  return {sec, static_cast<std::uint32_t>(std::llround((s - sec) * 1e9))};
}

std::string robot_name(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "r%02d", i);
  return b;
}

// ---------------------------------------------------------------------------------------------
// Agent role
// ---------------------------------------------------------------------------------------------

struct AgentConfig {
  int index = 0;
  int agents = 3;
  bool per_robot = false;
  std::string transport = "udp";  // udp | shm | shmonly
  int domain = 0;
  std::string tag;           // partition and topic prefix: unique per case, so runs never mix
  std::int64_t t_start = 0;  // first in-window tick (CLOCK_MONOTONIC ns), common to all agents
  double seconds = 5.0;
  int rate = 1000;
  double lease_s = 0.1;
  std::string result;
};

/// What one agent saw from its peers; fed from Fast DDS listener threads.
class Receiver {
 public:
  Receiver(int agents, int self, std::uint64_t window_samples)
      : self_(self), window_(window_samples), seen_(static_cast<std::size_t>(agents)),
        received_(static_cast<std::size_t>(agents), 0) {
    for (int p = 0; p < agents; ++p) {
      if (p != self) seen_[static_cast<std::size_t>(p)].assign(window_samples, false);
    }
    latency_ns_.reserve(static_cast<std::size_t>(agents) * window_samples + 1024);
  }

  void add(int peer, std::uint64_t incarnation, std::uint64_t seq, std::int64_t stamp, std::int64_t t) {
    std::lock_guard lock(mutex_);
    if (peer == self_) {
      ++self_samples_;
      return;
    }
    if (peer < 0 || peer >= static_cast<int>(seen_.size())) {
      ++unknown_;
      return;
    }
    if (incarnation == 0) {  // warm-up sample, published before the window
      ++warmup_;
      return;
    }
    if (seq >= window_) {
      ++unknown_;
      return;
    }
    std::vector<bool>& seen = seen_[static_cast<std::size_t>(peer)];
    if (seen[seq]) {
      ++duplicates_;
      return;
    }
    seen[seq] = true;
    ++received_[static_cast<std::size_t>(peer)];
    latency_ns_.push_back(t - stamp);
  }

  json report() {
    std::lock_guard lock(mutex_);
    std::uint64_t lost = 0;
    for (std::size_t p = 0; p < seen_.size(); ++p) {
      if (static_cast<int>(p) != self_) lost += window_ - received_[p];
    }
    return {{"received", received_}, {"lost", lost}, {"duplicates", duplicates_},
            {"self_samples", self_samples_}, {"warmup_samples", warmup_}, {"unknown", unknown_},
            {"latency_ns", latency_ns_}};
  }

 private:
  int self_;
  std::uint64_t window_;
  std::mutex mutex_;
  std::vector<std::vector<bool>> seen_;
  std::vector<std::uint64_t> received_;
  std::vector<std::int64_t> latency_ns_;
  std::uint64_t self_samples_ = 0, warmup_ = 0, unknown_ = 0, duplicates_ = 0;
};

int peer_of(const char* id) {
  if (id[0] != 'r') return -1;
  char* end = nullptr;
  const long v = std::strtol(id + 1, &end, 10);
  return (end == id + 1 || *end != '\0') ? -1 : static_cast<int>(v);
}

/// One listener per reader. fixed_peer >= 0: the topic names the robot (per-robot layout);
/// otherwise the key (robot_id) does.
template <class Sample>
class Listener final : public dds::DataReaderListener {
 public:
  Listener(Receiver& r, int fixed_peer) : receiver_(r), fixed_peer_(fixed_peer) {}
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == kOk) {
      const std::int64_t t = now_ns();
      if (!info.valid_data) continue;
      const int peer = fixed_peer_ >= 0 ? fixed_peer_ : peer_of(sample_.robot_id().c_str());
      receiver_.add(peer, sample_.incarnation(), sample_.seq(), sample_.source_time_ns(), t);
    }
  }

 private:
  Receiver& receiver_;
  int fixed_peer_;
  Sample sample_;
};

/// Which shared-memory segments this process has mapped: Fast DDS names its data-sharing pools
/// fast_datasharing_* and its shared-memory transport segments fastrtps_*.
json mapped_shm() {
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> datasharing, transport, other;
  std::string line;
  while (std::getline(maps, line)) {
    const auto pos = line.find("/dev/shm/");
    if (pos == std::string::npos) continue;
    std::string name = line.substr(pos + 9);
    if (const auto sp = name.find(' '); sp != std::string::npos) name.resize(sp);
    if (name.rfind("fast_datasharing", 0) == 0) {
      datasharing.insert(name);
    } else if (name.rfind("fastrtps", 0) == 0) {
      transport.insert(name);
    } else {
      other.insert(name);
    }
  }
  return {{"datasharing_segments", datasharing.size()}, {"shm_transport_segments", transport.size()},
          {"other_segments", other.size()}};
}

int threads_now() {
  std::ifstream st("/proc/self/status");
  std::string line;
  while (std::getline(st, line)) {
    if (line.rfind("Threads:", 0) == 0) return std::atoi(line.c_str() + 8);
  }
  return -1;
}

template <class Sample>
void fill(Sample& s, int self) {
  s.robot_id(robot_name(self));
  s.q().assign(kJoints, 0.1);
  s.qd().assign(kJoints, 0.2);
  s.qdd().assign(kJoints, 0.3);
}

int run_agent(const AgentConfig& c) {
  const std::int64_t t_begin = now_ns();
  const double cpu_begin = cpu_s();
  const auto window = static_cast<std::uint64_t>(std::llround(c.seconds * c.rate));
  const std::int64_t period = 1'000'000'000 / c.rate;
  Receiver receiver(c.agents, c.index, window);

  dds::DomainParticipantQos pqos = dds::PARTICIPANT_QOS_DEFAULT;
  pqos.name("layout-" + c.tag + "-" + robot_name(c.index));
  auto& builtin = pqos.wire_protocol().builtin;
  builtin.discovery_config.leaseDuration = duration(std::max(c.lease_s, 0.1));
  builtin.discovery_config.leaseDuration_announcementperiod = duration(std::max(c.lease_s, 0.1) / 3.0);
  pqos.transport().use_builtin_transports = false;
  if (c.transport != "udp") {
    pqos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  }
  if (c.transport != "shmonly") {
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");  // nothing leaves loopback
    pqos.transport().user_transports.push_back(udp);
  }
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* participant =
      factory->create_participant(static_cast<dds::DomainId_t>(c.domain), pqos, nullptr, dds::StatusMask::none());
  if (participant == nullptr) {
    std::cerr << "agent " << c.index << ": no participant\n";
    return 2;
  }
  dds::PublisherQos pubq = dds::PUBLISHER_QOS_DEFAULT;
  dds::SubscriberQos subq = dds::SUBSCRIBER_QOS_DEFAULT;
  pubq.partition().push_back(c.tag.c_str());
  subq.partition().push_back(c.tag.c_str());
  dds::Publisher* publisher = participant->create_publisher(pubq);
  dds::Subscriber* subscriber = participant->create_subscriber(subq);

  // The product's state QoS (transport/fastdds/src/fastdds_transport.cpp).
  dds::DataWriterQos wq = dds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  wq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  wq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  wq.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  wq.liveliness().lease_duration = duration(c.lease_s);
  wq.liveliness().announcement_period = duration(c.lease_s / 3.0);
  dds::DataReaderQos rq = dds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = dds::BEST_EFFORT_RELIABILITY_QOS;
  rq.durability().kind = dds::VOLATILE_DURABILITY_QOS;
  rq.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 1;
  rq.liveliness().kind = dds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
  rq.liveliness().lease_duration = duration(c.lease_s);
  if (c.transport == "udp") {  // UDP only: else unkeyed types go by data-sharing (dds-notes.md)
    wq.data_sharing().off();
    rq.data_sharing().off();
  }

  std::vector<std::unique_ptr<dds::DataReaderListener>> listeners;
  std::vector<dds::DataReader*> readers;
  dds::DataWriter* writer = nullptr;
  robosync::wire::JointState keyed_out;
  robosync::layoutbench::JointStateUnkeyed unkeyed_out;
  int expect_reader_matches = 0;  // per reader
  int expect_writer_matches = 0;
  if (!c.per_robot) {
    dds::TypeSupport type(new robosync::wire::JointStatePubSubType());
    type.register_type(participant);
    dds::Topic* topic = participant->create_topic(c.tag + "_state", type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    writer = publisher->create_datawriter(topic, wq);
    listeners.push_back(std::make_unique<Listener<robosync::wire::JointState>>(receiver, -1));
    readers.push_back(subscriber->create_datareader(topic, rq, listeners.back().get(), dds::StatusMask::data_available()));
    // The reader matches every writer of the topic, its own participant's included.
    expect_reader_matches = c.agents;
    expect_writer_matches = c.agents;
    fill(keyed_out, c.index);
  } else {
    dds::TypeSupport type(new robosync::layoutbench::JointStateUnkeyedPubSubType());
    type.register_type(participant);
    for (int p = 0; p < c.agents; ++p) {
      dds::Topic* topic =
          participant->create_topic(c.tag + "_state_" + robot_name(p), type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
      if (p == c.index) {
        writer = publisher->create_datawriter(topic, wq);
      } else {
        listeners.push_back(std::make_unique<Listener<robosync::layoutbench::JointStateUnkeyed>>(receiver, p));
        readers.push_back(subscriber->create_datareader(topic, rq, listeners.back().get(), dds::StatusMask::data_available()));
      }
    }
    expect_reader_matches = 1;
    expect_writer_matches = c.agents - 1;
    fill(unkeyed_out, c.index);
  }
  if (writer == nullptr || std::find(readers.begin(), readers.end(), nullptr) != readers.end()) {
    std::cerr << "agent " << c.index << ": Fast DDS refused a writer or reader\n";
    return 2;
  }
  const std::int64_t t_created = now_ns();

  auto all_matched = [&] {
    dds::PublicationMatchedStatus ps;
    writer->get_publication_matched_status(ps);
    if (ps.current_count < expect_writer_matches) return false;
    for (dds::DataReader* r : readers) {
      dds::SubscriptionMatchedStatus ss;
      r->get_subscription_matched_status(ss);
      if (ss.current_count < expect_reader_matches) return false;
    }
    return true;
  };

  // Ticks on the common grid t_start + k * period; k < 0 is warm-up (incarnation 0).
  std::int64_t k = (now_ns() - c.t_start) / period;  // truncates toward zero: next tick below
  if (now_ns() > c.t_start) ++k;
  std::int64_t t_matched = -1;
  std::uint64_t late_wakeups = 0;  // woke more than one period after the deadline
  std::int64_t max_late = 0;
  double cpu_window_begin = 0.0;
  json maps_in_window;
  int threads_in_window = -1;
  const auto last = static_cast<std::int64_t>(window) - 1;
  for (; k <= last; ++k) {
    const std::int64_t deadline = c.t_start + k * period;
    sleep_until(deadline);
    const std::int64_t woke = now_ns();
    if (k >= 0) {
      max_late = std::max(max_late, woke - deadline);
      if (woke - deadline > period) ++late_wakeups;
    }
    if (k == 0) cpu_window_begin = cpu_s();
    if (t_matched < 0 && all_matched()) t_matched = now_ns();
    const std::uint64_t inc = k < 0 ? 0 : 1;
    const std::uint64_t seq = k < 0 ? 0 : static_cast<std::uint64_t>(k);
    if (!c.per_robot) {
      keyed_out.incarnation(inc);
      keyed_out.seq(seq);
      keyed_out.source_time_ns(now_ns());
      writer->write(&keyed_out);
    } else {
      unkeyed_out.incarnation(inc);
      unkeyed_out.seq(seq);
      unkeyed_out.source_time_ns(now_ns());
      writer->write(&unkeyed_out);
    }
    if (k == last / 2) {
      maps_in_window = mapped_shm();
      threads_in_window = threads_now();
    }
  }
  // Tail: let the last samples arrive, then stop counting.
  sleep_until(c.t_start + static_cast<std::int64_t>(window) * period + 150'000'000);
  const double cpu_window_end = cpu_s();
  json out = receiver.report();
  const double cpu_end = cpu_s();
  const std::int64_t t_end = now_ns();
  const std::uint64_t sent = window;

  out["index"] = c.index;
  out["expected_per_peer"] = window;
  out["discovery_ms"] = t_matched < 0 ? -1.0 : static_cast<double>(t_matched - t_begin) * 1e-6;
  out["matched_before_window"] = t_matched >= 0 && t_matched <= c.t_start;
  out["setup_ms"] = static_cast<double>(t_created - t_begin) * 1e-6;
  out["process_start_ns"] = t_begin;
  out["matched_ns"] = t_matched;
  const double window_wall = static_cast<double>(t_end - c.t_start) * 1e-9;
  out["cpu_window_s"] = cpu_window_end - cpu_window_begin;
  out["cpu_window_pct"] = 100.0 * (cpu_window_end - cpu_window_begin) / window_wall;
  out["cpu_total_s"] = cpu_end - cpu_begin;
  out["late_wakeups"] = late_wakeups;
  out["max_wake_late_us"] = static_cast<double>(max_late) * 1e-3;
  out["threads"] = threads_in_window;
  out["maps"] = maps_in_window;
  out["sent"] = sent;
  {
    // Written before teardown: a crash while Fast DDS deletes the participant keeps the figures
    // (the parent still counts the agent as failed from its exit status).
    std::ofstream f(c.result);
    f << out.dump();
    if (!f.good()) return 3;
  }
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Parent role
// ---------------------------------------------------------------------------------------------

struct Case {
  int agents;
  bool per_robot;
  std::string transport;
  int repeat;
  [[nodiscard]] std::string layout() const { return per_robot ? "per-robot" : "keyed"; }
};

std::vector<pid_t> g_children;
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

void kill_children() {
  for (pid_t p : g_children) {
    if (p > 0) kill(p, SIGKILL);
  }
  for (pid_t p : g_children) {
    if (p > 0) waitpid(p, nullptr, 0);
  }
  g_children.clear();
}

/// UDP datagrams sent in this network namespace (everyone's, not only ours).
long long udp_out_datagrams() {
  std::ifstream f("/proc/net/snmp");
  std::string header, values;
  while (std::getline(f, header) && std::getline(f, values)) {
    if (header.rfind("Udp:", 0) != 0) continue;
    std::istringstream hs(header), vs(values);
    std::string h, v;
    while (hs >> h && vs >> v) {
      if (h == "OutDatagrams") return std::atoll(v.c_str());
    }
  }
  return -1;
}

/// Packets sent on every interface but lo (everyone's): must not move because of us.
long long non_loopback_tx_packets() {
  std::ifstream f("/proc/net/dev");
  std::string line;
  long long total = 0;
  while (std::getline(f, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(' '));
    if (name == "lo") continue;
    std::istringstream vs(line.substr(colon + 1));
    long long v[10] = {};
    for (long long& x : v) vs >> x;
    total += v[9];  // rx: bytes packets errs drop fifo frame compressed multicast; tx: bytes packets
  }
  return total;
}

/// After a crash: Fast DDS leaves the shared-memory port segments of the dead participants.
/// Removes those of OUR private domain's port range that nobody listens on any more (a listening
/// port keeps its fastrtps_port<P>_el lock file; `fastdds shm clean` has removed stale ones).
int remove_stale_ports(int domain) {
  const int base = 7400 + 250 * domain;  // RTPS default port mapping: PB + DG * domain
  int removed = 0;
  for (int port = base; port < base + 250; ++port) {
    const std::string seg = "/dev/shm/fastrtps_port" + std::to_string(port);
    struct stat st {};
    if (stat(seg.c_str(), &st) != 0 || stat((seg + "_el").c_str(), &st) == 0) continue;
    if (unlink(seg.c_str()) == 0) ++removed;
    unlink(("/dev/shm/sem.fastrtps_port" + std::to_string(port) + "_mutex").c_str());
  }
  return removed;
}

double percentile(const std::vector<std::int64_t>& sorted, double p) {
  if (sorted.empty()) return std::nan("");
  const auto i = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
  return static_cast<double>(sorted[std::min(sorted.size() - 1, i == 0 ? 0 : i - 1)]) * 1e-3;
}

struct Options {
  double seconds = 5.0;
  std::vector<int> agents = {3, 8};
  int repeats = 2;
  int rate = 1000;
  double warmup = 2.0;
  double lease = 0.1;
  int domain = -1;
  std::string out;
  std::vector<std::string> transports = {"udp", "shm"};
};

json run_case(const Options& o, const Case& cs, int index, const std::string& self, const std::string& workdir) {
  char tag[64];
  std::snprintf(tag, sizeof tag, "lay%d_%02d", static_cast<int>(getpid()), index);
  const std::int64_t spawn = now_ns();
  // Eight processes loading Fast DDS on two cores take a while; the warm-up covers discovery.
  const std::int64_t t_start = spawn + static_cast<std::int64_t>(o.warmup * 1e9);
  std::vector<std::string> results;
  for (int i = 0; i < cs.agents; ++i) {
    results.push_back(workdir + "/" + tag + "_" + robot_name(i) + ".json");
    std::vector<std::string> args = {self,
                                     "--role", "agent",
                                     "--index", std::to_string(i),
                                     "--agents", std::to_string(cs.agents),
                                     "--layout", cs.layout(),
                                     "--transport", cs.transport,
                                     "--domain", std::to_string(o.domain),
                                     "--tag", tag,
                                     "--t-start", std::to_string(t_start),
                                     "--seconds", std::to_string(o.seconds),
                                     "--rate", std::to_string(o.rate),
                                     "--lease", std::to_string(o.lease),
                                     "--result", results.back()};
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);  // never outlive the parent
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv("/proc/self/exe", argv.data());
      std::_Exit(127);
    }
    g_children.push_back(pid);
  }
  // Bounded: the window, the tail and generous slack for teardown, then SIGKILL.
  const std::int64_t give_up = t_start + static_cast<std::int64_t>((o.seconds + 10.0) * 1e9);
  // UDP datagrams sent host-wide during the window only (warm-up and teardown excluded).
  const std::int64_t t_end = t_start + static_cast<std::int64_t>(o.seconds * 1e9);
  long long udp_before = -1, udp_after = -1;
  int failed = 0, crashed = 0;
  std::size_t alive = g_children.size();
  while (alive > 0) {
    const std::int64_t t = now_ns();
    if (udp_before < 0 && t >= t_start) udp_before = udp_out_datagrams();
    if (udp_after < 0 && t >= t_end) udp_after = udp_out_datagrams();
    for (pid_t& p : g_children) {
      if (p <= 0) continue;
      int status = 0;
      if (waitpid(p, &status, WNOHANG) == p) {
        if (WIFSIGNALED(status)) ++crashed;
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
        p = -1;
        --alive;
      }
    }
    if (alive == 0) break;
    if (g_stop != 0 || now_ns() > give_up) {
      failed += static_cast<int>(alive);
      kill_children();
      break;
    }
    usleep(5'000);
  }
  g_children.clear();

  // Merge the agents' reports.
  std::vector<std::int64_t> lat;
  std::uint64_t lost = 0, received = 0, duplicates = 0, late = 0;
  double max_late_us = 0.0;
  std::vector<double> cpu_pct, cpu_total, disc_ms;
  double cpu_window_sum = 0.0;
  std::uint64_t sent_total = 0;
  int missing = 0;
  int not_matched_in_time = 0, ds_agents = 0, threads_max = 0, shm_segments_max = 0;
  std::int64_t last_matched = 0;
  for (const auto& path : results) {
    std::ifstream f(path);
    if (!f) {
      ++missing;
      continue;
    }
    json a = json::parse(f);
    std::remove(path.c_str());
    for (std::int64_t v : a["latency_ns"]) lat.push_back(v);
    lost += a["lost"].get<std::uint64_t>();
    duplicates += a["duplicates"].get<std::uint64_t>();
    for (std::uint64_t v : a["received"]) received += v;
    late += a["late_wakeups"].get<std::uint64_t>();
    max_late_us = std::max(max_late_us, a["max_wake_late_us"].get<double>());
    cpu_pct.push_back(a["cpu_window_pct"].get<double>());
    cpu_window_sum += a["cpu_window_s"].get<double>();
    sent_total += a.value("sent", std::uint64_t{0});
    cpu_total.push_back(a["cpu_total_s"].get<double>());
    disc_ms.push_back(a["discovery_ms"].get<double>());
    if (!a["matched_before_window"].get<bool>()) ++not_matched_in_time;
    last_matched = std::max(last_matched, a["matched_ns"].get<std::int64_t>());
    if (a["maps"].value("datasharing_segments", 0) > 0) ++ds_agents;
    threads_max = std::max(threads_max, a["threads"].get<int>());
    shm_segments_max = std::max(shm_segments_max, a["maps"].value("shm_transport_segments", 0));
  }
  std::sort(lat.begin(), lat.end());
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
  };
  auto maxv = [](const std::vector<double>& v) { return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()); };
  const auto expected = static_cast<std::uint64_t>(cs.agents) * static_cast<std::uint64_t>(cs.agents - 1) *
                        static_cast<std::uint64_t>(std::llround(o.seconds * o.rate));
  const double udp_per_sample = received == 0 || udp_before < 0 || udp_after < 0
                                    ? std::nan("")
                                    : static_cast<double>(udp_after - udp_before) / static_cast<double>(received);
  // What carried the samples, from evidence: data-sharing pools mapped in every agent, and
  // host-wide UDP datagrams per delivered sample (about 1 when UDP carries every sample).
  const bool udp_carried = std::isfinite(udp_per_sample) && udp_per_sample > 0.5;
  std::string path;
  if (ds_agents == cs.agents && !udp_carried) {
    path = "data-sharing";
  } else if (cs.transport == "udp") {
    path = udp_carried ? "UDPv4" : "UDPv4?";
  } else if (ds_agents > 0) {
    path = "mixed";
  } else {
    path = udp_carried ? "UDPv4+SHM" : "SHM transport";
  }
  json r = {{"case", index},
            {"agents", cs.agents},
            {"layout", cs.layout()},
            {"transport", cs.transport},
            {"repeat", cs.repeat},
            {"failed_agents", failed},
            {"crashed_agents", crashed},
            {"agents_without_result", missing},
            {"data_path", path},
            {"agents_with_datasharing_segments", ds_agents},
            {"shm_transport_segments_mapped_max", shm_segments_max},
            {"udp_datagrams_per_sample", udp_per_sample},
            {"expected", expected},
            {"received", received},
            {"lost", lost},
            {"lost_pct", expected == 0 ? 0.0 : 100.0 * static_cast<double>(lost) / static_cast<double>(expected)},
            {"duplicates", duplicates},
            {"latency_us",
             {{"min", percentile(lat, 0.0)},
              {"p50", percentile(lat, 50.0)},
              {"p99", percentile(lat, 99.0)},
              {"p99_9", percentile(lat, 99.9)},
              {"max", lat.empty() ? std::nan("") : static_cast<double>(lat.back()) * 1e-3}}},
            {"cpu_window_pct_mean", mean(cpu_pct)},
            // CPU of all agents in the window per sample handled (each sent or received once):
            // comparable even when the two cores are saturated and the percentages cap.
            {"cpu_us_per_sample",
             received + sent_total == 0 ? std::nan("")
                                        : 1e6 * cpu_window_sum / static_cast<double>(received + sent_total)},
            {"cpu_window_pct_max", maxv(cpu_pct)},
            {"cpu_total_s_mean", mean(cpu_total)},
            {"discovery_ms_mean", mean(disc_ms)},
            {"discovery_ms_max", maxv(disc_ms)},
            {"all_matched_since_spawn_ms", last_matched > 0 ? static_cast<double>(last_matched - spawn) * 1e-6 : -1.0},
            {"agents_not_matched_before_window", not_matched_in_time},
            {"late_wakeups", late},
            {"max_wake_late_us", max_late_us},
            {"threads_per_agent_max", threads_max}};
  return r;
}

double num(const json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }

std::string fmt(double v, int prec = 1) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

void usage() {
  std::cout << "robosync_dds_topic_layout [--seconds S=5] [--agents 3,8] [--repeats 2] [--rate 1000]\n"
               "  [--warmup 2.0] [--lease 0.1] [--transports udp,shm[,shmonly]] [--domain D] --out DIR\n"
               "One keyed state topic vs one unkeyed topic per robot on Fast DDS, loopback only.\n";
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string x;
  while (std::getline(ss, x, ',')) {
    if (!x.empty()) out.push_back(x);
  }
  return out;
}

int run_parent(const Options& o, const std::string& command_line) {
  if (o.out.empty()) {
    usage();
    return 2;
  }
  mkdir(o.out.c_str(), 0755);
  const std::string workdir = o.out + "/.agents";
  mkdir(workdir.c_str(), 0755);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return 2;
  self[n] = '\0';

  // Order: repeats outermost, agent counts next; within a block the four cases run forward on
  // even repeats and backward on odd ones, so drift does not favour one layout.
  std::vector<Case> block;
  // Layouts side by side: keyed-udp, per-robot-udp, keyed-shm, per-robot-shm, ...
  for (const std::string& t : o.transports) {
    for (bool per_robot : {false, true}) block.push_back({0, per_robot, t, 0});
  }
  std::vector<Case> plan;
  for (int r = 0; r < o.repeats; ++r) {
    for (int na : o.agents) {
      std::vector<Case> b = block;
      if (r % 2 == 1) std::reverse(b.begin(), b.end());
      for (Case c : b) {
        c.agents = na;
        c.repeat = r;
        plan.push_back(c);
      }
    }
  }

  const long long tx_before = non_loopback_tx_packets();
  const std::int64_t t0 = now_ns();
  json cases = json::array();
  for (std::size_t i = 0; i < plan.size() && g_stop == 0; ++i) {
    const Case& cs = plan[i];
    std::cerr << "[" << i + 1 << "/" << plan.size() << "] N=" << cs.agents << " " << cs.layout() << " "
              << cs.transport << " repeat " << cs.repeat << "\n";
    cases.push_back(run_case(o, cs, static_cast<int>(i), self, workdir));
  }
  const double wall = static_cast<double>(now_ns() - t0) * 1e-9;
  const long long tx_after = non_loopback_tx_packets();
  rmdir(workdir.c_str());
  int crashed = 0;
  for (const json& c : cases) crashed += c["crashed_agents"].get<int>();
  if (crashed > 0) {
    // A crashed agent leaves its shared-memory segments behind; Fast DDS's own tool removes only
    // segments whose owner is dead, so other users of Fast DDS on the machine are safe.
    std::cerr << crashed << " agent(s) crashed: running `fastdds shm clean`\n";
    if (std::system("timeout 30 fastdds shm clean >/dev/null 2>&1") != 0) std::cerr << "fastdds shm clean failed\n";
    std::cerr << "removed " << remove_stale_ports(o.domain) << " stale port segment(s) of domain " << o.domain << "\n";
  }

  // Ratios per-robot / keyed, within one repeat, same N and transport.
  json ratios = json::array();
  std::map<std::string, std::vector<json>> by_group;  // "N/transport" -> ratio rows
  for (const json& a : cases) {
    if (a["layout"] != "keyed") continue;
    for (const json& b : cases) {
      if (b["layout"] != "per-robot" || b["agents"] != a["agents"] || b["transport"] != a["transport"] ||
          b["repeat"] != a["repeat"]) {
        continue;
      }
      auto ratio = [](double x, double y) { return y > 0.0 ? x / y : std::nan(""); };
      json row = {{"agents", a["agents"]},
                  {"transport", a["transport"]},
                  {"repeat", a["repeat"]},
                  {"p50", ratio(num(b["latency_us"]["p50"]), num(a["latency_us"]["p50"]))},
                  {"p99", ratio(num(b["latency_us"]["p99"]), num(a["latency_us"]["p99"]))},
                  {"p99_9", ratio(num(b["latency_us"]["p99_9"]), num(a["latency_us"]["p99_9"]))},
                  {"cpu_per_sample", ratio(num(b["cpu_us_per_sample"]), num(a["cpu_us_per_sample"]))},
                  {"discovery", ratio(num(b["discovery_ms_max"]), num(a["discovery_ms_max"]))}};
      ratios.push_back(row);
      by_group[std::to_string(a["agents"].get<int>()) + "/" + a["transport"].get<std::string>()].push_back(row);
    }
  }
  json ratio_median = json::object();
  for (auto& [key, rows] : by_group) {
    json m;
    for (const char* f : {"p50", "p99", "p99_9", "cpu_per_sample", "discovery"}) {
      std::vector<double> v;
      for (const json& r : rows) {
        if (std::isfinite(num(r[f]))) v.push_back(num(r[f]));
      }
      std::sort(v.begin(), v.end());
      m[f] = v.empty() ? std::nan("")
                       : (v.size() % 2 == 1 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
    }
    m["repeats"] = rows.size();
    ratio_median[key] = m;
  }

  const json summary = {{"tool", "robosync_dds_topic_layout"},
                        {"command", command_line},
                        {"seconds", o.seconds},
                        {"rate_hz", o.rate},
                        {"warmup_s", o.warmup},
                        {"lease_s", o.lease},
                        {"domain", o.domain},
                        {"payload_doubles", 3 * kJoints},
                        {"wall_s", wall},
                        {"non_loopback_tx_packets_during_run", tx_after - tx_before},
                        {"cases", cases},
                        {"ratios_per_robot_over_keyed", ratios},
                        {"ratio_medians", ratio_median}};
  {
    std::ofstream f(o.out + "/summary.json");
    f << summary.dump(2) << "\n";
  }
  {
    std::ofstream f(o.out + "/cases.csv");
    f << "case,agents,layout,transport,repeat,data_path,udp_datagrams_per_sample,lat_min_us,lat_p50_us,lat_p99_us,"
         "lat_p99_9_us,lat_max_us,expected,received,lost,lost_pct,cpu_window_pct_mean,cpu_window_pct_max,cpu_us_per_sample,"
         "cpu_total_s_mean,discovery_ms_mean,discovery_ms_max,all_matched_since_spawn_ms,late_wakeups,"
         "threads_per_agent,failed_agents,crashed_agents\n";
    for (const json& c : cases) {
      const json& l = c["latency_us"];
      f << c["case"] << "," << c["agents"] << "," << c["layout"].get<std::string>() << ","
        << c["transport"].get<std::string>() << "," << c["repeat"] << "," << c["data_path"].get<std::string>() << ","
        << fmt(num(c["udp_datagrams_per_sample"]), 3) << "," << fmt(num(l["min"])) << "," << fmt(num(l["p50"])) << ","
        << fmt(num(l["p99"])) << "," << fmt(num(l["p99_9"])) << "," << fmt(num(l["max"])) << "," << c["expected"]
        << "," << c["received"] << "," << c["lost"] << "," << fmt(num(c["lost_pct"]), 3) << ","
        << fmt(num(c["cpu_window_pct_mean"])) << "," << fmt(num(c["cpu_window_pct_max"])) << ","
        << fmt(num(c["cpu_us_per_sample"]), 2) << ","
        << fmt(num(c["cpu_total_s_mean"]), 3) << "," << fmt(num(c["discovery_ms_mean"])) << ","
        << fmt(num(c["discovery_ms_max"])) << "," << fmt(num(c["all_matched_since_spawn_ms"])) << ","
        << c["late_wakeups"] << "," << c["threads_per_agent_max"] << "," << c["failed_agents"] << ","
        << c["crashed_agents"] << "\n";
    }
  }

  std::printf("\n%-2s %-9s %-7s %-3s %-13s %5s %6s %6s %7s %7s %8s %7s %6s %6s %7s %7s %5s\n", "N", "layout", "xprt",
              "rep", "data path", "udp/", "min", "p50", "p99", "p99.9", "max", "lost%", "cpu%", "cpu", "disc", "disc", "late");
  std::printf("%-2s %-9s %-7s %-3s %-13s %5s %6s %6s %7s %7s %8s %7s %6s %6s %7s %7s %5s\n", "", "", "", "", "", "smpl",
              "us", "us", "us", "us", "us", "", "mean", "us/smp", "ms avg", "ms max", "wake");
  for (const json& c : cases) {
    const json& l = c["latency_us"];
    std::printf("%-2d %-9s %-7s %-3d %-13s %5s %6s %6s %7s %7s %8s %7s %6s %6s %7s %7s %5llu%s\n", c["agents"].get<int>(),
                c["layout"].get<std::string>().c_str(), c["transport"].get<std::string>().c_str(),
                c["repeat"].get<int>(), c["data_path"].get<std::string>().c_str(),
                fmt(num(c["udp_datagrams_per_sample"]), 2).c_str(), fmt(num(l["min"])).c_str(),
                fmt(num(l["p50"])).c_str(), fmt(num(l["p99"])).c_str(), fmt(num(l["p99_9"])).c_str(),
                fmt(num(l["max"]), 0).c_str(), fmt(num(c["lost_pct"]), 3).c_str(),
                fmt(num(c["cpu_window_pct_mean"])).c_str(), fmt(num(c["cpu_us_per_sample"])).c_str(),
                fmt(num(c["discovery_ms_mean"]), 0).c_str(),
                fmt(num(c["discovery_ms_max"]), 0).c_str(), static_cast<unsigned long long>(c["late_wakeups"].get<std::uint64_t>()),
                c["crashed_agents"].get<int>() > 0 ? "  CRASH" : (c["failed_agents"].get<int>() > 0 ? "  FAILED" : ""));
  }
  std::printf("\nratio per-robot / keyed (median over repeats, each pair from the same repeat)\n");
  std::printf("%-10s %6s %6s %6s %6s %6s\n", "N/xprt", "p50", "p99", "p99.9", "cpu/s", "disc");
  for (auto& [key, m] : ratio_median.items()) {
    std::printf("%-10s %6s %6s %6s %6s %6s\n", key.c_str(), fmt(num(m["p50"]), 2).c_str(), fmt(num(m["p99"]), 2).c_str(),
                fmt(num(m["p99_9"]), 2).c_str(), fmt(num(m["cpu_per_sample"]), 2).c_str(), fmt(num(m["discovery"]), 2).c_str());
  }
  std::printf("\nwall %.1f s; packets sent on non-loopback interfaces during the run (whole host): %lld\n", wall,
              tx_after - tx_before);
  std::printf("wrote %s/summary.json and %s/cases.csv\n", o.out.c_str(), o.out.c_str());
  int failed = 0;
  for (const json& c : cases) failed += c["failed_agents"].get<int>();
  if (g_stop != 0) return 130;
  return failed > 0 ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::map<std::string, std::string> a;
    std::string command_line = "robosync_dds_topic_layout";
    for (int i = 1; i < argc; ++i) {
      std::string k = argv[i];
      if (k == "-h" || k == "--help") {
        usage();
        return 0;
      }
      if (k.rfind("--", 0) != 0 || i + 1 >= argc) {
        std::cerr << "bad argument " << k << "\n";
        usage();
        return 2;
      }
      a[k.substr(2)] = argv[++i];
      if (k != "--result" && k != "--t-start") command_line += " " + k + " " + argv[i];
    }
    auto get = [&](const char* k, const std::string& d) { return a.count(k) != 0 ? a[k] : d; };
    if (get("role", "parent") == "agent") {
      AgentConfig c;
      c.index = std::stoi(get("index", "0"));
      c.agents = std::stoi(get("agents", "3"));
      c.per_robot = get("layout", "keyed") == "per-robot";
      c.transport = get("transport", "udp");
      c.domain = std::stoi(get("domain", "0"));
      c.tag = get("tag", "lay");
      c.t_start = std::stoll(get("t-start", "0"));
      c.seconds = std::stod(get("seconds", "5"));
      c.rate = std::stoi(get("rate", "1000"));
      c.lease_s = std::stod(get("lease", "0.1"));
      c.result = get("result", "");
      return run_agent(c);
    }
    Options o;
    o.seconds = std::stod(get("seconds", "5"));
    o.agents.clear();
    for (const auto& s : split(get("agents", "3,8"))) o.agents.push_back(std::stoi(s));
    o.repeats = std::stoi(get("repeats", "2"));
    o.rate = std::stoi(get("rate", "1000"));
    o.warmup = std::stod(get("warmup", "2.0"));
    o.lease = std::stod(get("lease", "0.1"));
    // Private domain: from the pid unless given, so parallel runs rarely share one (partitions
    // and topic names are unique per case anyway).
    o.domain = std::stoi(get("domain", std::to_string(170 + getpid() % 60)));
    o.out = get("out", "");
    o.transports = split(get("transports", "udp,shm"));
    for (const auto& t : o.transports) {
      if (t != "udp" && t != "shm" && t != "shmonly") throw std::invalid_argument("--transports: udp, shm, shmonly");
    }
    for (int n : o.agents) {
      if (n < 2 || n > 32) throw std::invalid_argument("--agents: each count in [2, 32]");
    }
    if (o.seconds <= 0.0 || o.seconds > 60.0 || o.rate <= 0 || o.rate > 10000 || o.repeats < 1 || o.domain < 0 ||
        o.domain > 232) {
      throw std::invalid_argument("option out of range");
    }
    return run_parent(o, command_line);
  } catch (const std::exception& e) {
    kill_children();
    std::cerr << "robosync_dds_topic_layout: " << e.what() << "\n";
    return 2;
  }
}
