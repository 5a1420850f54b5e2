// The seed C experiment as a library: initial configuration, the two simulations' outcome, the
// files it writes and their determinism.

#include "robosync/lab/experiments/redundant_nullspace.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "robosync/plot/plot.hpp"

namespace robosync::lab::experiments {

using namespace plot;
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(RedundantNullspace, InitialConfigurationPutsTheEndEffectorOnTheLineStartWithTheLastJointNegative) {
  for (const ArmPreset& preset : arm_presets()) {
    const plants::PlanarArm arm(preset.links, plants::Plane::Horizontal);
    const Eigen::VectorXd q0 = initial_configuration(arm, Eigen::Vector2d(0.4, 0.3));
    EXPECT_LT((arm.end_effector(q0) - Eigen::Vector2d(0.4, 0.3)).norm(), 1e-12) << preset.name;
    EXPECT_LT(q0[2], 0.0) << preset.name;
  }
  const plants::PlanarArm seed = plants::make_seed_c_redundant_arm();
  EXPECT_THROW((void)initial_configuration(seed, Eigen::Vector2d(0.8, 0.0)), std::invalid_argument);
}

TEST(RedundantNullspace, NullSpaceDampingHoldsTheEnergyAndTracksWithoutSaturationWhereTheOptimalTorqueAloneLetsItGrow) {
  RedundantNullspaceOptions o;  // the seed's run, no files
  const RedundantNullspaceResult r = run_redundant_nullspace(o);

  EXPECT_FALSE(r.sim2.diverged);
  EXPECT_EQ(r.sim2.saturated_fraction, 0.0);
  EXPECT_LE(r.sim2.ks_max, 2.0) << "K_s stays under Ks1";
  EXPECT_LT(r.sim2.max_position_error_m, 1e-4);
  EXPECT_GT(r.sim2.kn_active_fraction, 0.0) << "the damping had to act";
  EXPECT_GT(r.sim1.ks_max, 2.0) << "without it K_s leaves the band";
  EXPECT_GT(r.sim1.ks_final, r.sim1.ks_at_move_end);
  EXPECT_EQ(r.sim1.steps, 1001);
}

TEST(RedundantNullspace, WritesTheSummaryKeysAndFilesAndTheSameOptionsGiveTheSameFiles) {
  const fs::path base = fs::temp_directory_path() / ("robosync-rn-" + std::to_string(::getpid()));
  fs::remove_all(base);
  RedundantNullspaceOptions o;
  o.duration_s = 0.3;
  o.plots = gnuplot_available();
  o.out_dir = base / "a";
  (void)run_redundant_nullspace(o);
  o.out_dir = base / "b";
  o.plots = false;
  (void)run_redundant_nullspace(o);

  std::ifstream in(base / "a" / "summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  for (const char* sim : {"sim1", "sim2"}) {
    ASSERT_TRUE(s.contains(sim)) << sim;
    for (const char* key : {"ks_max", "ks_final", "saturated_fraction", "max_position_error_m"}) {
      ASSERT_TRUE(s[sim].contains(key)) << sim << "." << key;
      EXPECT_TRUE(s[sim][key].is_number()) << sim << "." << key;
    }
  }
  EXPECT_EQ(s["sim1"]["null_space_damping"], false);
  EXPECT_EQ(s["sim2"]["null_space_damping"], true);
  for (const char* f : {"summary.json", "sim1.csv", "sim2.csv"}) {
    EXPECT_EQ(slurp(base / "a" / f), slurp(base / "b" / f)) << f << " differs between identical runs";
  }
  if (gnuplot_available()) {
    for (const char* sim : {"sim1", "sim2"}) {
      for (const char* fig : {"_arm.png", "_torques.png", "_energy_error.png"}) {
        EXPECT_GT(fs::file_size(base / "a" / (std::string(sim) + fig)), 1000U) << sim << fig;
      }
    }
  }
  fs::remove_all(base);
}

TEST(RedundantNullspace, UnknownArmIsRefusedListingTheKnownOnes) {
  RedundantNullspaceOptions o;
  o.arm = "octopus";
  try {
    (void)run_redundant_nullspace(o);
    ADD_FAILURE() << "accepted an unknown arm";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown arm 'octopus'; known arms: seed, light-distal"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace robosync::lab::experiments
