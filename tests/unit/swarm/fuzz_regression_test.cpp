// Every input the swarm-loader fuzzer ever flagged (tests/fuzz/regressions/swarm_loader/) and
// every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include "fuzz/replay.hpp"
#include "fuzz/swarm_loader_check.hpp"

namespace robosync::swarm {
namespace {

TEST(SwarmLoaderFuzzRegressions, EveryPastFindingIsRefusedCleanlyOrLoads) {
  for (const auto& f : fuzz::fuzz_inputs("regressions/swarm_loader")) {
    SCOPED_TRACE(f.string());
    (void)fuzz::check_swarm_text(fuzz::fuzz_input_text(f));  // aborts on the property's violation
  }
}

TEST(SwarmLoaderFuzzRegressions, EverySeedOfTheCorpusIsAValidSwarmFile) {
  const auto seeds = fuzz::fuzz_inputs("corpus/swarm_loader");
  ASSERT_FALSE(seeds.empty());
  for (const auto& f : seeds) EXPECT_TRUE(fuzz::check_swarm_text(fuzz::fuzz_input_text(f))) << f;
}

}  // namespace
}  // namespace robosync::swarm
