#pragma once

// The fuzz targets' regression tests (tests/unit/*/fuzz_regression_test.cpp): every input a
// target ever flagged (tests/fuzz/regressions/<target>/) and every seed of its corpus
// (tests/fuzz/corpus/<target>/), read from the source tree and fed to the target's property
// under the normal build.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace robosync::fuzz {

/// The files of tests/fuzz/`dir`, sorted; none when it does not exist.
inline std::vector<std::filesystem::path> fuzz_inputs(const std::string& dir) {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path d = std::filesystem::path(ROBOSYNC_SOURCE_DIR) / "tests/fuzz" / dir;
  if (std::filesystem::exists(d)) {
    for (const auto& e : std::filesystem::directory_iterator(d)) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

inline std::string fuzz_input_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The past findings of `target`, then its seeds.
inline std::vector<std::filesystem::path> regressions_and_seeds(const std::string& target) {
  auto all = fuzz_inputs("regressions/" + target);
  const auto seeds = fuzz_inputs("corpus/" + target);
  all.insert(all.end(), seeds.begin(), seeds.end());
  return all;
}

/// Feeds the bytes of `f` to `check(data, size)`, which aborts on the property's violation.
template <class Check>
void replay(const std::filesystem::path& f, Check check) {
  const std::string bytes = fuzz_input_text(f);
  check(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

/// A regression test's body: every past finding and every seed of `target` through `check`,
/// each named in the failure it causes.
template <class Check>
void replay_all(const std::string& target, Check check) {
  const auto all = regressions_and_seeds(target);
  ASSERT_FALSE(all.empty()) << "no seeds in tests/fuzz/corpus/" << target;
  for (const auto& f : all) {
    SCOPED_TRACE(f.string());
    replay(f, check);
  }
}

}  // namespace robosync::fuzz
