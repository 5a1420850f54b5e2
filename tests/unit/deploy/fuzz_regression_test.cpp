// Every input the DDS Security files fuzzer ever flagged (tests/fuzz/regressions/security_files/)
// and every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include "fuzz/replay.hpp"
#include "fuzz/security_files_check.hpp"

namespace robosync::deploy {
namespace {

TEST(SecurityFilesFuzzRegressions, EveryPastFindingAndSeedIsAcceptedOrRefusedWithAReason) {
  const auto all = fuzz::regressions_and_seeds("security_files");
  ASSERT_FALSE(all.empty());
  for (const auto& f : all) {
    SCOPED_TRACE(f.string());
    fuzz::replay(f, fuzz::check_security_files);
  }
}

}  // namespace
}  // namespace robosync::deploy
