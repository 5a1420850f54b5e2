#pragma once

#include <filesystem>
#include <vector>

#include "robosync/control/sliding_mode.hpp"

namespace robosync::lab::experiments {

/// Seed B's dead-band study (`robosync experiment scara-deadband`): one seed-B SCARA
/// (make_seed_b_scara(), the full model (1)+(2)) under SlidingModeController on a point-to-point
/// move, once per dead-band width. docs/scara-sliding-mode.md gives the reasons for the defaults.
struct ScaraDeadbandOptions {
  control::SlidingModeOptions controller;  ///< its dead_band_width is replaced by each swept width
  control::Vector2 start{0.0, 0.0};        ///< rad; the arm starts here at rest
  control::Vector2 target{1.0, 0.5};       ///< rad; quintic rest-to-rest move from start
  double move_time = 1.0;                  ///< s
  double duration = 3.0;                   ///< s, the run (move + hold)
  double control_period = 1e-3;            ///< s (the seed: 1 ms)
  int substeps = 1;                        ///< RK4 steps per period (the seed: one RK4 step)
  double settle_band = 0.02;               ///< J2 starts once |θ − θ_f| ≤ settle_band·|θ_f − θ_0|
  /// Not the seed's J1: count D only once the move is over too (separates the chattering at rest
  /// from the tracking transient; a sensitivity check, docs/scara-sliding-mode.md).
  bool j1_after_move = false;
  std::vector<double> widths = default_widths();  ///< DBW values, the same on both links

  [[nodiscard]] static std::vector<double> default_widths();
};

/// J1 (9), J2 (10) and what they were computed over, for one link.
struct LinkMetrics {
  double j1 = 0.0;            ///< variance of D from the first crossing of s = 0 to the end
  double j2 = 0.0;            ///< mean of e² from the first entry into the settle band to the end
  long n1 = 0;                ///< N1 (0: the state never crossed the line; j1 is NaN)
  long n2 = 0;                ///< N2 (0: never within the band; j2 is NaN)
  double first_crossing = 0.0;  ///< s
  double settled_at = 0.0;      ///< s
  double final_error = 0.0;     ///< θ − θ_f at the end [rad]
  double max_error_after_settle = 0.0;  ///< max |θ − θ_f| after settled_at [rad]
  double dead_band_fraction = 0.0;      ///< share of the N1 samples with D < DBW
};

struct ScaraRun {
  double width = 0.0;
  LinkMetrics link[2];
  double handover_time = -1.0;  ///< when link 2 entered sliding mode (−1: never)
  bool diverged = false;
  // The time series, for the phase portraits.
  std::vector<double> t;
  std::vector<double> e[2];
  std::vector<double> ed[2];
};

struct ScaraDeadbandResult {
  ScaraDeadbandOptions options;
  std::vector<ScaraRun> runs;
  /// 1 − J1(5e-2)/J1(5e-4) and J2(5e-2)/J2(5e-4) per link (NaN when either width is not swept).
  double chattering_reduction[2] = {0.0, 0.0};
  double j2_ratio[2] = {0.0, 0.0};
};

/// One run at dead-band width `width` (both links). Throws std::invalid_argument on bad options.
[[nodiscard]] ScaraRun run_scara_move(const ScaraDeadbandOptions& options, double width);

/// The whole sweep. Deterministic: the same options give bit-identical numbers.
[[nodiscard]] ScaraDeadbandResult run_scara_deadband(const ScaraDeadbandOptions& options);

/// DIR/table.csv, DIR/summary.json and, when `plots`, DIR/fig3_j1_j2.png and
/// DIR/fig4_phase.png (gnuplot).
void write_scara_deadband(const ScaraDeadbandResult& result, const std::filesystem::path& dir, bool plots);

}  // namespace robosync::lab::experiments
