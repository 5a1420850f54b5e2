#pragma once

// Small measurement helpers shared by the benchmark commands (`robosync latency`, `robosync
// scale`, `robosync sweep`): a latency distribution's summary and process CPU time. Times are CLOCK_MONOTONIC
// (robosync/agent/realtime.hpp: steady_now, sleep_until).

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

namespace robosync::swarm {

/// A figure for summary.json: JSON has no NaN, so a missing figure is null.
inline nlohmann::json finite_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
/// The number at key `k` of a run's JSON; NaN when absent or not a number (a failed run).
inline double number_at(const nlohmann::json& j, const char* k) {
  return j.contains(k) && j[k].is_number() ? j[k].get<double>() : NAN;
}
/// The number at `j[a][b]`; NaN when either is absent or it is not a number.
inline double number_at(const nlohmann::json& j, const char* a, const char* b) {
  return j.contains(a) && j[a].is_object() ? number_at(j[a], b) : NAN;
}

/// The median (upper middle) of the finite values; NaN when there is none.
inline double median_of(std::vector<double> xs) {
  std::erase_if(xs, [](double x) { return !std::isfinite(x); });
  if (xs.empty()) return NAN;
  std::sort(xs.begin(), xs.end());
  return xs[xs.size() / 2];
}

/// A run's {"p50", "p99", "max", "count"} of a sample in ns, in µs (robosync-agent's JSON and
/// `robosync replay`'s): nearest-rank below (nth_element, so `ns` is reordered); nulls when empty.
inline nlohmann::json distribution_us(std::vector<double>& ns) {
  if (ns.empty()) return {{"p50", nullptr}, {"p99", nullptr}, {"max", nullptr}, {"count", 0}};
  auto percentile = [&](double p) {
    const auto k = static_cast<std::size_t>(std::clamp(p * static_cast<double>(ns.size() - 1), 0.0, static_cast<double>(ns.size() - 1)));
    std::nth_element(ns.begin(), ns.begin() + static_cast<std::ptrdiff_t>(k), ns.end());
    return ns[k];
  };
  const double mx = *std::max_element(ns.begin(), ns.end());
  return {{"p50", percentile(0.50) / 1e3}, {"p99", percentile(0.99) / 1e3}, {"max", mx / 1e3}, {"count", ns.size()}};
}

/// min / p50 / p99 / p99.9 / max of a sample, in the sample's unit scaled by `scale`.
struct Distribution {
  double min = NAN, p50 = NAN, p99 = NAN, p99_9 = NAN, max = NAN;
  std::size_t count = 0;

  /// Nearest-rank percentiles (sorts `v`). An empty sample gives NaN everywhere.
  template <class T>
  static Distribution of(std::vector<T>& v, double scale = 1.0) {
    Distribution d;
    d.count = v.size();
    if (v.empty()) return d;
    std::sort(v.begin(), v.end());
    auto at = [&](double p) {
      const auto k = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size()))) ;
      return static_cast<double>(v[std::clamp<std::size_t>(k == 0 ? 0 : k - 1, 0, v.size() - 1)]) * scale;
    };
    d.min = static_cast<double>(v.front()) * scale;
    d.p50 = at(50.0);
    d.p99 = at(99.0);
    d.p99_9 = at(99.9);
    d.max = static_cast<double>(v.back()) * scale;
    return d;
  }

  /// {"min", "p50", "p99", "p99_9", "max", "count"}; NaN becomes null (JSON has no NaN).
  [[nodiscard]] nlohmann::json to_json() const {
    auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
    return {{"min", num(min)}, {"p50", num(p50)}, {"p99", num(p99)}, {"p99_9", num(p99_9)}, {"max", num(max)},
            {"count", count}};
  }
};

/// User + system CPU seconds of this process so far.
inline double process_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
}

}  // namespace robosync::swarm
