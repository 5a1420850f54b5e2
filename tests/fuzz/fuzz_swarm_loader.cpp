// libFuzzer target: the swarm YAML loader. Its promise (swarm_spec.hpp): any text either loads
// or is refused with a SwarmFileError; nothing else escapes, nothing crashes. A file it accepts
// can be built (plants, controllers, coupling graph, trajectory) and its trajectory survives
// the coordinator's round trip through YAML.
#include <cstddef>
#include <cstdint>
#include <string>

#include "swarm_loader_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  robosync::fuzz::check_swarm_text(std::string(reinterpret_cast<const char*>(data), size));
  return 0;
}
