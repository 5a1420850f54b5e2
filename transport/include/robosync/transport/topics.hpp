#pragma once

// The DDS topic names of robosync's own wire types (idl/robosync.idl): one list for both
// backends and for the permissions documents of a secured swarm (swarm/src/security.cpp), so a
// topic cannot be renamed in one place and not in another.

namespace robosync::transport::topics {

inline constexpr const char* kState = "robosync_state";
inline constexpr const char* kDesired = "robosync_desired";
inline constexpr const char* kCommand = "robosync_command";
inline constexpr const char* kStatus = "robosync_status";
/// The coordinator's clock probes (every agent reads them) and the agents' answers.
inline constexpr const char* kClockProbe = "robosync_clock_probe";
inline constexpr const char* kClockAnswer = "robosync_clock_answer";

}  // namespace robosync::transport::topics
