#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "robosync/lab/report.hpp"
#include "robosync/lab/experiments/scara_deadband.hpp"

namespace robosync::cli::commands {

using namespace lab;

namespace {

struct ScaraDeadbandArgs {
  std::string out;
  experiments::ScaraDeadbandOptions options;
  std::vector<double> target;
  std::vector<double> start;
  std::vector<double> start_offset;
  std::string reference = "step";
  std::string feed_forward = "options";
  std::string feed_forward_switch;
  bool no_sensitivity = false;
  std::vector<CLI::Option*> manual_feed_forward;  ///< --beta, --beta2, --gamma, --gamma2, --feed-forward-switch
  bool swap_m1 = false;
  bool no_pid = false;
  bool no_latch = false;
  bool no_plots = false;
  bool report = false;
};

int run(ScaraDeadbandArgs& a) {
  auto& o = a.options;
  auto pair = [](const std::vector<double>& v, const char* flag, control::Vector2& into) {
    if (v.empty()) return;
    if (v.size() != 2) throw std::invalid_argument(std::string(flag) + " needs two numbers (link 1, link 2) in rad");
    into = {v[0], v[1]};
  };
  pair(a.target, "--target", o.target);
  pair(a.start, "--start", o.start);
  pair(a.start_offset, "--start-offset", o.start_offset);
  o.reference = a.reference == "quintic" ? experiments::ScaraReference::Quintic : experiments::ScaraReference::Step;
  if (a.feed_forward != "options") {
    for (const CLI::Option* opt : a.manual_feed_forward) {
      if (opt->count() > 0) {
        throw std::invalid_argument("--feed-forward " + a.feed_forward + " sets beta, gamma and their switch itself: drop " +
                                    opt->get_name() + " (or use --feed-forward options)");
      }
    }
  }
  if (a.feed_forward == "none") o.feed_forward = experiments::ScaraFeedForward::None;
  if (a.feed_forward == "table2") o.feed_forward = experiments::ScaraFeedForward::Table2;
  if (a.feed_forward == "model") o.feed_forward = experiments::ScaraFeedForward::Model;
  if (a.feed_forward == "options") o.feed_forward = experiments::ScaraFeedForward::Options;
  if (a.feed_forward_switch == "error-rate") o.controller.feed_forward_switch = control::FeedForwardSwitch::ErrorRate;
  if (a.feed_forward_switch == "reference") o.controller.feed_forward_switch = control::FeedForwardSwitch::Reference;
  if (a.feed_forward_switch == "constant") o.controller.feed_forward_switch = control::FeedForwardSwitch::Constant;
  o.sensitivity = !a.no_sensitivity;
  // Interpretation switches of docs/scara-sliding-mode.md, for the sensitivity study.
  if (a.swap_m1) std::swap(o.controller.m1_toward, o.controller.m1_away);
  if (a.no_pid) o.controller.kp = o.controller.kv = o.controller.ki = control::Vector2::Zero();
  if (a.no_latch) o.controller.latch_handover = false;
  spdlog::info("scara-deadband: seed-B SCARA, {} [{}, {}] -> [{}, {}] rad (move time {} s), arm from [{}, {}] rad at rest, "
               "{} s run, {} s period x {} RK4 substeps, {} widths, feed-forward {}{}",
               experiments::to_string(o.reference), o.start[0], o.start[1], o.target[0], o.target[1], o.move_time,
               o.start[0] + o.start_offset[0], o.start[1] + o.start_offset[1], o.duration, o.control_period, o.substeps,
               o.widths.size(), experiments::to_string(o.feed_forward), o.sensitivity ? ", with the sensitivity rows" : "");
  const auto r = experiments::run_scara_deadband(o);
  experiments::write_scara_deadband(r, a.out, !a.no_plots);
  spdlog::info("scara-deadband: chattering reduction 1 - J1(5e-2)/J1(5e-4): link 1 {:.3f}, link 2 {:.3f} (seed: ~0.75); "
               "J2(5e-2)/J2(5e-4): link 1 {:.3g}, link 2 {:.3g}",
               r.chattering_reduction[0], r.chattering_reduction[1], r.j2_ratio[0], r.j2_ratio[1]);
  std::cout << "results: " << std::filesystem::absolute(a.out).string()
            << " (table.csv, summary.json, " << (r.sensitivity.empty() ? "" : "sensitivity.csv, ")
            << "fig3_j1_j2.png, fig4_phase.png)\n";
  for (const auto& row : r.sensitivity) {
    std::cout << fmt::format("  {:<28} r {:>8.3f} / {:>8.3f}   J2 ratio {:>9.3g} / {:>9.3g}   J2 trend {:>5.2f} / {:>5.2f}{}\n",
                             row.name, row.chattering_reduction[0], row.chattering_reduction[1], row.j2_ratio[0],
                             row.j2_ratio[1], row.j2_trend[0], row.j2_trend[1], row.diverged ? "  DIVERGED" : "");
  }
  for (const auto& run : r.runs) {
    if (run.diverged) {
      spdlog::error("scara-deadband: the run at DBW {} diverged", run.width);
      return 3;
    }
  }
  if (a.report) write_report(a.out);
  return 0;
}

}  // namespace

void add_experiment_scara_deadband(CLI::App& app, Result& result) {
  auto a = std::make_shared<ScaraDeadbandArgs>();
  auto* cmd = experiment_group(app).add_subcommand(
      "scara-deadband", "seed B: sliding mode with a dead-band on the SCARA, J1 (chattering) and J2 (steady-state error) against DBW");
  cmd->add_option("--out", a->out, "output directory (table.csv, summary.json, sensitivity.csv, PNG figures)")->required();
  cmd->add_option("--widths", a->options.widths, "dead-band widths to sweep (default 0 and 1e-4 ... 1e-1, 1-2-5)")
      ->delimiter(',')
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--target", a->target, "set point / end of the move, rad per link (default 1.0,0.5)")->delimiter(',');
  cmd->add_option("--start", a->start, "start of the move, rad per link (default 0,0); the arm starts there at rest")
      ->delimiter(',');
  cmd->add_option("--start-offset", a->start_offset,
                  "the arm starts at rest at start + this, rad per link (default 0,0: on the reference's start)")
      ->delimiter(',');
  cmd->add_option("--reference", a->reference,
                  "step: set point from rest, the seed's reading (default); quintic: rest-to-rest move in --move-time")
      ->check(CLI::IsMember({"step", "quintic"}));
  cmd->add_option("--feed-forward", a->feed_forward,
                  "beta, gamma: options (--beta/--gamma as given, default), none, table2 (-Table 2 bounds, switched on "
                  "sgn(s thd_d)), model (B/k, J/k of model (3), unswitched)")
      ->check(CLI::IsMember({"options", "none", "table2", "model"}));
  a->manual_feed_forward.push_back(
      cmd->add_option("--feed-forward-switch", a->feed_forward_switch,
                      "what --beta/--gamma switch on: error-rate (sgn(s de), as printed; default), reference (sgn(s thd_d), "
                      "beta, gamma <= 0), constant (unswitched, >= 0)")
          ->check(CLI::IsMember({"error-rate", "reference", "constant"})));
  cmd->add_flag("--dbw-full-width", a->options.dbw_is_full_width,
                "read DBW as the band's full width: compare D < DBW/2 (default: half-width, D < DBW)");
  cmd->add_flag("--no-sensitivity", a->no_sensitivity, "skip the sensitivity rows (sensitivity.csv, summary.json)");
  cmd->add_option("--move-time", a->options.move_time, "duration of the quintic move [s] (step: where --j1-after-move starts)")->check(CLI::PositiveNumber);
  cmd->add_option("--duration", a->options.duration, "run length [s], >= move time")->check(CLI::PositiveNumber);
  cmd->add_option("--substeps", a->options.substeps, "RK4 steps per 1 ms period")->check(CLI::Range(1, 1000));
  cmd->add_option("--dead-band-gain", a->options.controller.dead_band_gain[0], "M_d of link 1 (link 2: --dead-band-gain2)");
  cmd->add_option("--dead-band-gain2", a->options.controller.dead_band_gain[1], "M_d of link 2");
  cmd->add_option("--epsilon", a->options.controller.epsilon, "hand-over threshold on |s_1|")->check(CLI::PositiveNumber);
  for (CLI::Option* opt : {cmd->add_option("--beta", a->options.controller.beta[0], "beta of link 1 (link 2: --beta2)"),
                           cmd->add_option("--beta2", a->options.controller.beta[1], "beta of link 2"),
                           cmd->add_option("--gamma", a->options.controller.gamma[0], "gamma of link 1 (link 2: --gamma2)"),
                           cmd->add_option("--gamma2", a->options.controller.gamma[1], "gamma of link 2")}) {
    a->manual_feed_forward.push_back(opt);
  }
  cmd->add_flag("--swap-m1", a->swap_m1, "read Table 3's M11 as M1s and M12 as M1u (the other mapping)");
  cmd->add_flag("--no-pid", a->no_pid, "drop Table 3's Kp, Kv, Ki term");
  cmd->add_flag("--no-latch", a->no_latch, "link 2 falls back to proportional control whenever |s_1| >= epsilon");
  cmd->add_flag("--j1-after-move", a->options.j1_after_move,
                "not the seed's J1: count D only after the move too (chattering at rest alone)");
  cmd->add_flag("--no-plots", a->no_plots, "do not render the PNG figures");
  cmd->add_flag("--report", a->report, "also write DIR/report.html and DIR/report.md (robosync report)");
  cmd->callback([a, &result] { result.exit_code = run(*a); });
}

}  // namespace robosync::cli::commands
