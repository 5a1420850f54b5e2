#pragma once

// What an agent record holds (docs/record.md). The file is the 16 bytes of kMagic, then frames:
// a little-endian u32 payload length, the payload's CRC-32 (zlib's), and the payload, CDR
// (Fast CDR, little endian), whose first octet is its FrameType. A Header frame comes first, a
// Start frame when the run starts, one Step frame per control step (consecutive step indices),
// and an End frame when the run ended normally. A frame is written whole or not at all by its
// writer, so a killed process leaves at most one partial frame at the end: the reader stops
// before it.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "robosync/agent/agent.hpp"
#include "robosync/transport/messages.hpp"

namespace robosync::record {

using transport::TimeNs;
using Vector = Eigen::VectorXd;

inline constexpr std::string_view kMagic = "robosync-record\n";
/// Bumped whenever a frame's layout changes; a reader reads this one and the older ones from
/// kOldestFormatVersion on, and refuses any other. 2: a step frame carries the measurement's
/// status after its q̈ (agent::MeasurementStatus; version 1's were all fresh).
inline constexpr std::uint32_t kFormatVersion = 2;
inline constexpr std::uint32_t kOldestFormatVersion = 1;

enum class FrameType : std::uint8_t { Header = 1, Start = 2, Step = 3, End = 4 };

/// A bad record: what is wrong, where (byte offset, step) when known.
class RecordError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Who recorded, and what the step it recorded was built from.
struct RecordHeader {
  std::uint32_t format_version = kFormatVersion;
  std::string robosync_version;
  /// "agent" (a robosync-agent process) or "sim" (one robot of `robosync sim`): they log their
  /// CSV's sync and tracking errors differently (docs/record.md).
  std::string mode;
  std::string robot_id;
  std::vector<std::string> peer_ids;  ///< the transport's slots, in order
  std::int32_t dof = 0;
  std::int32_t dim = 0;               ///< coupled coordinates
  std::string swarm_source;           ///< the swarm file's path as the run named it
  std::string swarm_text;             ///< its contents, so a replay needs nothing else
  std::int64_t created_unix_ns = 0;   ///< wall clock at creation, for people
};

/// The run as the agent started it.
struct RecordStart {
  std::uint64_t run_id = 0;
  TimeNs start_time = 0;        ///< the run's start on the step's clock (swarm time; 0 in sim)
  TimeNs start_monotonic = 0;   ///< the loop's own clock at the start (robosync-agent's CLOCK_MONOTONIC)
  double duration_s = 0.0;
  std::string trajectory_yaml;  ///< the start command's trajectory; empty: the swarm file's
  std::int64_t first_step = 0;  ///< > 0 for an agent that joined a run under way
  std::int64_t last_step = 0;
  std::uint64_t incarnation = 0;
  std::uint64_t initial_sequence = 0;
};

/// What one of the transport's "latest" calls handed the step.
enum class Handed : std::uint8_t {
  Nothing = 0,  ///< returned false: nothing ever arrived
  New = 1,      ///< a message unlike the one it handed last (the frame carries it)
  Same = 2,     ///< exactly the message it handed last (bit for bit; not carried again)
};

/// One control step's inputs, in the order the step consumed them. In a reader's frame (one
/// object reused for the whole file) `desired` and `peers[s]` always hold the message last
/// handed, which is what a Same means.
struct StepFrame {
  std::int64_t step = 0;
  TimeNs run_time = 0;        ///< since the start, on the loop's clock: the CSV's t
  std::vector<TimeNs> clock;  ///< every reading the step took of its clock, in order
  Vector q, qd, qdd;          ///< the measurement; qdd empty when the step had none
  agent::MeasurementStatus status = agent::MeasurementStatus::Fresh;  ///< what the hardware said of it
  std::vector<transport::PeerEvent> events;  ///< liveliness events polled, in order
  Handed desired_handed = Handed::Nothing;
  transport::DesiredMessage desired;
  std::vector<Handed> peer_handed;             ///< per slot
  std::vector<transport::StateMessage> peers;  ///< per slot
};

/// Written when the run ends normally.
struct RecordEnd {
  std::uint64_t steps = 0;
  std::uint64_t frames_lost = 0;  ///< steps the record could not keep (the record ends at the first)
};

}  // namespace robosync::record
