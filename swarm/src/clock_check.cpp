#include "robosync/swarm/clock_check.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

namespace robosync::swarm {

namespace {

double us(transport::TimeNs t) { return static_cast<double>(t) * 1e-3; }

/// "1.2 ms", "35 µs", "2.000 s": a duration at a readable scale.
std::string readable(transport::TimeNs t) {
  const double a = std::abs(static_cast<double>(t));
  if (a >= 1e9) return fmt::format("{:.3f} s", static_cast<double>(t) * 1e-9);
  if (a >= 1e6) return fmt::format("{:.3f} ms", static_cast<double>(t) * 1e-6);
  return fmt::format("{:.0f} µs", static_cast<double>(t) * 1e-3);
}

}  // namespace

ClockCheck::ClockCheck(const SwarmSpec& spec) : tolerance_(transport::from_seconds(spec.clock_tolerance_s())) {
  for (const auto& r : spec.robots) {
    order_.push_back(r.id);
    robots_.emplace(r.id, Robot{});
  }
}

void ClockCheck::probe_sent(std::uint64_t seq, transport::TimeNs t1) {
  if (!first_probe_) first_probe_ = t1;
  ++probes_;
  sent_[seq] = t1;
  while (sent_.size() > kRememberedProbes) sent_.erase(sent_.begin());
}

void ClockCheck::add(const std::vector<transport::ClockExchange>& exchanges, transport::TimeNs now) {
  for (const auto& e : exchanges) {
    const auto it = robots_.find(e.robot_id);
    const auto probe = sent_.find(e.seq);
    if (it == robots_.end() || probe == sent_.end() || probe->second != e.t1) {
      ++foreign_;
      continue;
    }
    Robot& r = it->second;
    if (r.incarnation != e.incarnation) {
      if (r.incarnation != 0) r = Robot{};  // a new process: its clock may be another host's
      r.incarnation = e.incarnation;
    }
    if (!r.filter.add(e)) continue;
    if (!r.first_answer_at) r.first_answer_at = now;
    if (r.filter.trusted()) {
      if (!r.trusted_at) r.trusted_at = now;
      r.max_abs_offset = std::max(r.max_abs_offset, std::abs(r.filter.offset()));
    }
    if (r.kept.size() < kKeptExchanges) {
      r.kept.push_back({transport::to_seconds(e.t4 - first_probe_.value_or(e.t1)), us(e.offset()), us(e.round_trip()),
                        us(e.t3 - e.t2)});
    }
  }
}

std::vector<std::string> ClockCheck::untrusted() const {
  std::vector<std::string> out;
  for (const auto& id : order_) {
    if (!robots_.at(id).filter.trusted()) out.push_back(id);
  }
  return out;
}

std::string ClockCheck::describe(const std::string& id, const Robot& r) const {
  const transport::TimeNs off = r.filter.offset();
  return fmt::format("{}'s clock is {} {} the coordinator's (± {}: round trip {}), beyond clock.tolerance {}", id,
                     readable(std::abs(off)), off >= 0 ? "ahead of" : "behind", readable(r.filter.round_trip() / 2),
                     readable(r.filter.round_trip()), readable(tolerance_));
}

std::vector<std::string> ClockCheck::refusals() const {
  std::vector<std::string> out;
  for (const auto& id : order_) {
    const Robot& r = robots_.at(id);
    if (r.filter.trusted() && r.filter.excess(tolerance_) > 0) {
      out.push_back(describe(id, r) +
                    ": synchronize the hosts' clocks with chrony or ptp4l (docs/hosts.md, \"Synchronizing the "
                    "hosts\"), or raise clock.tolerance in the swarm file");
    }
  }
  return out;
}

std::vector<std::string> ClockCheck::news(double t_s) {
  std::vector<std::string> out;
  for (const auto& id : order_) {
    Robot& r = robots_.at(id);
    if (!r.filter.trusted()) continue;
    const bool beyond = r.filter.excess(tolerance_) > 0;
    if (beyond == r.beyond) continue;
    r.beyond = beyond;
    if (beyond) {
      ++r.beyond_reports;
      out.push_back(fmt::format("t = {:.2f} s: {} (the agent keeps running: docs/hosts.md, \"Clock check\")", t_s,
                                describe(id, r)));
    } else {
      out.push_back(fmt::format("t = {:.2f} s: {}'s clock is back within clock.tolerance ({} off)", t_s, id,
                                readable(r.filter.offset())));
    }
  }
  return out;
}

nlohmann::json ClockCheck::swarm_json() const {
  double max_offset = 0.0;
  bool any = false;
  for (const auto& [id, r] : robots_) {
    if (!r.filter.trusted()) continue;
    any = true;
    max_offset = std::max(max_offset, us(r.max_abs_offset));
  }
  nlohmann::json j = {{"tolerance_us", us(tolerance_)}, {"probes_sent", probes_}, {"answers_dropped", foreign_}};
  j["max_clock_offset_us"] = any ? nlohmann::json(max_offset) : nlohmann::json(nullptr);
  return j;
}

nlohmann::json ClockCheck::robot_json(const std::string& id) const {
  const auto it = robots_.find(id);
  if (it == robots_.end()) return nullptr;
  const Robot& r = it->second;
  nlohmann::json j = {{"samples", r.filter.samples()}, {"rejected", r.filter.rejected()}};
  if (r.filter.trusted()) {
    j["offset_us"] = us(r.filter.offset());
    j["rtt_us"] = us(r.filter.round_trip());
    j["max_abs_offset_us"] = us(r.max_abs_offset);
    j["beyond_tolerance"] = r.filter.excess(tolerance_) > 0;
    j["beyond_tolerance_reports"] = r.beyond_reports;
  } else {
    j["offset_us"] = nullptr;
    j["rtt_us"] = nullptr;
  }
  if (r.trusted_at && r.first_answer_at) j["time_to_trusted_s"] = transport::to_seconds(*r.trusted_at - *r.first_answer_at);
  j["exchanges"] = r.kept;
  return j;
}

}  // namespace robosync::swarm
