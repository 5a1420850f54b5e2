#pragma once

// The validation every peer sample passes before it may enter the coupling: one pure function,
// so the agent, its unit tests and the fuzzer (tests/fuzz/) exercise exactly the same rules.

#include <cstdint>
#include <string_view>

#include "robosync/control/tracker.hpp"
#include "robosync/transport/messages.hpp"

namespace robosync::agent {

/// Largest magnitude any component of a peer sample may have (in the coupling space's units:
/// rad, rad/s, rad/s² or m, m/s, m/s²). Finite but absurd values (1e300) are as dangerous as
/// NaN: K_ij (q_i − q_j) would command a wild torque.
struct SampleBounds {
  double position = 1e3;
  double velocity = 1e4;
  double acceleration = 1e6;
};

/// Why a sample was refused, in the order the checks run (the first failing one is reported).
enum class SampleVerdict : std::uint8_t {
  Ok,
  WrongId,     ///< the slot's sample names another robot
  Dimension,   ///< wrong number of joints (joint space) or task coordinates (task space)
  NonFinite,   ///< NaN or Inf anywhere
  OutOfRange,  ///< a component beyond SampleBounds
  Future,      ///< stamped further ahead than the tolerance
  Stale,       ///< already older than the peer timeout when it arrived
};

[[nodiscard]] const char* to_string(SampleVerdict v) noexcept;

/// What a sample is checked against.
struct SampleRules {
  std::string_view expected_id;
  control::CouplingSpace space = control::CouplingSpace::Joint;
  int dof = 0;  ///< own joints: a joint-space peer must have as many
  int dim = 0;  ///< coupled coordinates: a task-space peer's x, ẋ, ẍ have this many
  SampleBounds bounds;
  transport::TimeNs future_tolerance = 0;
  transport::TimeNs max_age = 0;  ///< the peer timeout
};

/// Checks one sample received at `now`. noexcept and allocation-free (the control step calls it).
[[nodiscard]] SampleVerdict check_sample(const transport::StateMessage& m, const SampleRules& rules,
                                         transport::TimeNs now) noexcept;

}  // namespace robosync::agent
