// Every input the swarm-loader fuzzer ever flagged (tests/fuzz/regressions/swarm_loader/) and
// every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fuzz/swarm_loader_check.hpp"

namespace robosync::swarm {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> inputs(const char* dir) {
  std::vector<fs::path> out;
  const fs::path d = fs::path(ROBOSYNC_SOURCE_DIR) / "tests/fuzz" / dir;
  if (fs::exists(d)) {
    for (const auto& e : fs::directory_iterator(d)) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SwarmLoaderFuzzRegressions, EveryPastFindingIsRefusedCleanlyOrLoads) {
  for (const auto& f : inputs("regressions/swarm_loader")) {
    SCOPED_TRACE(f.string());
    (void)fuzz::check_swarm_text(slurp(f));  // aborts on the property's violation
  }
}

TEST(SwarmLoaderFuzzRegressions, EverySeedOfTheCorpusIsAValidSwarmFile) {
  const auto seeds = inputs("corpus/swarm_loader");
  ASSERT_FALSE(seeds.empty());
  for (const auto& f : seeds) EXPECT_TRUE(fuzz::check_swarm_text(slurp(f))) << f;
}

}  // namespace
}  // namespace robosync::swarm
