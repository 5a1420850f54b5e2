// The record layer alone: what a Recorder keeps, handed back by the replaying clock and transport,
// makes a fresh Agent decide exactly what the recorded one did; bad records are refused or end
// where they stop being readable.

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

#include "support/recording_swarm.hpp"
#include "robosync/record/record_reader.hpp"
#include "robosync/record/replay_transport.hpp"

namespace robosync::record {
namespace {

using test::RecordingSwarm;

bool same_bits(const Vector& a, const Vector& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

struct Recorded {
  std::string bytes;
  std::vector<std::size_t> frame_at;  // offset of step k's frame
  std::size_t end_at = 0;             // of the end frame
  std::vector<Vector> u, reference;
  agent::AgentCounters counters;
  RecordHeader header;
};

constexpr long kSteps = 1000;

Recorded record_run() {
  RecordingSwarm s;
  Recorded r;
  r.bytes = std::string(kMagic);
  const auto h = s.recorder->header_frame();
  r.bytes.append(h.data(), h.size());
  RecordStart st;
  st.last_step = kSteps - 1;
  const auto sf = Recorder::start_frame(st);
  r.bytes.append(sf.data(), sf.size());
  for (long k = 0; k < kSteps; ++k) {
    const auto frame = s.period(k);
    EXPECT_FALSE(frame.empty()) << "step " << k;
    r.frame_at.push_back(r.bytes.size());
    r.bytes.append(frame);
    r.u.push_back(s.u[0]);
    r.reference.push_back(s.agents[0]->last_step().reference_q);
  }
  const auto ef = Recorder::end_frame({static_cast<std::uint64_t>(kSteps), 0});
  r.end_at = r.bytes.size();
  r.bytes.append(ef.data(), ef.size());
  // What a record's writer does before it writes (the step leaves the checksums to it).
  Recorder::seal_frames(r.bytes.data(), r.bytes.size(), 0);
  r.counters = s.agents[0]->counters();
  r.header.peer_ids = s.peers[0];
  return r;
}

const Recorded& recorded() {
  static const Recorded r = record_run();
  return r;
}

TEST(Record, AReplayedAgentDecidesBitForBitWhatTheRecordedOneDid) {
  const Recorded& r = recorded();
  // The inputs were messy: samples lost and refused, a peer that left and rejoined.
  EXPECT_GT(r.counters.peers_lost, 0U);
  EXPECT_GT(r.counters.peers_joined, 2U);
  EXPECT_GT(r.counters.stale_peer_steps, 0U);

  std::istringstream in(r.bytes);
  RecordReader reader(in, "mem.rec");
  ASSERT_TRUE(reader.started());
  ReplayClock clock;
  ReplayTransport net("a", r.header.peer_ids, reader.header().peer_ids);
  RecordingSwarm fresh;  // only for its trajectory and plant models
  agent::Agent replayed(clock, net, test::controller(), std::vector<Vector>(2, Vector::Ones(2)), agent::AgentOptions{},
                        fresh.traj.clone(), 0);
  StepFrame f;
  Vector u = Vector::Zero(2);
  std::size_t k = 0;
  while (reader.next(f)) {
    clock.set_frame(f);
    net.set_frame(f);
    replayed.step(agent::Measurement{&f.q, &f.qd, &f.qdd, f.status}, u);
    ASSERT_TRUE(same_bits(u, r.u[k])) << "step " << k << ": u " << u.transpose() << " recorded " << r.u[k].transpose();
    ASSERT_TRUE(same_bits(replayed.last_step().reference_q, r.reference[k])) << "step " << k;
    ++k;
  }
  EXPECT_EQ(k, static_cast<std::size_t>(kSteps));
  EXPECT_EQ(reader.ending(), RecordReader::Ending::End);
  ASSERT_TRUE(reader.end().has_value());
  EXPECT_EQ(reader.end()->steps, static_cast<std::uint64_t>(kSteps));
  const auto& c = replayed.counters();
  EXPECT_EQ(c.samples_accepted, r.counters.samples_accepted);
  EXPECT_EQ(c.peers_lost, r.counters.peers_lost);
  EXPECT_EQ(c.peers_joined, r.counters.peers_joined);
  EXPECT_EQ(c.stale_peer_steps, r.counters.stale_peer_steps);
  EXPECT_EQ(c.dropped_backwards, r.counters.dropped_backwards);
  EXPECT_EQ(clock.extra_readings(), 0U);
}

TEST(Record, TheMeasurementsStatusIsRecordedAndTheReplayTripsWhereTheRunDid) {
  // An external arm (docs/hardware.md): fresh, then held for a while, then its driver gone.
  auto status_at = [](long k) {
    return k < 200 ? agent::MeasurementStatus::Fresh : k < 230 ? agent::MeasurementStatus::Held : agent::MeasurementStatus::Stale;
  };
  RecordingSwarm s;
  std::string bytes(kMagic);
  const auto h = s.recorder->header_frame();
  bytes.append(h.data(), h.size());
  RecordStart st;
  st.last_step = 299;
  const auto sf = Recorder::start_frame(st);
  bytes.append(sf.data(), sf.size());
  std::vector<Vector> u;
  for (long k = 0; k < 300; ++k) {
    const auto frame = s.period(k, status_at(k));
    bytes.append(frame);
    u.push_back(s.u[0]);
  }
  ASSERT_EQ(s.agents[0]->safe_stop().reason, agent::SafeStopReason::MeasurementStale);
  Recorder::seal_frames(bytes.data(), bytes.size(), 0);

  std::istringstream in(bytes);
  RecordReader reader(in, "mem.rec");
  ASSERT_EQ(reader.header().format_version, kFormatVersion);
  ReplayClock clock;
  ReplayTransport net("a", s.peers[0], reader.header().peer_ids);
  agent::Agent replayed(clock, net, test::controller(), std::vector<Vector>(2, Vector::Ones(2)), agent::AgentOptions{},
                        s.traj.clone(), 0);
  StepFrame f;
  Vector v = Vector::Zero(2);
  long k = 0;
  while (reader.next(f)) {
    ASSERT_EQ(f.status, status_at(k)) << "step " << k;
    clock.set_frame(f);
    net.set_frame(f);
    replayed.step(agent::Measurement{&f.q, &f.qd, &f.qdd, f.status}, v);
    ASSERT_TRUE(same_bits(v, u[static_cast<std::size_t>(k)])) << "step " << k;
    ++k;
  }
  EXPECT_EQ(k, 300);
  EXPECT_EQ(replayed.safe_stop().reason, agent::SafeStopReason::MeasurementStale);
  EXPECT_EQ(replayed.safe_stop().step, s.agents[0]->safe_stop().step);
}

TEST(Record, AReplayIntoFewerPeersHandsOnlyTheirSamplesAndEvents) {
  const Recorded& r = recorded();
  std::istringstream in(r.bytes);
  RecordReader reader(in, "mem.rec");
  ReplayTransport net("a", {"c", "z"}, reader.header().peer_ids);
  EXPECT_EQ(net.unrecorded_peers(), std::vector<std::string>{"z"});
  StepFrame f;
  bool saw_c = false, saw_down = false;
  transport::StateMessage m;
  transport::PeerEvent e;
  while (reader.next(f)) {
    net.set_frame(f);
    EXPECT_FALSE(net.latest_peer_state(1, m));  // z: never recorded
    if (net.latest_peer_state(0, m)) {
      EXPECT_EQ(m.robot_id, "c");
      saw_c = true;
    }
    while (net.poll_peer_event(e)) {
      EXPECT_EQ(e.slot, 0U);
      saw_down = saw_down || e.kind == transport::PeerEventKind::Down;
    }
  }
  EXPECT_TRUE(saw_c);
  EXPECT_TRUE(saw_down) << "c's dropout reaches the replay as c's event";
}

std::string read_error(const std::string& bytes) {
  std::istringstream in(bytes);
  try {
    RecordReader reader(in, "bad.rec");
  } catch (const RecordError& e) {
    return e.what();
  }
  return "";
}

TEST(RecordReader, RefusesWhatIsNotARecordAnotherVersionOrADamagedHeader) {
  EXPECT_NE(read_error("robosync,csv\n1,2,3\n").find("bad.rec: not a robosync record"), std::string::npos);
  EXPECT_NE(read_error("").find("not a robosync record"), std::string::npos);

  RecordingSwarm s;
  RecordHeader h;
  h.format_version = 3;
  h.mode = "sim";
  h.robot_id = "a";
  h.dof = h.dim = 2;
  transport::ManualClock clock;
  Recorder v2(clock, *s.eps[0], h);
  const auto frame = v2.header_frame();
  const std::string err = read_error(std::string(kMagic) + std::string(frame.data(), frame.size()));
  EXPECT_NE(err.find("record format version 3; this robosync reads versions 1 to 2"), std::string::npos) << err;

  std::string damaged = recorded().bytes.substr(0, recorded().frame_at[0]);
  damaged[kMagic.size() + 20] = static_cast<char>(damaged[kMagic.size() + 20] ^ 0x10);
  const std::string err2 = read_error(damaged);
  EXPECT_NE(err2.find("no header (a frame with a wrong checksum"), std::string::npos) << err2;
  EXPECT_NE(read_error(std::string(kMagic)).find("no header"), std::string::npos);
}

/// Steps read from `bytes`, and how they ended.
std::pair<std::uint64_t, RecordReader::Ending> read_steps(const std::string& bytes, std::string* text = nullptr) {
  std::istringstream in(bytes);
  RecordReader reader(in, "cut.rec");
  StepFrame f;
  while (reader.next(f)) {
  }
  if (text != nullptr) *text = reader.ending_text();
  return {reader.steps_read(), reader.ending()};
}

TEST(RecordReader, AKilledWritersRecordReadsUpToItsLastCompleteStep) {
  const Recorded& r = recorded();
  // Cut after whole frames, within a frame's prefix, within its payload.
  for (const std::size_t k : {0UL, 1UL, 517UL, 999UL}) {
    const std::size_t at = r.frame_at[k];
    for (const std::size_t extra : {0UL, 3UL, 8UL, 40UL}) {
      const auto [steps, ending] = read_steps(r.bytes.substr(0, at + extra));
      EXPECT_EQ(steps, k) << "cut " << extra << " bytes into step " << k << "'s frame";
      EXPECT_EQ(ending, RecordReader::Ending::Truncated);
    }
  }
  // A record cut before its start frame has no run to replay.
  std::istringstream in(r.bytes.substr(0, r.frame_at[0] - 10));
  RecordReader header_only(in, "cut.rec");
  EXPECT_FALSE(header_only.started());
  EXPECT_THROW((void)header_only.start(), RecordError);
}

TEST(RecordReader, AnUnsealedFrameIsDamage) {
  RecordingSwarm s;
  std::string bytes(kMagic);
  const auto h = s.recorder->header_frame();
  bytes.append(h.data(), h.size());
  const auto sf = Recorder::start_frame({});
  bytes.append(sf.data(), sf.size());
  bytes.append(s.period(0));
  std::string text;
  EXPECT_EQ(read_steps(bytes, &text).second, RecordReader::Ending::Corrupt) << text;
  Recorder::seal_frames(bytes.data(), bytes.size(), 0);
  EXPECT_EQ(read_steps(bytes, &text), std::make_pair(std::uint64_t{1}, RecordReader::Ending::Truncated)) << text;
}

TEST(RecordReader, ADamagedFrameOrAGapEndsTheStepsBeforeIt) {
  const Recorded& r = recorded();
  std::string damaged = r.bytes;
  damaged[r.frame_at[500] + 30] = static_cast<char>(damaged[r.frame_at[500] + 30] ^ 0x01);
  std::string text;
  auto [steps, ending] = read_steps(damaged, &text);
  EXPECT_EQ(steps, 500U);
  EXPECT_EQ(ending, RecordReader::Ending::Corrupt);
  EXPECT_NE(text.find("wrong checksum after step 499"), std::string::npos) << text;

  // Steps lost at the end, before an end frame the writer could still write (a disk that had room again).
  const std::string tail_lost = r.bytes.substr(0, r.frame_at[900]) + r.bytes.substr(r.end_at);
  std::tie(steps, ending) = read_steps(tail_lost, &text);
  EXPECT_EQ(steps, 900U);
  EXPECT_EQ(ending, RecordReader::Ending::Gap) << text;
  EXPECT_NE(text.find("the run's end after step 899, which says 1000 steps"), std::string::npos) << text;

  const std::string gap = r.bytes.substr(0, r.frame_at[200]) + r.bytes.substr(r.frame_at[201]);
  std::tie(steps, ending) = read_steps(gap, &text);
  EXPECT_EQ(steps, 200U);
  EXPECT_EQ(ending, RecordReader::Ending::Gap);
  EXPECT_NE(text.find("step 201 follows step 199"), std::string::npos) << text;
}

}  // namespace
}  // namespace robosync::record
