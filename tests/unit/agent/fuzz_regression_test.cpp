// Every input the peer-sample fuzzer ever flagged (tests/fuzz/regressions/peer_samples/) and
// every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include "fuzz/peer_samples_check.hpp"
#include "fuzz/replay.hpp"

namespace robosync::agent {
namespace {

TEST(PeerSampleFuzzRegressions, EveryPastFindingAndSeedKeepsTheCommandFiniteAndBounded) {
  fuzz::replay_all("peer_samples", fuzz::check_peer_samples);
}

}  // namespace
}  // namespace robosync::agent
