// Every input the peer-sample fuzzer ever flagged (tests/fuzz/regressions/peer_samples/) and
// every seed of its corpus, replayed through the same property under the normal build.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "fuzz/peer_samples_check.hpp"

namespace robosync::agent {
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

void replay(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fuzz::check_peer_samples(bytes.data(), bytes.size());  // aborts on the property's violation
}

TEST(PeerSampleFuzzRegressions, EveryPastFindingAndSeedKeepsTheCommandFiniteAndBounded) {
  auto all = inputs("regressions/peer_samples");
  const auto seeds = inputs("corpus/peer_samples");
  ASSERT_FALSE(seeds.empty());
  all.insert(all.end(), seeds.begin(), seeds.end());
  for (const auto& f : all) {
    SCOPED_TRACE(f.string());
    replay(f);
  }
}

}  // namespace
}  // namespace robosync::agent
