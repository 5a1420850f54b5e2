// Recording keeps the control step real-time safe: once warmed up, a period of a swarm whose
// agent steps through a Recorder (and encodes its frame) allocates nothing.

#include <gtest/gtest.h>

#include "support/recording_swarm.hpp"
#include "support/allocation_counter.hpp"

namespace robosync::record {
namespace {

TEST(Recorder, AStepThroughTheRecorderAllocatesNothingOnceWarmedUp) {
  test::RecordingSwarm s;
  std::size_t bytes = 0;
  for (long k = 0; k < 500; ++k) bytes += s.period(k).size();
  const long before = robosync::testing::allocation_count();
  for (long k = 500; k < 3000; ++k) bytes += s.period(k).size();
  EXPECT_EQ(robosync::testing::allocation_count() - before, 0) << "allocations in 2500 recorded control periods";
  EXPECT_GT(bytes, 3000U * 50U);
  EXPECT_EQ(s.recorder->unencodable(), 0U);
}

}  // namespace
}  // namespace robosync::record
