#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "robosync/control/sliding_mode.hpp"

namespace robosync::lab::experiments {

/// The reference θ_d(t) of the study.
enum class ScaraReference {
  /// θ_d = target from t = 0, θ̇_d = θ̈_d = 0: a set-point response from rest. The arm starts off
  /// its switching line, so J1's "after the state crosses the line", J2's 2 % band and the
  /// hierarchy's "until s_1 converges within ε" all have the reaching phase they presuppose.
  Step,
  /// Quintic rest-to-rest move start → target in move_time: the arm starts on it (s = 0).
  Quintic,
};

/// β and γ of law (6), which Table 3 does not give.
enum class ScaraFeedForward {
  None,     ///< β = γ = 0 (Table 3)
  Table2,   ///< β = −β_max, γ = −γ_max of Table 2, switched on sgn(s θ̇_d), sgn(s θ̈_d)
  Model,    ///< β = B/k, γ = J/k of model (3) (the controller's own), unswitched
  Options,  ///< the controller options' β, γ and switch as given
};

/// Seed B's dead-band study (`robosync experiment scara-deadband`): one seed-B SCARA
/// (make_seed_b_scara(), the full model (1)+(2)) under SlidingModeController, once per dead-band
/// width. docs/scara-sliding-mode.md gives the reasons for the defaults.
struct ScaraDeadbandOptions {
  control::SlidingModeOptions controller;  ///< its dead_band_width is replaced by each swept width
  ScaraReference reference = ScaraReference::Step;  ///< the seed's definitions imply a set-point response
  control::Vector2 start{0.0, 0.0};        ///< rad; where the move starts (the arm too, plus start_offset)
  control::Vector2 target{1.0, 0.5};       ///< rad; the set point, or the quintic's end
  control::Vector2 start_offset{0.0, 0.0};  ///< rad; the arm starts at rest at start + start_offset
  ScaraFeedForward feed_forward = ScaraFeedForward::Options;  ///< how β, γ are set (applied by run_scara_move)
  /// The seed's DBW read as the full width of the band between c–c′ and d–d′: the controller then
  /// compares D < DBW/2. false (default): DBW is the half-width, D < DBW.
  bool dbw_is_full_width = false;
  double move_time = 1.0;                  ///< s, the quintic's duration (and j1_after_move's end)
  double duration = 3.0;                   ///< s, the run (move + hold)
  double control_period = 1e-3;            ///< s (the seed: 1 ms)
  int substeps = 1;                        ///< RK4 steps per period (the seed: one RK4 step)
  double settle_band = 0.02;               ///< J2 starts once |θ − θ_f| ≤ settle_band·|θ_f − θ_0|
  /// Not the seed's J1: count D only once the move is over too (separates the chattering at rest
  /// from the tracking transient; a sensitivity check, docs/scara-sliding-mode.md).
  bool j1_after_move = false;
  std::vector<double> widths = default_widths();  ///< DBW values, the same on both links
  /// Also run the sensitivity rows (sensitivity_variants()) over the same widths.
  bool sensitivity = true;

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

/// One reading of the seed (a variant of the options) and what it gives at the seed's two widths.
struct SensitivityRow {
  std::string name;         ///< short key, e.g. "step", "quintic_feed_forward_model"
  std::string description;  ///< what differs from the seed's reading
  ScaraDeadbandOptions options;
  /// 1 − J1(5e-2)/J1(5e-4), J2(5e-2)/J2(5e-4) per link (NaN when either width is not swept).
  double chattering_reduction[2] = {0.0, 0.0};
  double j2_ratio[2] = {0.0, 0.0};
  /// Spearman rank correlation of J2 against DBW over the swept widths > 0: +1 when J2 rises
  /// with every wider band, −1 when it falls (NaN with fewer than two widths).
  double j2_trend[2] = {0.0, 0.0};
  double first_crossing[2] = {0.0, 0.0};  ///< s, at DBW = 5e-4 (NaN when not swept)
  double handover_time = -1.0;             ///< s, at DBW = 5e-4
  bool diverged = false;                   ///< any width diverged
};

struct ScaraDeadbandResult {
  ScaraDeadbandOptions options;
  std::vector<ScaraRun> runs;
  /// 1 − J1(5e-2)/J1(5e-4) and J2(5e-2)/J2(5e-4) per link (NaN when either width is not swept).
  double chattering_reduction[2] = {0.0, 0.0};
  double j2_ratio[2] = {0.0, 0.0};
  std::vector<SensitivityRow> sensitivity;  ///< empty unless options.sensitivity
};

/// β and γ of `kind` for the controller options `c` (switch included); Options returns c unchanged.
[[nodiscard]] control::SlidingModeOptions with_feed_forward(control::SlidingModeOptions c, ScaraFeedForward kind);

/// The readings of the sensitivity table, each a variant of `base` with its sensitivity off:
/// the seed's (step from rest, no feed-forward), quintic, quintic from an offset start, quintic
/// with each feed-forward, the other M1 mapping, ε/5 and 10 ε, and DBW as the full width.
[[nodiscard]] std::vector<SensitivityRow> sensitivity_variants(const ScaraDeadbandOptions& base);

[[nodiscard]] const char* to_string(ScaraReference r) noexcept;
[[nodiscard]] const char* to_string(ScaraFeedForward f) noexcept;

/// One run at dead-band width `width` (both links). Throws std::invalid_argument on bad options.
[[nodiscard]] ScaraRun run_scara_move(const ScaraDeadbandOptions& options, double width);

/// The whole sweep. Deterministic: the same options give bit-identical numbers.
[[nodiscard]] ScaraDeadbandResult run_scara_deadband(const ScaraDeadbandOptions& options);

/// DIR/table.csv, DIR/summary.json and, when `plots`, DIR/fig3_j1_j2.png and
/// DIR/fig4_phase.png (gnuplot).
void write_scara_deadband(const ScaraDeadbandResult& result, const std::filesystem::path& dir, bool plots);

}  // namespace robosync::lab::experiments
