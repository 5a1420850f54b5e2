#pragma once

// Seed C reproduction (`robosync experiment redundant-nullspace`): optimal torque control of the
// 3-DOF horizontal arm along the seed's line, without (simulation 1) and with (simulation 2)
// null-space damping. docs/redundant-arm.md reports the results against the seed.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "robosync/plants/planar_arm.hpp"

namespace robosync::lab::experiments {

/// A named set of arm parameters (the seed gives none; see docs/redundant-arm.md).
struct ArmPreset {
  std::string name;
  std::string description;
  std::vector<plants::PlanarLink> links;  ///< horizontal plane, no friction
};

/// "seed" (make_seed_c_redundant_arm) first, then the alternatives of the sensitivity study.
[[nodiscard]] const std::vector<ArmPreset>& arm_presets();
/// Throws std::invalid_argument listing the known names when `name` is not one of them.
[[nodiscard]] const ArmPreset& arm_preset(const std::string& name);

struct RedundantNullspaceOptions {
  std::filesystem::path out_dir;  ///< CSVs, PNGs and summary.json go here; empty: write nothing
  bool plots = true;              ///< render the PNGs (needs gnuplot; skipped with a warning otherwise)
  std::string arm = "seed";       ///< an arm_presets() name
  double duration_s = 1.0;        ///< the 0.7 s move, then 0.3 s holding the goal
  double control_period_s = 1e-3;
  int substeps = 10;              ///< RK4 steps per control period
  /// Initial joint angles; nullopt: on the line's start point by the rule of initial_configuration().
  std::optional<Eigen::VectorXd> q0;
  /// Called about every 10 % of each run with (simulation name, t, duration).
  std::function<void(const std::string&, double, double)> progress;
};

/// What one simulation measured.
struct NullspaceRunSummary {
  std::string name;                 ///< "sim1" or "sim2"
  bool null_space_damping = false;
  long steps = 0;                   ///< control steps taken
  double ks_max = 0.0;              ///< max K_s over the run [J]
  double ks_final = 0.0;            ///< K_s at the last control step [J]
  double ks_at_move_end = 0.0;      ///< K_s at the end of the 0.7 s move [J]
  double saturated_fraction = 0.0;  ///< share of control steps with any joint at its torque limit
  double max_position_error_m = 0.0;
  double final_position_error_m = 0.0;
  Eigen::VectorXd max_abs_tau;      ///< per joint [N m]
  Eigen::VectorXd saturated_fraction_per_joint;
  std::vector<double> q3_sign_changes_s;  ///< instants where the last joint's angle crosses zero
  double kn_active_fraction = 0.0;        ///< share of steps with k_n > 0
  double damping_active_fraction = 0.0;   ///< share of steps where the damped pseudo-inverse acted
  double min_sigma_ratio = 0.0;           ///< min σ_min/σ_max of Γ over the run
  bool diverged = false;                  ///< the state went non-finite; the run stopped there
  double diverged_at_s = 0.0;
};

struct RedundantNullspaceResult {
  std::string arm;
  Eigen::VectorXd q0;
  NullspaceRunSummary sim1;
  NullspaceRunSummary sim2;
};

/// The initial configuration: the end effector on `x` at rest. Of the arm's one-parameter family
/// of solutions (the orientation φ of the last link), the one of largest kinematic manipulability
/// √det(J Jᵀ); of its two mirror images about the base–x axis, the one with the last joint's angle
/// q_n < 0 (the seed's joint 3 starts negative). Throws std::invalid_argument when x is out of reach.
[[nodiscard]] Eigen::VectorXd initial_configuration(const plants::PlanarArm& arm, const Eigen::Vector2d& x);

/// Runs both simulations and, when out_dir is set, writes sim1.csv, sim2.csv, the PNGs and
/// summary.json. Deterministic: the same options give identical files.
RedundantNullspaceResult run_redundant_nullspace(const RedundantNullspaceOptions& options);

}  // namespace robosync::lab::experiments
