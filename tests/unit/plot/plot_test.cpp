#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "robosync/plot/plot.hpp"

namespace robosync::plot {
namespace {

TEST(Plot, WritesAPngAndTheScriptThatMadeIt) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot-nox is not installed (scripts/setup.sh installs it)";
  const auto dir = std::filesystem::temp_directory_path() / ("robosync-plot-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  Series s{"x squared", {1, 2, 3, 4}, {1, 4, 9, 16}, "linespoints"};
  Series gap{"with a NaN", {1, 2, 3}, {2, std::nan(""), 5}, "lines"};

  write_png({Panel{"test \"quoted\" title", "x", "y", false, true, {s, gap}}, Panel{"second", "x", "y", true, false, {s}}},
            dir / "fig.png");

  std::ifstream png(dir / "fig.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_TRUE(std::filesystem::exists(dir / "fig.gp"));
  EXPECT_GT(std::filesystem::file_size(dir / "fig.png"), 1000U);
}

TEST(Plot, RefusesMismatchedSeries) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot-nox is not installed";
  Series bad{"bad", {1, 2}, {1}, "lines"};
  EXPECT_THROW(write_png({Panel{"t", "x", "y", false, false, {bad}}}, std::filesystem::temp_directory_path() / "bad.png"),
               std::invalid_argument);
}

}  // namespace
}  // namespace robosync::plot
