#include "robosync/lab/experiments/scara_deadband.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "robosync/plot/plot.hpp"

namespace robosync::lab::experiments {

using namespace plot;
namespace {

TEST(ScaraDeadband, TheClosedLoopReachesTheTargetWithinTwoPercentOnBothLinks) {
  const ScaraDeadbandOptions o;  // the seed's move: full model (1)+(2), 1 ms, RK4

  for (const double width : {0.0, 5e-4, 5e-2}) {
    const ScaraRun run = run_scara_move(o, width);

    ASSERT_FALSE(run.diverged) << "DBW " << width;
    for (int i = 0; i < 2; ++i) {
      const double band = 0.02 * std::abs(o.target[i] - o.start[i]);
      EXPECT_GT(run.link[i].n2, 0) << "link " << i + 1 << " never within 2 %, DBW " << width;
      EXPECT_LE(std::abs(run.link[i].final_error), band) << "link " << i + 1 << ", DBW " << width;
      EXPECT_LE(run.link[i].max_error_after_settle, band) << "link " << i + 1 << " left the band, DBW " << width;
    }
    EXPECT_GE(run.handover_time, 0.0);
  }
}

TEST(ScaraDeadband, ADeadBandLowersTheChatteringOfTheSameRun) {
  // Same move, same everything, only DBW differs. 2e-3 is inside the range where our chattering
  // lives (docs/scara-sliding-mode.md: wider bands let the state wander and J1 rises again).
  const ScaraDeadbandOptions o;

  const ScaraRun without = run_scara_move(o, 0.0);
  const ScaraRun with = run_scara_move(o, 2e-3);

  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(with.link[i].j1, without.link[i].j1) << "link " << i + 1;
    EXPECT_GT(with.link[i].dead_band_fraction, 0.0) << "link " << i + 1;
    EXPECT_EQ(without.link[i].dead_band_fraction, 0.0) << "link " << i + 1;
  }
}

TEST(ScaraDeadband, TheNumbersAreDeterministic) {
  ScaraDeadbandOptions o;
  o.widths = {5e-4, 5e-2};

  const ScaraDeadbandResult a = run_scara_deadband(o);
  const ScaraDeadbandResult b = run_scara_deadband(o);

  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t k = 0; k < a.runs.size(); ++k) {
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(a.runs[k].link[i].j1, b.runs[k].link[i].j1);
      EXPECT_EQ(a.runs[k].link[i].j2, b.runs[k].link[i].j2);
      EXPECT_EQ(a.runs[k].e[i], b.runs[k].e[i]);
    }
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(a.chattering_reduction[i], b.chattering_reduction[i]);
    EXPECT_EQ(a.j2_ratio[i], b.j2_ratio[i]);
    EXPECT_TRUE(std::isfinite(a.chattering_reduction[i]));
    EXPECT_TRUE(std::isfinite(a.j2_ratio[i]));
  }
}

TEST(ScaraDeadband, JOneAndJTwoFollowTheSeedsDefinitions) {
  ScaraDeadbandOptions o;
  const ScaraRun run = run_scara_move(o, 0.0);
  const auto n = static_cast<long>(run.t.size());

  for (int i = 0; i < 2; ++i) {
    const auto& m = run.link[i];
    // J2 (10): mean of e² over the samples from the first one within 2 % of the target.
    const auto k2 = static_cast<std::size_t>(n - m.n2);
    double e2 = 0.0;
    for (std::size_t k = k2; k < run.t.size(); ++k) e2 += run.e[i][k] * run.e[i][k];
    EXPECT_NEAR(m.j2, e2 / static_cast<double>(m.n2), 1e-18);
    EXPECT_DOUBLE_EQ(m.settled_at, run.t[k2]);
    // J1 (9) counts from the first crossing to the end: the sample before it is on the other side.
    const auto k1 = static_cast<std::size_t>(n - m.n1);
    ASSERT_GT(k1, 0U);
    const double c = o.controller.c[i];
    const double before = c * run.e[i][k1 - 1] + run.ed[i][k1 - 1];
    const double at = c * run.e[i][k1] + run.ed[i][k1];
    EXPECT_TRUE(at == 0.0 || (at > 0.0) != (before > 0.0)) << "link " << i + 1;
    EXPECT_GE(m.j1, 0.0);
  }
}

TEST(ScaraDeadband, BadOptionsAreRefusedWithWhatIsWrong) {
  ScaraDeadbandOptions o;
  o.widths = {-1e-3};
  EXPECT_THROW((void)run_scara_deadband(o), std::invalid_argument);
  o = {};
  o.duration = 0.5;  // shorter than the move
  try {
    (void)run_scara_move(o, 0.0);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("duration = 0.5 s must be finite and >= move_time = 1 s"), std::string::npos)
        << e.what();
  }
}

TEST(ScaraDeadband, WritesTheTableTheSummaryAndTheFigures) {
  ScaraDeadbandOptions o;
  o.widths = {0.0, 5e-4, 5e-2};
  const auto dir = std::filesystem::temp_directory_path() / ("robosync-scara-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);

  write_scara_deadband(run_scara_deadband(o), dir, true);

  std::ifstream table(dir / "table.csv");
  std::string line;
  int rows = 0;
  while (std::getline(table, line)) ++rows;
  EXPECT_EQ(rows, 4);  // header + one row per width
  std::ifstream in(dir / "summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_TRUE(s["chattering_reduction"]["link1"].is_number());
  EXPECT_TRUE(s["chattering_reduction"]["link2"].is_number());
  EXPECT_TRUE(s["j2_ratio"]["link1"].is_number());
  EXPECT_TRUE(s["j2_ratio"]["link2"].is_number());
  EXPECT_EQ(s["table"].size(), 3U);
  if (gnuplot_available()) {
    EXPECT_GT(std::filesystem::file_size(dir / "fig3_j1_j2.png"), 1000U);
    EXPECT_GT(std::filesystem::file_size(dir / "fig4_phase.png"), 1000U);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace robosync::lab::experiments
