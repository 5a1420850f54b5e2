// Every input the DDS Security files fuzzer ever flagged (tests/fuzz/regressions/security_files/)
// and every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include "fuzz/replay.hpp"
#include "fuzz/security_files_check.hpp"

namespace robosync::deploy {
namespace {

TEST(SecurityFilesFuzzRegressions, EveryPastFindingAndSeedIsAcceptedOrRefusedWithAReason) {
  fuzz::replay_all("security_files", fuzz::check_security_files);
}

}  // namespace
}  // namespace robosync::deploy
