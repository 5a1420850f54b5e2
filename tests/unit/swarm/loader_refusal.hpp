#pragma once

// A refused swarm file and how it must be refused: shared by the loader's test files.

#include <gtest/gtest.h>

#include <string>

#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm::test_support {

struct BadCase {
  std::string name;
  std::string from, to;  // the edit applied to the test's valid text
  int line;
  std::string key;
  std::string reason;  // a substring of the reason
};

/// `text` with the first `from` replaced by `to`; a test failure when `from` is not in it (the
/// test's own text changed under it).
inline std::string edited(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// `text` (called bad.yaml) must be refused at c.line with c.key and a reason containing c.reason.
inline void expect_refused_as(const std::string& text, const BadCase& c) {
  try {
    (void)load_swarm_text(text, "bad.yaml");
    FAIL() << "accepted";
  } catch (const SwarmFileError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml:" + std::to_string(c.line) + ":"), std::string::npos) << e.what();
  }
}

}  // namespace robosync::swarm::test_support
