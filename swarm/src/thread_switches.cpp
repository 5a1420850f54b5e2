#include "robosync/swarm/thread_switches.hpp"

#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "robosync/swarm/measure.hpp"

namespace robosync::swarm {

namespace {

namespace fs = std::filesystem;

std::string first_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

int current_tid() noexcept { return static_cast<int>(::syscall(SYS_gettid)); }

std::vector<ThreadSwitches> thread_switches() {
  std::vector<ThreadSwitches> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/proc/self/task", ec)) {
    ThreadSwitches t;
    try {
      t.tid = std::stoi(entry.path().filename().string());
    } catch (const std::exception&) {
      continue;
    }
    t.name = first_line(entry.path() / "comm");
    t.waits_in = first_line(entry.path() / "wchan");
    std::ifstream status(entry.path() / "status");
    std::string line;
    bool seen = false;
    while (std::getline(status, line)) {
      std::istringstream words(line);
      std::string key;
      std::uint64_t value = 0;
      words >> key >> value;
      if (key == "voluntary_ctxt_switches:") {
        t.voluntary = value;
        seen = true;
      } else if (key == "nonvoluntary_ctxt_switches:") {
        t.involuntary = value;
      }
    }
    if (!seen) continue;  // the thread ended while we read it
    std::ifstream sched(entry.path() / "schedstat");
    std::uint64_t on_cpu_ns = 0;
    if (sched >> on_cpu_ns) t.cpu_s = static_cast<double>(on_cpu_ns) * 1e-9;
    out.push_back(std::move(t));
  }
  return out;
}

nlohmann::json thread_switches_json(const std::vector<ThreadSwitches>& before, const std::vector<ThreadSwitches>& after,
                                    double steps, int control_tid) {
  std::map<int, const ThreadSwitches*> then;
  for (const auto& t : before) then[t.tid] = &t;
  const double per = steps > 0 ? 1.0 / steps : 0.0;
  std::vector<std::pair<double, nlohmann::json>> rows;
  double wakeups = 0, preempted = 0;
  nlohmann::json control = nullptr;
  for (const auto& t : after) {
    const auto it = then.find(t.tid);
    const ThreadSwitches zero;
    const ThreadSwitches& b = it == then.end() ? zero : *it->second;
    const auto vol = static_cast<double>(t.voluntary - std::min(t.voluntary, b.voluntary));
    const auto inv = static_cast<double>(t.involuntary - std::min(t.involuntary, b.involuntary));
    wakeups += vol;
    preempted += inv;
    nlohmann::json row = {{"tid", t.tid},
                          {"name", t.name},
                          {"waits_in", t.waits_in},
                          {"control", t.tid == control_tid},
                          {"voluntary", vol},
                          {"involuntary", inv},
                          {"cpu_s", std::max(0.0, t.cpu_s - b.cpu_s)},
                          {"wakeups_per_step", finite_or_null(vol * per)},
                          {"switches_per_step", finite_or_null((vol + inv) * per)}};
    if (t.tid == control_tid) {
      control = {{"wakeups", finite_or_null(vol * per)}, {"preempted", finite_or_null(inv * per)},
                 {"total", finite_or_null((vol + inv) * per)}};
    }
    rows.emplace_back(vol + inv, std::move(row));
  }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  nlohmann::json threads = nlohmann::json::array();
  for (auto& r : rows) threads.push_back(std::move(r.second));
  return {{"steps", steps},
          {"per_step",
           {{"wakeups", finite_or_null(wakeups * per)}, {"preempted", finite_or_null(preempted * per)},
            {"total", finite_or_null((wakeups + preempted) * per)}}},
          {"control_per_step", control},
          {"threads", threads}};
}

}  // namespace robosync::swarm
