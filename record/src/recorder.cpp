#include "robosync/record/recorder.hpp"

#include <cstring>

#include "codec.hpp"

namespace robosync::record {

namespace {

bool same_bits(const Vector& a, const Vector& b) noexcept {
  // Bit for bit: NaN equals its own bits, and -0 is not +0 (the step may tell them apart).
  return a.size() == b.size() &&
         (a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0);
}

bool same_message(const transport::StateMessage& a, const transport::StateMessage& b) noexcept {
  return a.incarnation == b.incarnation && a.sequence == b.sequence && a.source_time == b.source_time &&
         a.robot_id == b.robot_id && same_bits(a.q, b.q) && same_bits(a.qd, b.qd) && same_bits(a.qdd, b.qdd) &&
         same_bits(a.x, b.x) && same_bits(a.xd, b.xd) && same_bits(a.xdd, b.xdd);
}

bool same_message(const transport::DesiredMessage& a, const transport::DesiredMessage& b) noexcept {
  return a.sequence == b.sequence && a.source_time == b.source_time && same_bits(a.q, b.q) && same_bits(a.qd, b.qd) &&
         same_bits(a.qdd, b.qdd);
}

/// Room for a peer message: its id as long as robosync allows (31) with margin, its vectors as
/// wide as the widest arm robosync builds (a task-space peer may have more joints than we do).
constexpr std::size_t kIdRoom = 64;

}  // namespace

Recorder::Recorder(const transport::Clock& clock, transport::Transport& net, RecordHeader header)
    : header_(std::move(header)), clock_(clock, *this), net_(net, *this) {
  const auto peers = header_.peer_ids.size();
  const Eigen::Index n = header_.dof;
  const Eigen::Index d = header_.dim;
  cur_.q.setZero(n);
  cur_.qd.setZero(n);
  cur_.qdd.setZero(n);
  cur_.events.resize(kMaxEvents);
  cur_.desired.q.setZero(d);
  cur_.desired.qd.setZero(d);
  cur_.desired.qdd.setZero(d);
  cur_.peer_handed.assign(peers, Handed::Nothing);
  cur_.peers.resize(peers);
  for (auto& p : cur_.peers) {
    p.robot_id.reserve(kIdRoom);
    for (Vector* v : {&p.q, &p.qd, &p.qdd}) v->setZero(n);
    for (Vector* v : {&p.x, &p.xd, &p.xdd}) v->setZero(d == n ? 0 : d);
  }
  peer_seen_.assign(peers, 0);
  transport::StateMessage widest;
  widest.robot_id.assign(kIdRoom, 'x');
  const Eigen::Index wide = std::max<Eigen::Index>(4 * n, 16);
  for (Vector* v : {&widest.q, &widest.qd, &widest.qdd, &widest.x, &widest.xd, &widest.xdd}) v->setZero(wide);
  std::size_t bound = 64 + 8 * kMaxClockReadings + 3 * codec::vector_bound(n) + 4 + kMaxEvents * 24 + 1 +
                      codec::desired_bound(cur_.desired) + 4 + peers * (1 + codec::state_bound(widest));
  buffer_.assign(codec::kFramePrefix + bound, 0);
}

std::vector<char> Recorder::header_frame() const { return codec::header_frame(header_); }
std::vector<char> Recorder::start_frame(const RecordStart& start) { return codec::start_frame(start); }
std::vector<char> Recorder::end_frame(const RecordEnd& end) { return codec::end_frame(end); }

TimeNs Recorder::RecordingClock::now() const noexcept {
  const TimeNs t = inner_.now();
  if (owner_.clock_count_ < kMaxClockReadings) {
    owner_.clock_readings_[owner_.clock_count_++] = t;
  } else {
    owner_.overflow_ = true;
  }
  return t;
}

bool Recorder::RecordingTransport::latest_peer_state(std::size_t slot, transport::StateMessage& out) noexcept {
  const bool got = inner_.latest_peer_state(slot, out);
  Recorder& o = owner_;
  if (slot >= o.cur_.peers.size()) {
    o.overflow_ = true;
    return got;
  }
  Handed& h = o.cur_.peer_handed[slot];
  if (!got) {
    h = Handed::Nothing;
  } else if (o.peer_seen_[slot] != 0 && same_message(out, o.cur_.peers[slot])) {
    h = Handed::Same;
  } else {
    o.cur_.peers[slot] = out;  // same sizes as the last one: no allocation
    o.peer_seen_[slot] = 1;
    h = Handed::New;
  }
  return got;
}

bool Recorder::RecordingTransport::poll_peer_event(transport::PeerEvent& out) noexcept {
  const bool got = inner_.poll_peer_event(out);
  Recorder& o = owner_;
  if (got) {
    if (o.event_count_ < kMaxEvents) {
      o.cur_.events[o.event_count_++] = out;
    } else {
      o.overflow_ = true;
    }
  }
  return got;
}

bool Recorder::RecordingTransport::latest_desired(transport::DesiredMessage& out) noexcept {
  const bool got = inner_.latest_desired(out);
  Recorder& o = owner_;
  if (!got) {
    o.cur_.desired_handed = Handed::Nothing;
  } else if (o.desired_seen_ && same_message(out, o.cur_.desired)) {
    o.cur_.desired_handed = Handed::Same;
  } else {
    o.cur_.desired = out;
    o.desired_seen_ = true;
    o.cur_.desired_handed = Handed::New;
  }
  return got;
}

void Recorder::begin_step(std::int64_t step, TimeNs run_time, const agent::Measurement& m) noexcept {
  cur_.step = step;
  cur_.run_time = run_time;
  clock_count_ = 0;
  event_count_ = 0;
  overflow_ = false;
  if (m.q->size() != cur_.q.size() || m.qd->size() != cur_.qd.size() ||
      (m.qdd != nullptr && m.qdd->size() != cur_.qdd.size())) {
    overflow_ = true;  // not this arm's measurement: the Agent refuses it too
  } else {
    cur_.q = *m.q;
    cur_.qd = *m.qd;
    qdd_present_ = m.qdd != nullptr;
    if (qdd_present_) cur_.qdd = *m.qdd;
    cur_.status = m.status;
  }
  cur_.desired_handed = Handed::Nothing;
  for (auto& h : cur_.peer_handed) h = Handed::Nothing;
}

std::string_view Recorder::end_step() noexcept {
  std::size_t bound = 64 + 8 * clock_count_ + 3 * codec::vector_bound(cur_.q.size()) + 4 + event_count_ * 24 + 1 + 4 + 1;
  if (cur_.desired_handed == Handed::New) bound += codec::desired_bound(cur_.desired);
  for (std::size_t s = 0; s < cur_.peers.size(); ++s) {
    bound += 1;
    if (cur_.peer_handed[s] == Handed::New) bound += codec::state_bound(cur_.peers[s]);
  }
  if (overflow_ || codec::kFramePrefix + bound > buffer_.size()) {
    ++unencodable_;
    return {};
  }
  namespace fc = eprosima::fastcdr;
  fc::FastBuffer buf(buffer_.data() + codec::kFramePrefix, buffer_.size() - codec::kFramePrefix);
  fc::Cdr c = codec::make_cdr(buf);
  try {
    c.serialize(static_cast<std::uint8_t>(FrameType::Step));
    c.serialize(cur_.step);
    c.serialize(static_cast<std::int64_t>(cur_.run_time));
    c.serialize(static_cast<std::uint32_t>(clock_count_));
    for (std::size_t i = 0; i < clock_count_; ++i) c.serialize(static_cast<std::int64_t>(clock_readings_[i]));
    codec::put_vector(c, cur_.q);
    codec::put_vector(c, cur_.qd);
    c.serialize(static_cast<std::uint8_t>(qdd_present_ ? 1 : 0));
    if (qdd_present_) codec::put_vector(c, cur_.qdd);
    c.serialize(static_cast<std::uint8_t>(cur_.status));
    c.serialize(static_cast<std::uint32_t>(event_count_));
    for (std::size_t i = 0; i < event_count_; ++i) {
      const auto& e = cur_.events[i];
      c.serialize(static_cast<std::uint32_t>(e.slot));
      c.serialize(static_cast<std::uint8_t>(e.kind == transport::PeerEventKind::Up ? 1 : 0));
      c.serialize(static_cast<std::int64_t>(e.time));
    }
    c.serialize(static_cast<std::uint8_t>(cur_.desired_handed));
    if (cur_.desired_handed == Handed::New) codec::put_desired(c, cur_.desired);
    c.serialize(static_cast<std::uint32_t>(cur_.peers.size()));
    for (std::size_t s = 0; s < cur_.peers.size(); ++s) {
      c.serialize(static_cast<std::uint8_t>(cur_.peer_handed[s]));
      if (cur_.peer_handed[s] == Handed::New) codec::put_state(c, cur_.peers[s]);
    }
  } catch (...) {
    // Cannot happen within the bound above; kept so a miscount loses a frame, not the loop.
    ++unencodable_;
    return {};
  }
  const std::size_t n = c.getSerializedDataLength();
  codec::put_length(buffer_.data(), n);
  std::memset(buffer_.data() + 4, 0, 4);
  return {buffer_.data(), codec::kFramePrefix + n};
}

void Recorder::seal_frames(char* data, std::size_t size, std::uint64_t file_offset) noexcept {
  std::size_t at = file_offset == 0 ? kMagic.size() : 0;
  while (at + codec::kFramePrefix <= size) {
    const std::size_t n = codec::get_le32(data + at);
    if (n == 0 || at + codec::kFramePrefix + n > size) return;  // not whole frames: leave the rest unsealed
    codec::seal(data + at, n);
    at += codec::kFramePrefix + n;
  }
}

}  // namespace robosync::record
