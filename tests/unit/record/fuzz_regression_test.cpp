// Every input the record fuzzer ever flagged (tests/fuzz/regressions/record/) and every seed of
// its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include "fuzz/record_check.hpp"
#include "fuzz/replay.hpp"

namespace robosync::record {
namespace {

TEST(RecordFuzzRegressions, EveryPastFindingAndSeedIsRefusedOrReadToAStatedEnd) {
  fuzz::replay_all("record", fuzz::check_record);
}

}  // namespace
}  // namespace robosync::record
