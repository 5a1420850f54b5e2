// Every input the peer-sample fuzzer ever flagged (tests/fuzz/regressions/peer_samples/) and
// every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include "fuzz/peer_samples_check.hpp"
#include "fuzz/replay.hpp"

namespace robosync::agent {
namespace {

TEST(PeerSampleFuzzRegressions, EveryPastFindingAndSeedKeepsTheCommandFiniteAndBounded) {
  const auto all = fuzz::regressions_and_seeds("peer_samples");
  ASSERT_FALSE(all.empty());
  for (const auto& f : all) {
    SCOPED_TRACE(f.string());
    fuzz::replay(f, fuzz::check_peer_samples);
  }
}

}  // namespace
}  // namespace robosync::agent
