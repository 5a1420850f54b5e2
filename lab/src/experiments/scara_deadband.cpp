#include "robosync/lab/experiments/scara_deadband.hpp"

#include <fmt/format.h>
#include <fmt/os.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "robosync/plot/plot.hpp"
#include "robosync/control/coupling.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/plants/simulator.hpp"

namespace robosync::lab::experiments {

using namespace plot;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The two widths the seed compares (Fig. 4, the 75 % figure).
constexpr double kNarrow = 5e-4;
constexpr double kWide = 5e-2;
// Table 2's limit values of β and γ (link 1, link 2): the magnitudes the switched terms must
// reach for (7) to hold against θ̇_d and θ̈_d. They equal B/k and J/k with J = B/(2ζω_n), k = 5
// (docs/scara-sliding-mode.md §2), so they are the seed's figures, not ours.
constexpr double kTable2Beta[2] = {1.766, 0.554};
constexpr double kTable2Gamma[2] = {0.082, 0.042};
// The sensitivity row "offset start": the arm starts this share of the move behind the
// reference's start (away from the target), so it has a reaching phase before it tracks.
constexpr double kOffsetShare = 0.1;

void check(const ScaraDeadbandOptions& o) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("scara-deadband: " + what); };
  if (!(o.move_time > 0.0 && std::isfinite(o.move_time))) fail(fmt::format("move_time = {} s must be > 0", o.move_time));
  if (!(o.control_period >= 1e-6 && o.control_period <= 0.1)) {
    fail(fmt::format("control_period = {} s must be in [1e-6, 0.1]", o.control_period));
  }
  if (!(o.duration >= o.move_time && std::isfinite(o.duration))) {
    fail(fmt::format("duration = {} s must be finite and >= move_time = {} s (J2 needs the hold)", o.duration, o.move_time));
  }
  if (o.substeps < 1 || o.substeps > 1000) fail(fmt::format("substeps = {} must be in [1, 1000]", o.substeps));
  if (!(o.settle_band > 0.0 && o.settle_band < 1.0)) fail(fmt::format("settle_band = {} must be in (0, 1)", o.settle_band));
  for (int i = 0; i < 2; ++i) {
    if (!(std::abs(o.target[i] - o.start[i]) > 0.0) || !std::isfinite(o.target[i]) || !std::isfinite(o.start[i])) {
      fail(fmt::format("link {}: target {} must be finite and differ from start {} (the settle band is relative to the move)",
                       i + 1, o.target[i], o.start[i]));
    }
    if (!std::isfinite(o.start_offset[i])) fail(fmt::format("link {}: start_offset {} must be finite", i + 1, o.start_offset[i]));
  }
  if (o.widths.empty()) fail("no dead-band widths to sweep");
  for (const double w : o.widths) {
    if (!(w >= 0.0 && std::isfinite(w))) fail(fmt::format("dead-band width {} must be finite and >= 0", w));
  }
  control::validate(with_feed_forward(o.controller, o.feed_forward));
}

/// J1 (9) and J2 (10) from one link's samples.
LinkMetrics metrics_of(const ScaraDeadbandOptions& o, int i, const std::vector<double>& t, const std::vector<double>& s,
                       const std::vector<double>& d, const std::vector<double>& theta, const std::vector<double>& e,
                       double width) {
  LinkMetrics m;
  const double goal = o.target[i];
  const double band = o.settle_band * std::abs(o.target[i] - o.start[i]);
  // First crossing: s changes sign between two samples, leaving a non-zero side (an arm that
  // starts on the line, s = 0, has not crossed it).
  std::size_t k1 = s.size();
  for (std::size_t k = 1; k < s.size(); ++k) {
    if (s[k - 1] != 0.0 && (s[k] == 0.0 || (s[k] > 0.0) != (s[k - 1] > 0.0))) {
      k1 = k;
      break;
    }
  }
  if (o.j1_after_move) {
    while (k1 < t.size() && t[k1] < o.move_time) ++k1;
  }
  double sum = 0.0, sum2 = 0.0;
  long inside = 0;
  for (std::size_t k = k1; k < d.size(); ++k) {
    sum += d[k];
    sum2 += d[k] * d[k];
    if (d[k] < width) ++inside;
  }
  m.n1 = static_cast<long>(d.size() - k1);
  m.first_crossing = k1 < t.size() ? t[k1] : kNaN;
  if (m.n1 > 0) {
    const double n = static_cast<double>(m.n1);
    m.j1 = sum2 / n - (sum / n) * (sum / n);
    m.dead_band_fraction = static_cast<double>(inside) / n;
  } else {
    m.j1 = kNaN;
  }

  std::size_t k2 = theta.size();
  for (std::size_t k = 0; k < theta.size(); ++k) {
    if (std::abs(theta[k] - goal) <= band) {
      k2 = k;
      break;
    }
  }
  double e2 = 0.0;
  for (std::size_t k = k2; k < theta.size(); ++k) {
    // (10) averages the seed's e = θ − θ_d (4); after the move θ_d = θ_f.
    e2 += e[k] * e[k];
    m.max_error_after_settle = std::max(m.max_error_after_settle, std::abs(theta[k] - goal));
  }
  m.n2 = static_cast<long>(theta.size() - k2);
  m.settled_at = k2 < t.size() ? t[k2] : kNaN;
  m.j2 = m.n2 > 0 ? e2 / static_cast<double>(m.n2) : kNaN;
  m.final_error = theta.empty() ? kNaN : theta.back() - goal;
  return m;
}

const ScaraRun* find_run(const std::vector<ScaraRun>& runs, double width) {
  for (const auto& run : runs) {
    if (run.width == width) return &run;
  }
  return nullptr;
}
const ScaraRun* find_run(const ScaraDeadbandResult& r, double width) { return find_run(r.runs, width); }

/// Ranks with ties averaged (for Spearman's ρ).
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> idx(v.size());
  for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t a = 0; a < idx.size();) {
    std::size_t b = a;
    while (b + 1 < idx.size() && v[idx[b + 1]] == v[idx[a]]) ++b;
    for (std::size_t k = a; k <= b; ++k) r[idx[k]] = 0.5 * static_cast<double>(a + b);
    a = b + 1;
  }
  return r;
}

/// Spearman's ρ of J2 against DBW over the widths > 0 with a finite J2.
double j2_trend(const std::vector<ScaraRun>& runs, int link) {
  std::vector<double> w, j;
  for (const auto& run : runs) {
    if (run.width > 0.0 && std::isfinite(run.link[link].j2)) {
      w.push_back(run.width);
      j.push_back(run.link[link].j2);
    }
  }
  if (w.size() < 2) return kNaN;
  const auto rw = ranks(w), rj = ranks(j);
  const double n = static_cast<double>(w.size());
  double mw = 0.0, mj = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k) mw += rw[k] / n, mj += rj[k] / n;
  double sww = 0.0, sjj = 0.0, swj = 0.0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    sww += (rw[k] - mw) * (rw[k] - mw);
    sjj += (rj[k] - mj) * (rj[k] - mj);
    swj += (rw[k] - mw) * (rj[k] - mj);
  }
  return sww > 0.0 && sjj > 0.0 ? swj / std::sqrt(sww * sjj) : kNaN;
}

std::vector<ScaraRun> sweep(const ScaraDeadbandOptions& o, const std::string& label) {
  std::vector<ScaraRun> runs;
  for (std::size_t k = 0; k < o.widths.size(); ++k) {
    runs.push_back(run_scara_move(o, o.widths[k]));
    const auto& run = runs.back();
    spdlog::info("scara-deadband{}: {:2}/{}  DBW {:.1e}  J1 {:.3e} / {:.3e}  J2 {:.3e} / {:.3e}  final error {:.2e} / {:.2e} rad{}",
                 label, k + 1, o.widths.size(), run.width, run.link[0].j1, run.link[1].j1, run.link[0].j2, run.link[1].j2,
                 run.link[0].final_error, run.link[1].final_error, run.diverged ? "  DIVERGED" : "");
  }
  return runs;
}

void seed_figures(const std::vector<ScaraRun>& runs, double (&reduction)[2], double (&ratio)[2]) {
  const ScaraRun* narrow = find_run(runs, kNarrow);
  const ScaraRun* wide = find_run(runs, kWide);
  for (int i = 0; i < 2; ++i) {
    reduction[i] = narrow && wide ? 1.0 - wide->link[i].j1 / narrow->link[i].j1 : kNaN;
    ratio[i] = narrow && wide ? wide->link[i].j2 / narrow->link[i].j2 : kNaN;
  }
}

}  // namespace

std::vector<double> ScaraDeadbandOptions::default_widths() {
  // 0 (no dead-band), then a 1-2-5 series over the three decades the seed's trade-off spans.
  return {0.0, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1};
}

ScaraRun run_scara_move(const ScaraDeadbandOptions& o, double width) {
  check(o);
  control::SlidingModeOptions copt = with_feed_forward(o.controller, o.feed_forward);
  copt.dead_band_width = control::Vector2::Constant(o.dbw_is_full_width ? 0.5 * width : width);
  control::SlidingModeController controller(copt);

  plants::JointState x0{Eigen::VectorXd(o.start + o.start_offset), Eigen::VectorXd::Zero(2)};
  plants::PlantSimulator plant(std::make_unique<plants::PlanarArm>(plants::make_seed_b_scara()), x0, o.substeps);
  const control::QuinticTrajectory move(Eigen::VectorXd(o.start), Eigen::VectorXd(o.target), o.move_time);
  control::TrajectorySample desired = move.make_sample();
  // A swarm of one: no peers, so q_r = q_d (the controller still goes through the reference).
  control::CoupledReferenceBuilder builder(2, {}, control::MissingPeerPolicy::Drop);
  control::CoupledReference ref(2);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(2), qdd_expected = Eigen::VectorXd::Zero(2);

  const long steps = std::lround(o.duration / o.control_period);
  ScaraRun run;
  run.width = width;
  std::vector<double> s[2], d[2], theta[2];
  run.t.reserve(static_cast<std::size_t>(steps + 1));
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * o.control_period;
    const auto& st = plant.state();
    if (o.reference == ScaraReference::Quintic) {
      move.evaluate(t, desired);
    } else {
      desired.pos = o.target;
      desired.vel.setZero();
      desired.acc.setZero();
    }
    builder.compute(desired.pos, desired.vel, desired.acc, st.q, st.qd, {}, ref);
    const control::ControlInput in{t, &st.q, &st.qd, &plant.acceleration(), &ref};
    if (controller.update(in, u, qdd_expected) != control::ControlStatus::Ok) {
      run.diverged = true;
      break;
    }
    if (run.handover_time < 0.0 && controller.handed_over()) run.handover_time = t;
    run.t.push_back(t);
    for (int i = 0; i < 2; ++i) {
      const auto& js = controller.joint_state(i);
      run.e[i].push_back(js.e);
      run.ed[i].push_back(js.ed);
      s[i].push_back(js.s);
      d[i].push_back(js.distance);
      theta[i].push_back(st.q[i]);
    }
    if (k == steps) break;
    plant.advance(u, o.control_period);
    if (!plant.state().q.allFinite() || !plant.state().qd.allFinite()) {
      run.diverged = true;
      break;
    }
  }
  for (int i = 0; i < 2; ++i) {
    run.link[i] = metrics_of(o, i, run.t, s[i], d[i], theta[i], run.e[i], copt.dead_band_width[i]);
  }
  return run;
}

ScaraDeadbandResult run_scara_deadband(const ScaraDeadbandOptions& options) {
  check(options);
  ScaraDeadbandResult r;
  r.options = options;
  r.runs = sweep(options, "");
  seed_figures(r.runs, r.chattering_reduction, r.j2_ratio);
  if (!options.sensitivity) return r;
  r.sensitivity = sensitivity_variants(options);
  for (auto& row : r.sensitivity) {
    const auto runs = sweep(row.options, " [" + row.name + "]");
    seed_figures(runs, row.chattering_reduction, row.j2_ratio);
    const ScaraRun* narrow = find_run(runs, kNarrow);
    for (int i = 0; i < 2; ++i) {
      row.j2_trend[i] = j2_trend(runs, i);
      row.first_crossing[i] = narrow ? narrow->link[i].first_crossing : kNaN;
    }
    row.handover_time = narrow ? narrow->handover_time : -1.0;
    for (const auto& run : runs) row.diverged = row.diverged || run.diverged;
    spdlog::info("scara-deadband [{}]: r {:.3f} / {:.3f}, J2 ratio {:.3g} / {:.3g}, J2 trend {:.2f} / {:.2f}", row.name,
                 row.chattering_reduction[0], row.chattering_reduction[1], row.j2_ratio[0], row.j2_ratio[1],
                 row.j2_trend[0], row.j2_trend[1]);
  }
  return r;
}

control::SlidingModeOptions with_feed_forward(control::SlidingModeOptions c, ScaraFeedForward kind) {
  using control::FeedForwardSwitch;
  switch (kind) {
    case ScaraFeedForward::Options: break;
    case ScaraFeedForward::None:
      c.beta = c.gamma = control::Vector2::Zero();
      break;
    case ScaraFeedForward::Table2:
      // Negative like α: β sgn(s θ̇_d) θ̇_d = −|β θ̇_d| sgn(s) pushes s toward 0 whatever the sign of
      // θ̇_d, and with |β| ≥ B/k it outweighs the −s B θ̇_d / J that θ̇_d brings into (7).
      c.feed_forward_switch = FeedForwardSwitch::Reference;
      for (int i = 0; i < 2; ++i) {
        c.beta[i] = -kTable2Beta[i];
        c.gamma[i] = -kTable2Gamma[i];
      }
      break;
    case ScaraFeedForward::Model:
      // Unswitched and positive: k (B/k θ̇_d + J/k θ̈_d) is the torque model (3) needs to follow θ_d.
      c.feed_forward_switch = FeedForwardSwitch::Constant;
      c.beta = c.friction.cwiseQuotient(c.input_gain);
      c.gamma = c.inertia.cwiseQuotient(c.input_gain);
      break;
  }
  return c;
}

std::vector<SensitivityRow> sensitivity_variants(const ScaraDeadbandOptions& base) {
  ScaraDeadbandOptions seed = base;
  seed.sensitivity = false;
  seed.reference = ScaraReference::Step;
  seed.start_offset = control::Vector2::Zero();
  seed.feed_forward = ScaraFeedForward::None;
  seed.dbw_is_full_width = false;
  seed.j1_after_move = false;
  std::vector<SensitivityRow> rows;
  auto add = [&rows](std::string name, std::string description, const ScaraDeadbandOptions& o) {
    SensitivityRow row;
    row.name = std::move(name);
    row.description = std::move(description);
    row.options = o;
    rows.push_back(std::move(row));
  };
  add("step", "the seed's reading: set point from rest, beta = gamma = 0", seed);
  ScaraDeadbandOptions quintic = seed;
  quintic.reference = ScaraReference::Quintic;
  add("quintic", "quintic move, the arm starting on it (s = 0): no reaching phase", quintic);
  ScaraDeadbandOptions offset = quintic;
  offset.start_offset = -kOffsetShare * (base.target - base.start);
  add("quintic_offset_start", fmt::format("quintic move, the arm starting {} of the move behind it", kOffsetShare), offset);
  ScaraDeadbandOptions ff = quintic;
  ff.feed_forward = ScaraFeedForward::Table2;
  add("quintic_feed_forward_table2", "quintic, beta = -beta_max, gamma = -gamma_max (Table 2) switched on sgn(s thd_d), sgn(s thdd_d)", ff);
  ff.feed_forward = ScaraFeedForward::Model;
  add("quintic_feed_forward_model", "quintic, beta = B/k, gamma = J/k of model (3), unswitched", ff);
  ScaraDeadbandOptions swapped = seed;
  std::swap(swapped.controller.m1_toward, swapped.controller.m1_away);
  add("step_swap_m1", "step, M1s and M1u exchanged (the other mapping of Table 3's M11, M12)", swapped);
  ScaraDeadbandOptions eps = seed;
  eps.controller.epsilon = base.controller.epsilon / 5.0;
  add("step_epsilon_low", fmt::format("step, epsilon = {} rad/s", eps.controller.epsilon), eps);
  eps.controller.epsilon = base.controller.epsilon * 10.0;
  add("step_epsilon_high", fmt::format("step, epsilon = {} rad/s", eps.controller.epsilon), eps);
  ScaraDeadbandOptions full = seed;
  full.dbw_is_full_width = true;
  add("step_dbw_full_width", "step, DBW read as the band's full width (D < DBW/2)", full);
  return rows;
}

const char* to_string(ScaraReference r) noexcept { return r == ScaraReference::Step ? "step" : "quintic"; }

const char* to_string(ScaraFeedForward f) noexcept {
  switch (f) {
    case ScaraFeedForward::None: return "none";
    case ScaraFeedForward::Table2: return "table2";
    case ScaraFeedForward::Model: return "model";
    case ScaraFeedForward::Options: return "options";
  }
  return "";
}

void write_scara_deadband(const ScaraDeadbandResult& r, const std::filesystem::path& dir, bool plots) {
  using nlohmann::json;
  std::filesystem::create_directories(dir);
  {
    auto csv = fmt::output_file((dir / "table.csv").string());
    csv.print("dbw,j1_link1,j2_link1,j1_link2,j2_link2,n1_link1,n2_link1,n1_link2,n2_link2,first_crossing_link1,"
              "first_crossing_link2,settled_at_link1,settled_at_link2,final_error_link1,final_error_link2,"
              "dead_band_fraction_link1,dead_band_fraction_link2,handover_time,diverged\n");
    for (const auto& run : r.runs) {
      const auto& a = run.link[0];
      const auto& b = run.link[1];
      csv.print("{:.6g},{:.10g},{:.10g},{:.10g},{:.10g},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.10g},{:.10g},{:.6g},{:.6g},{:.6g},{}\n",
                run.width, a.j1, a.j2, b.j1, b.j2, a.n1, a.n2, b.n1, b.n2, a.first_crossing, b.first_crossing,
                a.settled_at, b.settled_at, a.final_error, b.final_error, a.dead_band_fraction, b.dead_band_fraction,
                run.handover_time, run.diverged ? 1 : 0);
    }
  }

  if (!r.sensitivity.empty()) {
    auto csv = fmt::output_file((dir / "sensitivity.csv").string());
    csv.print("name,r_link1,r_link2,j2_ratio_link1,j2_ratio_link2,j2_trend_link1,j2_trend_link2,first_crossing_link1,"
              "first_crossing_link2,handover_time,diverged\n");
    for (const auto& row : r.sensitivity) {
      csv.print("{},{:.6g},{:.6g},{:.6g},{:.6g},{:.4g},{:.4g},{:.6g},{:.6g},{:.6g},{}\n", row.name, row.chattering_reduction[0],
                row.chattering_reduction[1], row.j2_ratio[0], row.j2_ratio[1], row.j2_trend[0], row.j2_trend[1],
                row.first_crossing[0], row.first_crossing[1], row.handover_time, row.diverged ? 1 : 0);
    }
  }

  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json table = json::array();
  for (const auto& run : r.runs) {
    json links = json::object();
    for (int i = 0; i < 2; ++i) {
      const auto& m = run.link[i];
      links[fmt::format("link{}", i + 1)] = {{"j1", num(m.j1)}, {"j2", num(m.j2)}, {"n1", m.n1}, {"n2", m.n2},
                                             {"final_error", num(m.final_error)},
                                             {"max_error_after_settle", num(m.max_error_after_settle)}};
    }
    table.push_back({{"dbw", run.width}, {"diverged", run.diverged}, {"links", links}});
  }
  const auto& o = r.options;
  // The options the runs used: β, γ and their switch as the feed-forward choice sets them.
  const control::SlidingModeOptions c = with_feed_forward(o.controller, o.feed_forward);
  auto pair = [](const control::Vector2& v) { return json::array({v[0], v[1]}); };
  // Each figure as {"link1", "link2"}, like the top-level keys; the row's options in "options"
  // (robosync report flattens one level, so its table shows the figures and the scalar options).
  json sensitivity = json::array();
  auto per_link = [&num](const double (&v)[2]) { return json{{"link1", num(v[0])}, {"link2", num(v[1])}}; };
  for (const auto& row : r.sensitivity) {
    const auto rc = with_feed_forward(row.options.controller, row.options.feed_forward);
    sensitivity.push_back({{"name", row.name},
                           {"description", row.description},
                           {"chattering_reduction", per_link(row.chattering_reduction)},
                           {"j2_ratio", per_link(row.j2_ratio)},
                           {"j2_trend", per_link(row.j2_trend)},
                           {"first_crossing", per_link(row.first_crossing)},
                           {"handover_time", row.handover_time},
                           {"diverged", row.diverged},
                           {"options",
                            {{"reference", to_string(row.options.reference)},
                             {"start_offset", pair(row.options.start_offset)},
                             {"feed_forward", to_string(row.options.feed_forward)},
                             {"feed_forward_switch", control::to_string(rc.feed_forward_switch)},
                             {"beta", pair(rc.beta)},
                             {"gamma", pair(rc.gamma)},
                             {"m1_toward", pair(rc.m1_toward)},
                             {"m1_away", pair(rc.m1_away)},
                             {"epsilon", rc.epsilon},
                             {"dbw_is_full_width", row.options.dbw_is_full_width}}}});
  }
  const json summary = {
      {"experiment", "scara-deadband"},
      {"seed", {{"chattering_reduction", 0.75}, {"note", "seed B reports ~75 % less J1 from DBW 5e-4 to 5e-2"}}},
      {"chattering_reduction", {{"link1", num(r.chattering_reduction[0])}, {"link2", num(r.chattering_reduction[1])}}},
      {"j2_ratio", {{"link1", num(r.j2_ratio[0])}, {"link2", num(r.j2_ratio[1])}}},
      {"move", {{"type", to_string(o.reference)}, {"start", pair(o.start)}, {"target", pair(o.target)},
                {"start_offset", pair(o.start_offset)}, {"move_time", o.move_time},
                {"duration", o.duration}, {"control_period", o.control_period}, {"substeps", o.substeps},
                {"settle_band", o.settle_band}, {"j1_after_move", o.j1_after_move},
                {"dbw_is_full_width", o.dbw_is_full_width}}},
      {"controller",
       {{"c", pair(c.c)}, {"alpha", pair(c.alpha)}, {"beta", pair(c.beta)}, {"gamma", pair(c.gamma)},
        {"feed_forward", to_string(o.feed_forward)}, {"feed_forward_switch", control::to_string(c.feed_forward_switch)},
        {"m1_toward", pair(c.m1_toward)}, {"m1_away", pair(c.m1_away)}, {"m21", pair(c.m21)}, {"kp", pair(c.kp)},
        {"kv", pair(c.kv)}, {"ki", pair(c.ki)}, {"dead_band_gain", pair(c.dead_band_gain)}, {"epsilon", c.epsilon},
        {"hierarchy_kp", c.hierarchy_kp}, {"latch_handover", c.latch_handover}}},
      {"table", table},
      {"sensitivity", sensitivity},
  };
  {
    std::ofstream out(dir / "summary.json");
    out << summary.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + (dir / "summary.json").string());
  }

  if (!plots) return;
  if (!gnuplot_available()) {
    spdlog::warn("scara-deadband: gnuplot (Debian's gnuplot-nox) is missing: no PNG figures");
    return;
  }
  // Fig. 3: J1 and J2 against DBW per link. A log axis cannot show DBW = 0: its row is in table.csv.
  std::vector<Panel> fig3;
  for (int i = 0; i < 2; ++i) {
    Panel p{fmt::format("link {}: chattering J1 (9) and steady-state error J2 (10); DBW = 0 in table.csv", i + 1),
            "dead-band width DBW", "J1 = var(D), J2 [rad^2]", true, true, {}};
    Series j1{"J1 = var(D)", {}, {}, "linespoints"};
    Series j2{"J2 = mean(e^2)", {}, {}, "linespoints"};
    for (const auto& run : r.runs) {
      if (run.width <= 0.0) continue;
      j1.x.push_back(run.width);
      j1.y.push_back(run.link[i].j1);
      j2.x.push_back(run.width);
      j2.y.push_back(run.link[i].j2);
    }
    p.series = {j1, j2};
    fig3.push_back(p);
  }
  write_png(fig3, dir / "fig3_j1_j2.png", 2, 1200, 480);

  // Fig. 4: phase portraits e–ė at the two widths the seed compares, with the switching line.
  std::vector<Panel> fig4;
  for (const double w : {kNarrow, kWide}) {
    const ScaraRun* run = find_run(r, w);
    if (run == nullptr) continue;
    for (int i = 0; i < 2; ++i) {
      Panel p{fmt::format("link {}, DBW = {:.0e}: phase trajectory (e, de/dt)", i + 1, w), "e [rad]", "de/dt [rad/s]",
              false, false, {}};
      p.series.push_back({"trajectory", run->e[i], run->ed[i], "lines"});
      double lo = 0.0, hi = 0.0;
      for (const double e : run->e[i]) {
        lo = std::min(lo, e);
        hi = std::max(hi, e);
      }
      p.series.push_back({"s = 0", {lo, hi}, {-c.c[i] * lo, -c.c[i] * hi}, "lines"});
      fig4.push_back(p);
    }
  }
  if (!fig4.empty()) write_png(fig4, dir / "fig4_phase.png", 2, 1200, 480);
}

}  // namespace robosync::lab::experiments
