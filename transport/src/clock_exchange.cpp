#include "robosync/transport/clock_exchange.hpp"

#include <cstdlib>
#include <stdexcept>

#include "robosync/transport/transport.hpp"

namespace robosync::transport {

ClockFilter::ClockFilter(std::size_t window) : window_(window) {
  if (window == 0) throw std::invalid_argument("clock filter: the window must hold at least one exchange");
  recent_.reserve(window);
}

bool ClockFilter::add(const ClockExchange& e) {
  if (e.round_trip() < 0 || e.t4 < e.t1 || e.t3 < e.t2) {
    ++rejected_;
    return false;
  }
  if (recent_.size() < window_) {
    recent_.push_back(e);
  } else {
    recent_[next_] = e;
  }
  next_ = (next_ + 1) % window_;
  ++samples_;
  return true;
}

const ClockExchange* ClockFilter::best() const noexcept {
  const ClockExchange* b = nullptr;
  for (const auto& e : recent_) {
    if (b == nullptr || e.round_trip() < b->round_trip()) b = &e;
  }
  return b;
}

TimeNs ClockFilter::offset() const noexcept {
  const auto* b = best();
  return b == nullptr ? 0 : b->offset();
}

TimeNs ClockFilter::round_trip() const noexcept {
  const auto* b = best();
  return b == nullptr ? 0 : b->round_trip();
}

TimeNs ClockFilter::excess(TimeNs tolerance) const noexcept {
  const auto* b = best();
  if (b == nullptr) return 0;
  return std::abs(b->offset()) - b->round_trip() / 2 - tolerance;
}

void ClockExchangeInbox::file(const char* robot_id, std::uint64_t incarnation, std::uint64_t seq, TimeNs t1, TimeNs t2,
                              TimeNs t3) {
  const Clock* c = clock();
  if (c == nullptr) return;
  const TimeNs t4 = c->now();  // first: the time spent below is not the answer's
  std::lock_guard lock(mutex_);
  done_.push_back({robot_id, incarnation, seq, t1, t2, t3, t4});
}

void ClockExchangeInbox::take(std::vector<ClockExchange>& out) {
  std::lock_guard lock(mutex_);
  out.insert(out.end(), done_.begin(), done_.end());
  done_.clear();
}

}  // namespace robosync::transport
