// libFuzzer target: a participant's DDS Security files through robosync's own checks
// (security_files_check.hpp says what must hold).
#include <cstddef>
#include <cstdint>

#include "security_files_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  robosync::fuzz::check_security_files(data, size);
  return 0;
}
