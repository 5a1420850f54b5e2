// Fast DDS 2.9 backend of Transport, AgentChannel and CoordinatorChannel.
//
// QoS per topic (docs/dds.md explains each choice):
//   state    keyed by robot; best effort, keep last 1 per robot, volatile: a state is overwritten
//            every period, so a late or repeated one is worth nothing. Liveliness
//            MANUAL_BY_TOPIC with the swarm's lease: every write asserts it, so a peer that stops
//            writing (killed, hung) is reported not alive after one lease. Optional deadline.
//   desired  best effort, keep last 1, volatile: the stream; the definition travels in the command.
//   command  reliable, transient local, keep last 1: a late joiner gets the current command.
//   status   keyed by robot; best effort, keep last 1 per robot.
//   clock probe / answer   best effort, keep last 1 (per robot: the answers are keyed); answered
//            in the listener, on the thread that received the probe (clock_exchange.hpp).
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

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <stdexcept>
#include <type_traits>

#include "robosync.h"
#include "robosyncPubSubTypes.h"
#include "fastdds_qos.hpp"
#include "participant.hpp"
#include "robosync/transport/fastdds.hpp"
#include "robosync/transport/peer_slots.hpp"
#include "robosync/transport/topics.hpp"

namespace robosync::transport {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
namespace wire = robosync::wire;

using namespace fastdds_detail;  // NOLINT: this backend's own helpers

namespace {

const auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;

using namespace topics;  // NOLINT: the topic names

template <class Seq>
void to_eigen(const Seq& in, Vector& out) {
  if (out.size() != static_cast<Eigen::Index>(in.size())) out.resize(static_cast<Eigen::Index>(in.size()));
  for (std::size_t i = 0; i < in.size(); ++i) out[static_cast<Eigen::Index>(i)] = in[i];
}

template <class Seq>
void to_wire(const Vector& in, Seq& out) {
  out.resize(static_cast<std::size_t>(in.size()));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = in[static_cast<Eigen::Index>(i)];
}


template <class Qos>
Qos command_qos(Qos q, const DdsConfig& c) {
  q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = 1;
  q.liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = duration(c.lease_s);
  if constexpr (std::is_same_v<Qos, dds::DataWriterQos>) q.liveliness().announcement_period = duration(c.lease_s / 3.0);
  if (c.transports == DdsTransports::Udp) q.data_sharing().off();
  return q;
}


void from_wire(const wire::DesiredSample& w, DesiredMessage& m) {
  m.sequence = w.seq();
  m.source_time = w.source_time_ns();
  to_eigen(w.q(), m.q);
  to_eigen(w.qd(), m.qd);
  to_eigen(w.qdd(), m.qdd);
}

void from_wire(const wire::AgentStatus& w, AgentStatus& s) {
  s.robot_id = w.robot_id().to_string();
  s.incarnation = w.incarnation();
  s.time = w.time_ns();
  s.phase = static_cast<AgentPhase>(w.phase());
  s.run_id = w.run_id();
  s.run_start_time = w.run_start_time_ns();
  s.run_duration_s = w.run_duration_s();
  s.peers_heard = w.peers_heard();
  s.peers_used = w.peers_used();
  s.steps = w.steps();
  s.overruns = w.overruns();
  s.sync_error = w.sync_error();
  s.tracking_error = w.tracking_error();
  s.coordinator_alive = w.coordinator_alive();
}

/// Keeps the newest sample of an unkeyed topic.
template <class Wire, class Plain>
class LatestListener : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == kOk) {
      if (!info.valid_data) continue;
      convert(sample_, plain_);
      latest_.set(plain_);
    }
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& s) override {
    latest_.set_matched(s.current_count);
  }
  bool latest(Plain& out) { return latest_.get(out); }
  [[nodiscard]] int matched() const { return latest_.matched(); }

 protected:
  virtual void convert(const Wire& w, Plain& p) = 0;

 private:
  Wire sample_;
  Plain plain_;
  Latest<Plain> latest_;
};

class DesiredListener final : public LatestListener<wire::DesiredSample, DesiredMessage> {
  void convert(const wire::DesiredSample& w, DesiredMessage& p) override { from_wire(w, p); }
};

class CommandListener final : public LatestListener<wire::RunCommand, RunCommand> {
  void convert(const wire::RunCommand& w, RunCommand& p) override {
    p.run_id = w.run_id();
    p.kind = static_cast<CommandKind>(w.kind());
    p.start_time = w.start_time_ns();
    p.duration_s = w.duration_s();
    p.trajectory_yaml = w.trajectory_yaml().to_string();
  }
};

/// The agent's state reader(s): converts samples and hands them to the shared slot bookkeeping.
/// With per-robot partitions there is one reader per peer, each behind a Bound listener that
/// knows the only robot its partition's writers may speak for.
class StateListener final : public dds::DataReaderListener {
 public:
  /// The slots watch silence and deadlines themselves: the readers ask Fast DDS for neither
  /// (fastdds_qos.hpp).
  StateListener(std::string own_id, const std::vector<std::string>& peers, double lease_s, double deadline_s)
      : slots(std::move(own_id), peers, lease_s, {true, deadline_s}) {}

  void on_data_available(dds::DataReader* reader) override { take(reader, nullptr); }

  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus& st) override {
    // The handle names the writer; every agent has one state writer, remembered with its slot.
    if (st.not_alive_count_change > 0) slots.down(st.last_publication_handle);
  }

  /// The listener of the reader in robot `robot`'s partition. It also remembers that robot's
  /// instance there: another instance in the partition (a writer there speaking for another
  /// robot) going away is no news about that robot.
  class Bound final : public dds::DataReaderListener {
   public:
    Bound(StateListener& all, std::string robot) : all_(all), robot_(std::move(robot)) {}
    void on_data_available(dds::DataReader* reader) override { all_.take(reader, this); }
    void on_liveliness_changed(dds::DataReader* r, const dds::LivelinessChangedStatus& st) override { all_.on_liveliness_changed(r, st); }

   private:
    friend class StateListener;
    [[nodiscard]] bool owns(const dds::InstanceHandle_t& h) const { return instance_known_ && instance_ == h; }
    StateListener& all_;
    std::string robot_;
    dds::InstanceHandle_t instance_;  // guarded by all_.take_mutex_
    bool instance_known_ = false;
  };

  PeerSlots<dds::InstanceHandle_t> slots;
  /// Samples naming another robot than the one whose partition (and permissions) they came by.
  std::atomic<std::uint64_t> impersonating{0};

 private:
  /// `bound`: the listener of a per-robot partition's reader, or null.
  void take(dds::DataReader* reader, Bound* bound) {
    std::lock_guard lock(take_mutex_);  // one sample buffer, several readers' threads
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == kOk) {
      if (!info.valid_data) {
        // No writer alive for this instance any more (liveliness lost, writer gone).
        if (info.instance_state != dds::ALIVE_INSTANCE_STATE && (bound == nullptr || bound->owns(info.instance_handle))) {
          slots.down(info.instance_handle);
        }
        continue;
      }
      if (bound != nullptr) {
        if (bound->robot_ != sample_.robot_id()) {
          impersonating.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        bound->instance_ = info.instance_handle;
        bound->instance_known_ = true;
      }
      // Straight from the wire sample into the peer's slot: one copy per sample.
      slots.file(sample_.robot_id().c_str(), sample_.incarnation(), sample_.seq(), sample_.source_time_ns(),
                 info.instance_handle, info.publication_handle, [&](StateMessage& m) {
                   to_eigen(sample_.q(), m.q);
                   to_eigen(sample_.qd(), m.qd);
                   to_eigen(sample_.qdd(), m.qdd);
                   to_eigen(sample_.x(), m.x);
                   to_eigen(sample_.xd(), m.xd);
                   to_eigen(sample_.xdd(), m.xdd);
                 });
    }
  }

  std::mutex take_mutex_;
  wire::JointState sample_;
};

/// Answers the coordinator's clock probes on the thread that received them: the agent's time
/// between t2 and t3 is then a listener's, not a control period's.
class ClockProbeListener final : public dds::DataReaderListener {
 public:
  void answer_with(const Clock& clock, std::uint64_t incarnation) {
    incarnation_.store(incarnation, std::memory_order_relaxed);
    clock_.store(&clock, std::memory_order_release);
  }
  void set_writer(dds::DataWriter* w, const std::string& robot_id) {
    writer_ = w;
    answer_.robot_id(robot_id.c_str());
  }
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&probe_, &info) == kOk) {
      const Clock* clock = clock_.load(std::memory_order_acquire);
      if (!info.valid_data || clock == nullptr || writer_ == nullptr) continue;
      answer_.t2_ns(clock->now());
      answer_.incarnation(incarnation_.load(std::memory_order_relaxed));
      answer_.seq(probe_.seq());
      answer_.t1_ns(probe_.t1_ns());
      answer_.t3_ns(clock->now());
      writer_->write(&answer_);
    }
  }

 private:
  std::atomic<const Clock*> clock_{nullptr};
  std::atomic<std::uint64_t> incarnation_{0};
  dds::DataWriter* writer_ = nullptr;
  wire::ClockProbe probe_;
  wire::ClockAnswer answer_;
};

class FastDdsAgent final : public AgentEndpoint {
 public:
  FastDdsAgent(const DdsConfig& c, std::string id, std::vector<std::string> peers)
      : id_(std::move(id)), peers_(std::move(peers)), state_listener_(id_, peers_, c.lease_s, c.state_deadline_s), dds_(c, "robosync-agent-" + id_) {
    dds::Topic* state = dds_.topic<wire::JointStatePubSubType>(kState);
    dds::Topic* desired = dds_.topic<wire::DesiredSamplePubSubType>(kDesired);
    dds::Topic* command = dds_.topic<wire::RunCommandPubSubType>(kCommand);
    dds::Topic* status = dds_.topic<wire::AgentStatusPubSubType>(kStatus);
    dds::Topic* probe = dds_.topic<wire::ClockProbePubSubType>(kClockProbe);
    dds::Topic* answer = dds_.topic<wire::ClockAnswerPubSubType>(kClockAnswer);
    // Per-robot partitions: this robot's state, status and clock answers in its own; its state
    // reader(s) in its peers' only, so no other robot's samples are sent to it.
    dds::Publisher* own = c.robot_partitions ? dds_.publisher({robot_partition(c.partition, id_)}) : nullptr;
    state_writer_ = dds_.writer(state, stream_qos(dds_.default_writer_qos(), c), own);
    status_writer_ = dds_.writer(status, stream_qos(dds_.default_writer_qos(), c), own);
    probe_listener_.set_writer(dds_.writer(answer, stream_qos(dds_.default_writer_qos(), c), own), id_);
    dds_.reader(probe, stream_qos(dds_.default_reader_qos(), c), &probe_listener_);
    for (const auto& r : robot_stream_readers(c, peers_)) {
      dds::DataReaderListener* listener = &state_listener_;
      if (!r.robot.empty()) listener = bound_listeners_.emplace_back(std::make_unique<StateListener::Bound>(state_listener_, r.robot)).get();
      state_reader_ = dds_.reader(state, stream_qos(dds_.default_reader_qos(), c), listener,
                                  r.partitions.empty() ? nullptr : dds_.subscriber(r.partitions));
    }
    desired_reader_ = dds_.reader(desired, stream_qos(dds_.default_reader_qos(), c), &desired_listener_);
    command_reader_ = dds_.reader(command, command_qos(dds_.default_reader_qos(), c), &command_listener_);
    (void)state_reader_;
    (void)desired_reader_;
    (void)command_reader_;
  }

  [[nodiscard]] const std::string& robot_id() const noexcept override { return id_; }
  [[nodiscard]] std::span<const std::string> peer_ids() const noexcept override { return peers_; }

  void publish_state(const StateMessage& s) noexcept override {
    out_.robot_id(s.robot_id.c_str());
    out_.incarnation(s.incarnation);
    out_.seq(s.sequence);
    out_.source_time_ns(s.source_time);
    to_wire(s.q, out_.q());
    to_wire(s.qd, out_.qd());
    to_wire(s.qdd, out_.qdd());
    to_wire(s.x, out_.x());
    to_wire(s.xd, out_.xd());
    to_wire(s.xdd, out_.xdd());
    state_writer_->write(&out_);
  }

  bool latest_peer_state(std::size_t slot, StateMessage& out) noexcept override {
    return state_listener_.slots.latest(slot, out);
  }
  bool poll_peer_event(PeerEvent& out) noexcept override { return state_listener_.slots.pop_event(out); }
  bool latest_desired(DesiredMessage& out) noexcept override { return desired_listener_.latest(out); }
  [[nodiscard]] PeerLinkStats peer_stats(std::size_t slot) const noexcept override {
    return state_listener_.slots.stats(slot);
  }
  bool wait_peer_sample(std::uint64_t& seen, TimeNs timeout_ns) noexcept override {
    return state_listener_.slots.wait(seen, timeout_ns);
  }

  bool latest_command(RunCommand& out) override { return command_listener_.latest(out); }
  void publish_status(const AgentStatus& s) override {
    wire::AgentStatus w;
    w.robot_id(s.robot_id.c_str());
    w.incarnation(s.incarnation);
    w.time_ns(s.time);
    w.phase(static_cast<std::uint8_t>(s.phase));
    w.run_id(s.run_id);
    w.run_start_time_ns(s.run_start_time);
    w.run_duration_s(s.run_duration_s);
    w.peers_heard(state_listener_.slots.heard());
    w.peers_used(s.peers_used);
    w.steps(s.steps);
    w.overruns(s.overruns);
    w.sync_error(s.sync_error);
    w.tracking_error(s.tracking_error);
    w.coordinator_alive(s.coordinator_alive);
    status_writer_->write(&w);
  }
  [[nodiscard]] bool coordinator_alive() const override { return command_listener_.matched() > 0; }
  void answer_clock_probes(const Clock& clock, std::uint64_t incarnation) override {
    probe_listener_.answer_with(clock, incarnation);
  }
  [[nodiscard]] std::uint64_t dropped_unknown_robot() const noexcept override { return state_listener_.slots.unknown(); }
  [[nodiscard]] std::uint64_t dropped_impersonating() const noexcept override {
    return state_listener_.impersonating.load(std::memory_order_relaxed);
  }

 private:
  std::string id_;
  std::vector<std::string> peers_;
  // The listeners outlive the participant (members die in reverse order): Fast DDS may still
  // call them while it deletes the readers.
  mutable StateListener state_listener_;
  std::vector<std::unique_ptr<StateListener::Bound>> bound_listeners_;
  DesiredListener desired_listener_;
  mutable CommandListener command_listener_;
  ClockProbeListener probe_listener_;
  Participant dds_;
  dds::DataWriter* state_writer_ = nullptr;
  dds::DataWriter* status_writer_ = nullptr;
  dds::DataReader* state_reader_ = nullptr;
  dds::DataReader* desired_reader_ = nullptr;
  dds::DataReader* command_reader_ = nullptr;
  wire::JointState out_;
};

/// A status reader's listener; `robot` names the partition it reads (empty: all of them).
class StatusListener final : public dds::DataReaderListener {
 public:
  StatusListener(CoordinatorInbox& inbox, std::string robot) : inbox_(inbox), robot_(std::move(robot)) {}
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == kOk) {
      if (!info.valid_data || !inbox_.admits(robot_, sample_.robot_id().c_str())) continue;
      AgentStatus s;
      from_wire(sample_, s);
      inbox_.statuses.set(s);
    }
  }

 private:
  CoordinatorInbox& inbox_;
  std::string robot_;
  wire::AgentStatus sample_;  // one per reader: readers' listeners run on several threads
};

/// A clock-answer reader's listener: each answer filed, stamped t4, on the thread that received it.
class ClockAnswerListener final : public dds::DataReaderListener {
 public:
  ClockAnswerListener(CoordinatorInbox& inbox, std::string robot) : inbox_(inbox), robot_(std::move(robot)) {}
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == kOk) {
      if (info.valid_data && inbox_.admits(robot_, sample_.robot_id().c_str())) {
        inbox_.answers.file(sample_.robot_id().c_str(), sample_.incarnation(), sample_.seq(), sample_.t1_ns(),
                            sample_.t2_ns(), sample_.t3_ns());
      }
    }
  }

 private:
  CoordinatorInbox& inbox_;
  std::string robot_;
  wire::ClockAnswer sample_;
};

class FastDdsCoordinator final : public CoordinatorChannel {
 public:
  explicit FastDdsCoordinator(const DdsConfig& c) : dds_(c, "robosync-coordinator") {
    dds::Topic* desired = dds_.topic<wire::DesiredSamplePubSubType>(kDesired);
    dds::Topic* command = dds_.topic<wire::RunCommandPubSubType>(kCommand);
    dds::Topic* status = dds_.topic<wire::AgentStatusPubSubType>(kStatus);
    dds::Topic* probe = dds_.topic<wire::ClockProbePubSubType>(kClockProbe);
    dds::Topic* answer = dds_.topic<wire::ClockAnswerPubSubType>(kClockAnswer);
    desired_writer_ = dds_.writer(desired, stream_qos(dds_.default_writer_qos(), c));
    command_writer_ = dds_.writer(command, command_qos(dds_.default_writer_qos(), c));
    probe_writer_ = dds_.writer(probe, stream_qos(dds_.default_writer_qos(), c));
    // Per-robot partitions: the status and clock-answer readers in the robots' partitions; with
    // DDS Security one of each per robot, so a sample is known to come from the robot it names.
    if (c.robot_partitions && c.robots.empty()) throw std::invalid_argument("per-robot partitions need the swarm's robot ids");
    auto read_from = [&](const std::string& robot, dds::Subscriber* sub) {
      dds_.reader(status, stream_qos(dds_.default_reader_qos(), c),
                  status_listeners_.emplace_back(std::make_unique<StatusListener>(inbox_, robot)).get(), sub);
      dds_.reader(answer, stream_qos(dds_.default_reader_qos(), c),
                  answer_listeners_.emplace_back(std::make_unique<ClockAnswerListener>(inbox_, robot)).get(), sub);
    };
    for (const auto& r : robot_stream_readers(c, c.robots)) {
      read_from(r.robot, r.partitions.empty() ? nullptr : dds_.subscriber(r.partitions));
    }
  }

  void publish_desired(const DesiredMessage& d) noexcept override {
    desired_.seq(d.sequence);
    desired_.source_time_ns(d.source_time);
    to_wire(d.q, desired_.q());
    to_wire(d.qd, desired_.qd());
    to_wire(d.qdd, desired_.qdd());
    desired_writer_->write(&desired_);
  }
  void publish_command(const RunCommand& c) override {
    wire::RunCommand w;
    w.run_id(c.run_id);
    w.kind(static_cast<std::uint8_t>(c.kind));
    w.start_time_ns(c.start_time);
    w.duration_s(c.duration_s);
    if (c.trajectory_yaml.size() > 8192) throw std::invalid_argument("trajectory definition over 8192 bytes");
    w.trajectory_yaml(c.trajectory_yaml.c_str());
    command_writer_->write(&w);
  }
  std::vector<AgentStatus> statuses() override { return inbox_.statuses.all(); }

  void use_clock(const Clock& clock) override { inbox_.answers.use_clock(clock); }
  TimeNs send_clock_probe(std::uint64_t seq) override {
    const Clock* clock = inbox_.answers.clock();
    if (clock == nullptr) throw std::logic_error("send_clock_probe before use_clock");
    wire::ClockProbe w;
    w.seq(seq);
    const TimeNs t1 = clock->now();
    w.t1_ns(t1);
    probe_writer_->write(&w);
    return t1;
  }
  void take_clock_exchanges(std::vector<ClockExchange>& out) override { inbox_.answers.take(out); }
  [[nodiscard]] std::uint64_t dropped_impersonating() const noexcept override {
    return inbox_.impersonating.load(std::memory_order_relaxed);
  }

 private:
  // The listeners outlive the participant, see FastDdsAgent.
  CoordinatorInbox inbox_;
  std::vector<std::unique_ptr<StatusListener>> status_listeners_;
  std::vector<std::unique_ptr<ClockAnswerListener>> answer_listeners_;
  Participant dds_;
  dds::DataWriter* desired_writer_ = nullptr;
  dds::DataWriter* command_writer_ = nullptr;
  dds::DataWriter* probe_writer_ = nullptr;
  wire::DesiredSample desired_;
};

}  // namespace

std::unique_ptr<AgentEndpoint> make_fastdds_agent(const DdsConfig& config, const std::string& robot_id,
                                                  std::vector<std::string> peers) {
  return std::make_unique<FastDdsAgent>(config, robot_id, std::move(peers));
}

std::unique_ptr<CoordinatorChannel> make_fastdds_coordinator(const DdsConfig& config) {
  return std::make_unique<FastDdsCoordinator>(config);
}

}  // namespace robosync::transport
