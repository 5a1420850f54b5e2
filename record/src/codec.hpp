#pragma once

// The frames' CDR, shared by the recorder and the reader. Encoding writes into a buffer the
// caller sized with the matching *_bound (so the step never allocates and Fast CDR never runs
// out of room); decoding checks every count against what is left before it sizes anything, so a
// corrupt length cannot ask for gigabytes.

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <cstddef>
#include <vector>

#include "robosync/record/record_format.hpp"

namespace robosync::record::codec {

/// Bytes before a payload: its length and its CRC-32.
inline constexpr std::size_t kFramePrefix = 8;
/// No frame is larger (a Header carries the swarm file): a longer length is corruption.
inline constexpr std::size_t kMaxPayload = 64U << 20U;

[[nodiscard]] std::size_t vector_bound(Eigen::Index n) noexcept;
[[nodiscard]] std::size_t string_bound(std::size_t n) noexcept;
[[nodiscard]] std::size_t state_bound(const transport::StateMessage& m) noexcept;
[[nodiscard]] std::size_t desired_bound(const transport::DesiredMessage& m) noexcept;

void put_vector(eprosima::fastcdr::Cdr& c, const Vector& v);
void put_state(eprosima::fastcdr::Cdr& c, const transport::StateMessage& m);
void put_desired(eprosima::fastcdr::Cdr& c, const transport::DesiredMessage& m);

/// Reads a vector of at most `max` entries (RecordError beyond, or past the payload's end).
void get_vector(eprosima::fastcdr::Cdr& c, Vector& v, std::size_t left, Eigen::Index max);
void get_state(eprosima::fastcdr::Cdr& c, transport::StateMessage& m, std::size_t left);
void get_desired(eprosima::fastcdr::Cdr& c, transport::DesiredMessage& m, std::size_t left);

/// A Cdr over `buf` with the record's settings (CORBA CDR, little endian).
[[nodiscard]] eprosima::fastcdr::Cdr make_cdr(eprosima::fastcdr::FastBuffer& buf);

/// Fills the 8-byte prefix at `frame` for the `payload_size` bytes after it.
void seal(char* frame, std::size_t payload_size) noexcept;
/// Only its length (the checksum stays 0 until seal()).
void put_length(char* frame, std::size_t payload_size) noexcept;
[[nodiscard]] std::uint32_t get_le32(const char* p) noexcept;
[[nodiscard]] std::uint32_t crc(const char* data, std::size_t n) noexcept;

/// Whole frames of the non-step kinds (they may allocate: before and after the run).
[[nodiscard]] std::vector<char> header_frame(const RecordHeader& h);
[[nodiscard]] std::vector<char> start_frame(const RecordStart& s);
[[nodiscard]] std::vector<char> end_frame(const RecordEnd& e);

}  // namespace robosync::record::codec
