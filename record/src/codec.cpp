#include "codec.hpp"

#include <zlib.h>

#include <cstring>

namespace robosync::record::codec {

namespace fc = eprosima::fastcdr;

namespace {

/// An entry's worst-case padding in CDR (8-byte alignment).
constexpr std::size_t kPad = 7;

std::size_t remaining(const fc::Cdr& c, std::size_t size) noexcept {
  const std::size_t used = c.getSerializedDataLength();
  return used < size ? size - used : 0;
}

std::uint32_t get_count(fc::Cdr& c, std::size_t size, std::size_t each, std::size_t max, const char* what) {
  std::uint32_t n = 0;
  c.deserialize(n);
  if (n > max) throw RecordError(std::string(what) + ": " + std::to_string(n) + " entries (at most " + std::to_string(max) + ")");
  if (static_cast<std::size_t>(n) * each > remaining(c, size)) {
    throw RecordError(std::string(what) + ": " + std::to_string(n) + " entries do not fit in the frame");
  }
  return n;
}

}  // namespace

fc::Cdr make_cdr(fc::FastBuffer& buf) { return fc::Cdr(buf, fc::Cdr::LITTLE_ENDIANNESS, fc::Cdr::CORBA_CDR); }

std::size_t vector_bound(Eigen::Index n) noexcept { return 4 + kPad + 8 * static_cast<std::size_t>(n); }
std::size_t string_bound(std::size_t n) noexcept { return 4 + kPad + n + 1; }

std::size_t state_bound(const transport::StateMessage& m) noexcept {
  return string_bound(m.robot_id.size()) + 3 * (8 + kPad) + vector_bound(m.q.size()) + vector_bound(m.qd.size()) +
         vector_bound(m.qdd.size()) + vector_bound(m.x.size()) + vector_bound(m.xd.size()) + vector_bound(m.xdd.size());
}

std::size_t desired_bound(const transport::DesiredMessage& m) noexcept {
  return 2 * (8 + kPad) + vector_bound(m.q.size()) + vector_bound(m.qd.size()) + vector_bound(m.qdd.size());
}

void put_vector(fc::Cdr& c, const Vector& v) {
  c.serialize(static_cast<std::uint32_t>(v.size()));
  if (v.size() > 0) c.serializeArray(v.data(), static_cast<std::size_t>(v.size()));
}

void put_state(fc::Cdr& c, const transport::StateMessage& m) {
  c.serialize(m.robot_id);
  c.serialize(m.incarnation);
  c.serialize(m.sequence);
  c.serialize(static_cast<std::int64_t>(m.source_time));
  for (const Vector* v : {&m.q, &m.qd, &m.qdd, &m.x, &m.xd, &m.xdd}) put_vector(c, *v);
}

void put_desired(fc::Cdr& c, const transport::DesiredMessage& m) {
  c.serialize(m.sequence);
  c.serialize(static_cast<std::int64_t>(m.source_time));
  for (const Vector* v : {&m.q, &m.qd, &m.qdd}) put_vector(c, *v);
}

void get_vector(fc::Cdr& c, Vector& v, std::size_t size, Eigen::Index max) {
  const std::uint32_t n = get_count(c, size, 8, static_cast<std::size_t>(max), "a vector");
  if (v.size() != static_cast<Eigen::Index>(n)) v.resize(static_cast<Eigen::Index>(n));
  if (n > 0) c.deserializeArray(v.data(), n);
}

/// Wider than any arm or message robosync makes, narrow enough that a corrupt count is caught.
constexpr Eigen::Index kMaxEntries = 4096;

void get_state(fc::Cdr& c, transport::StateMessage& m, std::size_t size) {
  c.deserialize(m.robot_id);  // Fast CDR checks the length against the buffer before it copies
  c.deserialize(m.incarnation);
  c.deserialize(m.sequence);
  std::int64_t t = 0;
  c.deserialize(t);
  m.source_time = t;
  for (Vector* v : {&m.q, &m.qd, &m.qdd, &m.x, &m.xd, &m.xdd}) get_vector(c, *v, size, kMaxEntries);
}

void get_desired(fc::Cdr& c, transport::DesiredMessage& m, std::size_t size) {
  c.deserialize(m.sequence);
  std::int64_t t = 0;
  c.deserialize(t);
  m.source_time = t;
  for (Vector* v : {&m.q, &m.qd, &m.qdd}) get_vector(c, *v, size, kMaxEntries);
}

std::uint32_t crc(const char* data, std::size_t n) noexcept {
  return static_cast<std::uint32_t>(
      ::crc32_z(::crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(data), n));
}

namespace {
// Little endian whatever the host (robosync's hosts are, so this is a copy).
void put_le32(char* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<char>((v >> (8 * i)) & 0xFFU);
}
}  // namespace

std::uint32_t get_le32(const char* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8U) | static_cast<std::uint8_t>(p[i]);
  return v;
}

void put_length(char* frame, std::size_t payload_size) noexcept { put_le32(frame, static_cast<std::uint32_t>(payload_size)); }

void seal(char* frame, std::size_t payload_size) noexcept {
  put_length(frame, payload_size);
  put_le32(frame + 4, crc(frame + kFramePrefix, payload_size));
}

namespace {

template <typename Fill>
std::vector<char> frame(std::size_t bound, Fill&& fill) {
  std::vector<char> out(kFramePrefix + bound);
  fc::FastBuffer buf(out.data() + kFramePrefix, bound);
  fc::Cdr c = make_cdr(buf);
  fill(c);
  const std::size_t n = c.getSerializedDataLength();
  out.resize(kFramePrefix + n);
  seal(out.data(), n);
  return out;
}

}  // namespace

std::vector<char> header_frame(const RecordHeader& h) {
  std::size_t bound = 64 + string_bound(h.robosync_version.size()) + string_bound(h.mode.size()) +
                      string_bound(h.robot_id.size()) + string_bound(h.swarm_source.size()) +
                      string_bound(h.swarm_text.size());
  for (const auto& p : h.peer_ids) bound += string_bound(p.size());
  return frame(bound, [&](fc::Cdr& c) {
    c.serialize(static_cast<std::uint8_t>(FrameType::Header));
    c.serialize(h.format_version);
    c.serialize(h.robosync_version);
    c.serialize(h.mode);
    c.serialize(h.robot_id);
    c.serialize(static_cast<std::uint32_t>(h.peer_ids.size()));
    for (const auto& p : h.peer_ids) c.serialize(p);
    c.serialize(h.dof);
    c.serialize(h.dim);
    c.serialize(h.swarm_source);
    c.serialize(h.swarm_text);
    c.serialize(h.created_unix_ns);
  });
}

std::vector<char> start_frame(const RecordStart& s) {
  return frame(128 + string_bound(s.trajectory_yaml.size()), [&](fc::Cdr& c) {
    c.serialize(static_cast<std::uint8_t>(FrameType::Start));
    c.serialize(s.run_id);
    c.serialize(static_cast<std::int64_t>(s.start_time));
    c.serialize(static_cast<std::int64_t>(s.start_monotonic));
    c.serialize(s.duration_s);
    c.serialize(s.trajectory_yaml);
    c.serialize(s.first_step);
    c.serialize(s.last_step);
    c.serialize(s.incarnation);
    c.serialize(s.initial_sequence);
  });
}

std::vector<char> end_frame(const RecordEnd& e) {
  return frame(64, [&](fc::Cdr& c) {
    c.serialize(static_cast<std::uint8_t>(FrameType::End));
    c.serialize(e.steps);
    c.serialize(e.frames_lost);
  });
}

}  // namespace robosync::record::codec
