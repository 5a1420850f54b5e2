#pragma once

// Where a process's wake-ups go, thread by thread (Linux /proc/self/task): what `robosync scale`
// and the agent JSON report per control step (docs/scale.md, "Wake-ups"). A voluntary switch is a
// thread that blocked and was woken again, so voluntary switches count wake-ups; an involuntary
// one is a thread preempted while it could still run.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace robosync::swarm {

struct ThreadSwitches {
  int tid = 0;
  std::string name;               ///< /proc/.../comm (Cyclone names its threads; Fast DDS 2.9.1 does not)
  std::string waits_in;           ///< /proc/.../wchan when read: the kernel function it sleeps in
  std::uint64_t voluntary = 0;    ///< voluntary_ctxt_switches
  std::uint64_t involuntary = 0;  ///< nonvoluntary_ctxt_switches
  double cpu_s = 0.0;             ///< time on a CPU (schedstat)
};

/// Every thread of this process now; empty where /proc cannot be read.
[[nodiscard]] std::vector<ThreadSwitches> thread_switches();

/// The calling thread's id (gettid).
[[nodiscard]] int current_tid() noexcept;

/// What happened between `before` and `after` over `steps` control steps: per thread (those alive
/// at `after`; a thread born in between counts from zero) its switches, CPU and switches per
/// step, `control_tid` marked, busiest first; and the totals per step:
/// {"steps", "per_step": {"wakeups", "preempted", "total"}, "control_per_step": {...}, "threads": [...]}.
[[nodiscard]] nlohmann::json thread_switches_json(const std::vector<ThreadSwitches>& before,
                                                  const std::vector<ThreadSwitches>& after, double steps, int control_tid);

}  // namespace robosync::swarm
