#include "robosync/transport/clock_exchange.hpp"

#include <cstdlib>
#include <stdexcept>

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

}  // namespace robosync::transport
