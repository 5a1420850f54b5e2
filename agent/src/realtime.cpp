#include "robosync/agent/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <cerrno>
#include <cstring>

namespace robosync::agent {

namespace {
transport::TimeNs clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<transport::TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

transport::TimeNs steady_now() noexcept { return clock_ns(CLOCK_MONOTONIC); }

transport::TimeNs wall_now() noexcept { return clock_ns(CLOCK_REALTIME); }

void sleep_until(transport::TimeNs t, const volatile bool* interrupted) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (interrupted != nullptr && *interrupted) return;
  }
}

std::vector<std::string> apply_realtime(const RealtimeRequest& r) {
  std::vector<std::string> refused;
  if (r.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    refused.push_back(std::string("cannot lock memory (mlockall): ") + std::strerror(errno) +
                      " — raise RLIMIT_MEMLOCK (ulimit -l) or run with CAP_IPC_LOCK");
  }
  if (r.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(r.cpu), &set);
    if (const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set); e != 0) {
      refused.push_back("cannot pin to CPU " + std::to_string(r.cpu) + ": " + std::strerror(e));
    }
  }
  if (r.fifo_priority > 0) {
    sched_param p{};
    p.sched_priority = r.fifo_priority;
    if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p); e != 0) {
      refused.push_back("cannot use SCHED_FIFO priority " + std::to_string(r.fifo_priority) + ": " + std::strerror(e) +
                        (e == EPERM ? " — needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least that priority" : ""));
    }
  }
  if (r.timer_slack_ns > 0 && prctl(PR_SET_TIMERSLACK, static_cast<unsigned long>(r.timer_slack_ns), 0, 0, 0) != 0) {
    refused.push_back(std::string("cannot set the timer slack: ") + std::strerror(errno));
  }
  return refused;
}

long timer_slack_ns() noexcept {
  const int v = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
  return v < 0 ? -1 : static_cast<long>(v);
}

}  // namespace robosync::agent
