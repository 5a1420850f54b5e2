#include "robosync/record/record_reader.hpp"

#include <fastcdr/exceptions/Exception.h>

#include <array>

#include "codec.hpp"

namespace robosync::record {

namespace fc = eprosima::fastcdr;

namespace {

constexpr std::uint32_t kMaxPeers = 1U << 16U;
constexpr std::uint32_t kMaxClockReadings = 64;
constexpr std::uint32_t kMaxEvents = 1U << 16U;
constexpr Eigen::Index kMaxDof = 4096;

/// A frame's payload being read: its CDR, its type already read.
struct Payload {
  fc::FastBuffer buf;
  fc::Cdr cdr;
  std::uint8_t type = 0;
  Payload(std::vector<char>& bytes, std::size_t size) : buf(bytes.data(), size), cdr(codec::make_cdr(buf)) {
    cdr.deserialize(type);
  }
};

Handed get_handed(fc::Cdr& c, const char* what) {
  std::uint8_t h = 0;
  c.deserialize(h);
  if (h > 2) throw RecordError(std::string(what) + ": unknown hand-over code " + std::to_string(h));
  return static_cast<Handed>(h);
}

}  // namespace

const char* to_string(RecordReader::Ending e) noexcept {
  switch (e) {
    case RecordReader::Ending::None: return "none";
    case RecordReader::Ending::End: return "end";
    case RecordReader::Ending::Truncated: return "truncated";
    case RecordReader::Ending::Corrupt: return "corrupt";
    case RecordReader::Ending::Gap: return "gap";
  }
  return "?";
}

RecordReader::RecordReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {
  std::array<char, kMagic.size()> magic{};
  in_.read(magic.data(), magic.size());
  if (static_cast<std::size_t>(in_.gcount()) != magic.size() || std::string_view(magic.data(), magic.size()) != kMagic) {
    throw RecordError(name_ + ": not a robosync record (it does not start with \"robosync-record\")");
  }
  offset_ = magic.size();
  std::size_t size = 0;
  if (!read_frame(size)) {
    throw RecordError(name_ + ": no header" + (ending_text_.empty() ? "" : " (" + ending_text_ + ")"));
  }
  try {
    Payload payload(payload_, size);
    fc::Cdr& c = payload.cdr;
    if (payload.type != static_cast<std::uint8_t>(FrameType::Header)) throw RecordError("the first frame is not a header");
    c.deserialize(header_.format_version);
    if (header_.format_version < kOldestFormatVersion || header_.format_version > kFormatVersion) {
      throw RecordError("record format version " + std::to_string(header_.format_version) + "; this robosync reads versions " +
                        std::to_string(kOldestFormatVersion) + " to " + std::to_string(kFormatVersion) +
                        " (replay it with the robosync that recorded it)");
    }
    c.deserialize(header_.robosync_version);
    c.deserialize(header_.mode);
    if (header_.mode != "agent" && header_.mode != "sim") throw RecordError("unknown mode '" + header_.mode + "'");
    c.deserialize(header_.robot_id);
    std::uint32_t peers = 0;
    c.deserialize(peers);
    if (peers > kMaxPeers) throw RecordError(std::to_string(peers) + " peers");
    header_.peer_ids.resize(peers);
    for (auto& id : header_.peer_ids) c.deserialize(id);
    c.deserialize(header_.dof);
    c.deserialize(header_.dim);
    if (header_.dof < 1 || header_.dof > kMaxDof || header_.dim < 1 || header_.dim > kMaxDof) {
      throw RecordError("joint count " + std::to_string(header_.dof) + ", coupled coordinates " + std::to_string(header_.dim));
    }
    c.deserialize(header_.swarm_source);
    c.deserialize(header_.swarm_text);
    c.deserialize(header_.created_unix_ns);
  } catch (const RecordError& e) {
    throw RecordError(name_ + ": bad header: " + e.what());
  } catch (const fc::exception::Exception& e) {
    throw RecordError(name_ + ": bad header: " + e.what());
  }
  peer_seen_.assign(header_.peer_ids.size(), 0);

  // The start frame, when the run started.
  const auto before = offset_;
  if (!read_frame(size)) return;
  try {
    Payload payload(payload_, size);
    fc::Cdr& c = payload.cdr;
    if (payload.type == static_cast<std::uint8_t>(FrameType::End)) {
      stop(Ending::End, "the run never started");
      return;
    }
    if (payload.type != static_cast<std::uint8_t>(FrameType::Start)) {
      throw RecordError("the frame after the header (byte " + std::to_string(before) + ") is not the start");
    }
    RecordStart s;
    c.deserialize(s.run_id);
    std::int64_t t = 0;
    c.deserialize(t);
    s.start_time = t;
    c.deserialize(t);
    s.start_monotonic = t;
    c.deserialize(s.duration_s);
    c.deserialize(s.trajectory_yaml);
    c.deserialize(s.first_step);
    c.deserialize(s.last_step);
    c.deserialize(s.incarnation);
    c.deserialize(s.initial_sequence);
    if (s.first_step < 0 || s.last_step < s.first_step) {
      throw RecordError("steps " + std::to_string(s.first_step) + " to " + std::to_string(s.last_step));
    }
    start_ = s;
    last_step_ = s.first_step - 1;
  } catch (const RecordError& e) {
    throw RecordError(name_ + ": bad start frame: " + e.what());
  } catch (const fc::exception::Exception& e) {
    throw RecordError(name_ + ": bad start frame: " + e.what());
  }
}

const RecordStart& RecordReader::start() const {
  if (!start_) throw RecordError(name_ + ": the run never started (the agent stopped before its start command)");
  return *start_;
}

void RecordReader::stop(Ending e, std::string text) {
  ending_ = e;
  ending_text_ = std::move(text);
}

bool RecordReader::read_frame(std::size_t& size) {
  std::array<char, codec::kFramePrefix> prefix{};
  in_.read(prefix.data(), prefix.size());
  const auto got = static_cast<std::size_t>(in_.gcount());
  const std::string after = steps_read_ > 0 ? " after step " + std::to_string(last_step_) : "";
  if (got == 0) {
    stop(Ending::Truncated, "the file ends" + after + " without the run's end frame");
    return false;
  }
  if (got < prefix.size()) {
    stop(Ending::Truncated, "a partial frame" + after + " at byte " + std::to_string(offset_));
    return false;
  }
  size = codec::get_le32(prefix.data());
  if (size == 0 || size > codec::kMaxPayload) {
    stop(Ending::Corrupt, "a frame of " + std::to_string(size) + " bytes" + after + " at byte " + std::to_string(offset_));
    return false;
  }
  payload_.resize(size);
  in_.read(payload_.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in_.gcount()) < size) {
    stop(Ending::Truncated, "a partial frame" + after + " at byte " + std::to_string(offset_));
    return false;
  }
  if (codec::crc(payload_.data(), size) != codec::get_le32(prefix.data() + 4)) {
    stop(Ending::Corrupt, "a frame with a wrong checksum" + after + " at byte " + std::to_string(offset_));
    return false;
  }
  offset_ += prefix.size() + size;
  return true;
}

bool RecordReader::next(StepFrame& f) {
  if (ending_ != Ending::None || !start_) return false;
  const auto at = offset_;
  std::size_t size = 0;
  if (!read_frame(size)) return false;
  try {
    Payload payload(payload_, size);
    fc::Cdr& c = payload.cdr;
    if (payload.type == static_cast<std::uint8_t>(FrameType::End)) {
      RecordEnd e;
      c.deserialize(e.steps);
      c.deserialize(e.frames_lost);
      end_ = e;
      if (e.steps != steps_read_ || e.frames_lost > 0) {
        // The steps the writer lost were the last ones before its end frame (a disk that filled up
        // and had room again at the end): the record is not whole though it ends properly.
        stop(Ending::Gap, "the run's end after step " + std::to_string(last_step_) + ", which says " + std::to_string(e.steps) +
                              " steps, " + std::to_string(e.frames_lost) + " of them lost (the recorder lost the steps after it)");
      } else {
        stop(Ending::End, "the run's end");
      }
      return false;
    }
    if (payload.type != static_cast<std::uint8_t>(FrameType::Step)) throw RecordError("frame type " + std::to_string(payload.type));
    decode_step(c, size, f);
  } catch (const RecordError& e) {
    stop(Ending::Corrupt, "a bad frame after step " + std::to_string(last_step_) + " at byte " + std::to_string(at) + ": " + e.what());
    return false;
  } catch (const fc::exception::Exception& e) {
    stop(Ending::Corrupt, "a bad frame after step " + std::to_string(last_step_) + " at byte " + std::to_string(at) + ": " + e.what());
    return false;
  }
  if (f.step != last_step_ + 1) {
    stop(Ending::Gap, "step " + std::to_string(f.step) + " follows step " + std::to_string(last_step_) +
                          " (the recorder lost the steps between)");
    return false;
  }
  last_step_ = f.step;
  ++steps_read_;
  return true;
}

void RecordReader::decode_step(eprosima::fastcdr::Cdr& c, std::size_t size, StepFrame& f) {
  c.deserialize(f.step);
  std::int64_t t = 0;
  c.deserialize(t);
  f.run_time = t;
  std::uint32_t n = 0;
  c.deserialize(n);
  if (n > kMaxClockReadings) throw RecordError(std::to_string(n) + " clock readings");
  f.clock.resize(n);
  for (auto& r : f.clock) {
    c.deserialize(t);
    r = t;
  }
  const Eigen::Index dof = header_.dof;
  codec::get_vector(c, f.q, size, dof);
  codec::get_vector(c, f.qd, size, dof);
  if (f.q.size() != dof || f.qd.size() != dof) throw RecordError("a measurement of another joint count");
  std::uint8_t has_qdd = 0;
  c.deserialize(has_qdd);
  if (has_qdd != 0) {
    codec::get_vector(c, f.qdd, size, dof);
    if (f.qdd.size() != dof) throw RecordError("a measured acceleration of another joint count");
  } else {
    f.qdd.resize(0);
  }
  f.status = agent::MeasurementStatus::Fresh;
  if (header_.format_version >= 2) {
    std::uint8_t status = 0;
    c.deserialize(status);
    if (status > static_cast<std::uint8_t>(agent::MeasurementStatus::Fault)) throw RecordError("an unknown measurement status");
    f.status = static_cast<agent::MeasurementStatus>(status);
  }
  c.deserialize(n);
  if (n > kMaxEvents) throw RecordError(std::to_string(n) + " events");
  f.events.resize(n);
  for (auto& e : f.events) {
    std::uint32_t slot = 0;
    std::uint8_t kind = 0;
    c.deserialize(slot);
    c.deserialize(kind);
    c.deserialize(t);
    if (slot >= header_.peer_ids.size() || kind > 1) throw RecordError("an event for slot " + std::to_string(slot));
    e.slot = slot;
    e.kind = kind == 1 ? transport::PeerEventKind::Up : transport::PeerEventKind::Down;
    e.time = t;
  }
  f.desired_handed = get_handed(c, "desired");
  if (f.desired_handed == Handed::New) {
    codec::get_desired(c, f.desired, size);
    desired_seen_ = true;
  } else if (f.desired_handed == Handed::Same && !desired_seen_) {
    throw RecordError("a desired sample 'as before' before any");
  }
  c.deserialize(n);
  if (n != header_.peer_ids.size()) throw RecordError(std::to_string(n) + " peer slots, the header has " + std::to_string(header_.peer_ids.size()));
  f.peer_handed.resize(n);
  f.peers.resize(n);
  for (std::uint32_t s = 0; s < n; ++s) {
    f.peer_handed[s] = get_handed(c, "peer");
    if (f.peer_handed[s] == Handed::New) {
      codec::get_state(c, f.peers[s], size);
      peer_seen_[s] = 1;
    } else if (f.peer_handed[s] == Handed::Same && peer_seen_[s] == 0) {
      throw RecordError("peer " + header_.peer_ids[s] + "'s sample 'as before' before any");
    }
  }
}

}  // namespace robosync::record
