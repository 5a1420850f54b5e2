#include "robosync/transport/messages.hpp"

#include <cmath>

namespace robosync::transport {

TimeNs from_seconds(double s) noexcept { return static_cast<TimeNs>(std::llround(s * 1e9)); }

}  // namespace robosync::transport
