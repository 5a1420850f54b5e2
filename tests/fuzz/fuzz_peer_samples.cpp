// libFuzzer target: peer state samples through the validator, the DDS receive bookkeeping
// (PeerSlots) and an agent's control step (peer_samples_check.hpp says what must hold).
#include <cstddef>
#include <cstdint>

#include "peer_samples_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  robosync::fuzz::check_peer_samples(data, size);
  return 0;
}
