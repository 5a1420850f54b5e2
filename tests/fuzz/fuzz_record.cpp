// libFuzzer target: agent records through the reader and the replaying transport
// (record_check.hpp says what must hold).
#include <cstddef>
#include <cstdint>

#include "record_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  robosync::fuzz::check_record(data, size);
  return 0;
}
