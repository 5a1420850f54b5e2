#include "robosync/lab/experiments/scara_deadband.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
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
  // Same run, same everything, only DBW differs. 2e-3 is inside the range of our chattering on
  // both readings, the step and the quintic (docs/scara-sliding-mode.md).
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

double max_error_during_move(const ScaraRun& run, int link, double move_time) {
  double m = 0.0;
  for (std::size_t k = 0; k < run.t.size() && run.t[k] <= move_time; ++k) m = std::max(m, std::abs(run.e[link][k]));
  return m;
}

TEST(ScaraDeadband, TheStepRunHasAReachingPhaseBeforeItsFirstCrossingAndTheHandOver) {
  const ScaraDeadbandOptions o;  // the seed's reading: a set point from rest
  ASSERT_EQ(o.reference, ScaraReference::Step);

  const ScaraRun run = run_scara_move(o, 5e-4);

  ASSERT_FALSE(run.diverged);
  for (int i = 0; i < 2; ++i) {
    // Off the line at t = 0: e(0) = θ_0 − θ_f, ė(0) = 0.
    EXPECT_DOUBLE_EQ(run.e[i][0], o.start[i] - o.target[i]) << "link " << i + 1;
    EXPECT_GT(run.link[i].first_crossing, 0.0) << "link " << i + 1;
    EXPECT_LT(run.link[i].n1, static_cast<long>(run.t.size()) - 1) << "link " << i + 1;
  }
  // Link 2 stays on proportional control until |s_1| < ε, which takes the reaching phase.
  EXPECT_GT(run.handover_time, 0.0);
  const auto k = static_cast<std::size_t>(std::lround(run.handover_time / o.control_period));
  ASSERT_LT(k, run.t.size());
  EXPECT_LT(std::abs(o.controller.c[0] * run.e[0][k] + run.ed[0][k]), o.controller.epsilon);
  EXPECT_GE(std::abs(o.controller.c[0] * run.e[0][k - 1] + run.ed[0][k - 1]), o.controller.epsilon);
}

TEST(ScaraDeadband, TheQuinticStartsOnItsLineUnlessTheArmStartsOffIt) {
  ScaraDeadbandOptions o;
  o.reference = ScaraReference::Quintic;

  const ScaraRun on = run_scara_move(o, 5e-4);
  o.start_offset = {-0.1, -0.05};
  const ScaraRun off = run_scara_move(o, 5e-4);

  EXPECT_EQ(on.handover_time, 0.0);  // s_1(0) = 0: the hierarchy never acts
  EXPECT_GT(off.handover_time, 0.0);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(on.e[i][0], 0.0) << "link " << i + 1;
    EXPECT_DOUBLE_EQ(off.e[i][0], o.start_offset[i]) << "link " << i + 1;
    EXPECT_GT(off.link[i].first_crossing, on.link[i].first_crossing) << "link " << i + 1;
  }
}

TEST(ScaraDeadband, TheFeedForwardChoicesSetTheSignsAndSwitchesTheirDerivationNeeds) {
  const control::SlidingModeOptions c;

  const auto table2 = with_feed_forward(c, ScaraFeedForward::Table2);
  const auto model = with_feed_forward(c, ScaraFeedForward::Model);
  const auto none = with_feed_forward(table2, ScaraFeedForward::None);

  EXPECT_EQ(table2.feed_forward_switch, control::FeedForwardSwitch::Reference);
  EXPECT_EQ(model.feed_forward_switch, control::FeedForwardSwitch::Constant);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(table2.beta[i], 0.0);
    EXPECT_LT(table2.gamma[i], 0.0);
    EXPECT_DOUBLE_EQ(model.beta[i], c.friction[i] / c.input_gain[i]);
    EXPECT_DOUBLE_EQ(model.gamma[i], c.inertia[i] / c.input_gain[i]);
    EXPECT_EQ(none.beta[i], 0.0);
    EXPECT_EQ(none.gamma[i], 0.0);
  }
  EXPECT_NO_THROW(control::validate(table2));
  EXPECT_NO_THROW(control::validate(model));
}

TEST(ScaraDeadband, TheModelFeedForwardLowersTheTrackingErrorOfTheQuinticMove) {
  ScaraDeadbandOptions o;
  o.reference = ScaraReference::Quintic;
  o.feed_forward = ScaraFeedForward::None;
  const ScaraRun without = run_scara_move(o, 5e-4);
  o.feed_forward = ScaraFeedForward::Model;
  const ScaraRun with = run_scara_move(o, 5e-4);

  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(max_error_during_move(with, i, o.move_time), max_error_during_move(without, i, o.move_time)) << "link " << i + 1;
  }
}

TEST(ScaraDeadband, FeedForwardChangesNothingOnAStepWhoseReferenceDoesNotMove) {
  ScaraDeadbandOptions o;  // step: θ̇_d = θ̈_d = 0
  o.feed_forward = ScaraFeedForward::None;
  const ScaraRun without = run_scara_move(o, 5e-2);
  o.feed_forward = ScaraFeedForward::Model;
  const ScaraRun with = run_scara_move(o, 5e-2);

  for (int i = 0; i < 2; ++i) EXPECT_EQ(with.e[i], without.e[i]) << "link " << i + 1;
}

TEST(ScaraDeadband, ReadingDbwAsTheFullWidthHalvesTheBandTheControllerCompares) {
  ScaraDeadbandOptions o;
  const ScaraRun half = run_scara_move(o, 5e-3);
  o.dbw_is_full_width = true;
  const ScaraRun full = run_scara_move(o, 1e-2);
  const ScaraRun full_same_number = run_scara_move(o, 5e-3);

  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(full.e[i], half.e[i]) << "link " << i + 1;
    EXPECT_NE(full_same_number.e[i], half.e[i]) << "link " << i + 1;
  }
}

TEST(ScaraDeadband, TheSensitivityTableHasOneRowPerReadingWithRPerLinkAndTheJTwoTrend) {
  ScaraDeadbandOptions o;
  o.widths = {5e-4, 5e-3, 5e-2};

  const ScaraDeadbandResult r = run_scara_deadband(o);

  std::set<std::string> names;
  for (const auto& row : r.sensitivity) names.insert(row.name);
  EXPECT_EQ(names, (std::set<std::string>{"step", "quintic", "quintic_offset_start", "quintic_feed_forward_table2",
                                          "quintic_feed_forward_model", "step_swap_m1", "step_epsilon_low",
                                          "step_epsilon_high", "step_dbw_full_width"}));
  ASSERT_FALSE(r.sensitivity.empty());
  const SensitivityRow& step = r.sensitivity.front();
  ASSERT_EQ(step.name, "step");
  for (int i = 0; i < 2; ++i) {
    // The default options are the seed's reading, so its row repeats the headline figures.
    EXPECT_EQ(step.chattering_reduction[i], r.chattering_reduction[i]) << "link " << i + 1;
    EXPECT_EQ(step.j2_ratio[i], r.j2_ratio[i]) << "link " << i + 1;
    // The trend is Spearman's ρ of J2 over the three widths: 1 − 6 Σd² / (n (n² − 1)).
    std::vector<double> j2;
    for (const auto& run : r.runs) j2.push_back(run.link[i].j2);
    double d2 = 0.0;
    for (std::size_t a = 0; a < 3; ++a) {
      int rank = 0;
      for (std::size_t b = 0; b < 3; ++b) rank += j2[b] < j2[a] ? 1 : 0;
      d2 += (rank - static_cast<double>(a)) * (rank - static_cast<double>(a));
    }
    EXPECT_DOUBLE_EQ(step.j2_trend[i], 1.0 - 6.0 * d2 / 24.0) << "link " << i + 1;
  }
  for (const auto& row : r.sensitivity) {
    EXPECT_FALSE(row.diverged) << row.name;
    for (int i = 0; i < 2; ++i) EXPECT_TRUE(std::isfinite(row.chattering_reduction[i])) << row.name << " link " << i + 1;
  }

  const auto dir = std::filesystem::temp_directory_path() / ("robosync-scara-sens-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  write_scara_deadband(r, dir, false);
  std::ifstream in(dir / "summary.json");
  const auto s = nlohmann::json::parse(in);
  ASSERT_EQ(s["sensitivity"].size(), r.sensitivity.size());
  for (const auto& row : s["sensitivity"]) {
    for (const char* key : {"chattering_reduction", "j2_ratio", "j2_trend", "first_crossing"}) {
      for (const char* link : {"link1", "link2"}) {
        EXPECT_TRUE(row[key].contains(link)) << row["name"] << " " << key << " " << link;
      }
    }
    EXPECT_TRUE(row["chattering_reduction"]["link1"].is_number()) << row["name"];
    EXPECT_TRUE(row["options"].contains("reference"));
    EXPECT_TRUE(row["options"].contains("feed_forward"));
  }
  EXPECT_EQ(s["move"]["type"], "step");
  EXPECT_TRUE(s["chattering_reduction"]["link1"].is_number());
  std::ifstream csv(dir / "sensitivity.csv");
  std::string line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, static_cast<int>(r.sensitivity.size()) + 1);
  std::filesystem::remove_all(dir);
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
