#include "robosync/lab/experiments/scara_deadband.hpp"

#include <fmt/format.h>
#include <fmt/os.h>
#include <spdlog/spdlog.h>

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
  }
  if (o.widths.empty()) fail("no dead-band widths to sweep");
  for (const double w : o.widths) {
    if (!(w >= 0.0 && std::isfinite(w))) fail(fmt::format("dead-band width {} must be finite and >= 0", w));
  }
  control::validate(o.controller);
}

/// J1 (9) and J2 (10) from one link's samples.
LinkMetrics metrics_of(const ScaraDeadbandOptions& o, int i, const std::vector<double>& t, const std::vector<double>& s,
                       const std::vector<double>& d, const std::vector<double>& theta, const std::vector<double>& e,
                       double width) {
  LinkMetrics m;
  const double goal = o.target[i];
  const double band = o.settle_band * std::abs(o.target[i] - o.start[i]);
  // First crossing: s changes sign between two samples, leaving a non-zero side (the arm starts
  // on the line, s = 0, which is not a crossing).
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

const ScaraRun* find_run(const ScaraDeadbandResult& r, double width) {
  for (const auto& run : r.runs) {
    if (run.width == width) return &run;
  }
  return nullptr;
}

}  // namespace

std::vector<double> ScaraDeadbandOptions::default_widths() {
  // 0 (no dead-band), then a 1-2-5 series over the three decades the seed's trade-off spans.
  return {0.0, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 1e-1};
}

ScaraRun run_scara_move(const ScaraDeadbandOptions& o, double width) {
  check(o);
  control::SlidingModeOptions copt = o.controller;
  copt.dead_band_width = control::Vector2::Constant(width);
  control::SlidingModeController controller(copt);

  plants::JointState x0{Eigen::VectorXd(o.start), Eigen::VectorXd::Zero(2)};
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
    move.evaluate(t, desired);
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
  for (int i = 0; i < 2; ++i) run.link[i] = metrics_of(o, i, run.t, s[i], d[i], theta[i], run.e[i], width);
  return run;
}

ScaraDeadbandResult run_scara_deadband(const ScaraDeadbandOptions& options) {
  check(options);
  ScaraDeadbandResult r;
  r.options = options;
  for (std::size_t k = 0; k < options.widths.size(); ++k) {
    r.runs.push_back(run_scara_move(options, options.widths[k]));
    const auto& run = r.runs.back();
    spdlog::info("scara-deadband: {:2}/{}  DBW {:.1e}  J1 {:.3e} / {:.3e}  J2 {:.3e} / {:.3e}  final error {:.2e} / {:.2e} rad{}",
                 k + 1, options.widths.size(), run.width, run.link[0].j1, run.link[1].j1, run.link[0].j2, run.link[1].j2,
                 run.link[0].final_error, run.link[1].final_error, run.diverged ? "  DIVERGED" : "");
  }
  const ScaraRun* narrow = find_run(r, kNarrow);
  const ScaraRun* wide = find_run(r, kWide);
  for (int i = 0; i < 2; ++i) {
    r.chattering_reduction[i] = narrow && wide ? 1.0 - wide->link[i].j1 / narrow->link[i].j1 : kNaN;
    r.j2_ratio[i] = narrow && wide ? wide->link[i].j2 / narrow->link[i].j2 : kNaN;
  }
  return r;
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
  const auto& c = o.controller;
  auto pair = [](const control::Vector2& v) { return json::array({v[0], v[1]}); };
  const json summary = {
      {"experiment", "scara-deadband"},
      {"seed", {{"chattering_reduction", 0.75}, {"note", "seed B reports ~75 % less J1 from DBW 5e-4 to 5e-2"}}},
      {"chattering_reduction", {{"link1", num(r.chattering_reduction[0])}, {"link2", num(r.chattering_reduction[1])}}},
      {"j2_ratio", {{"link1", num(r.j2_ratio[0])}, {"link2", num(r.j2_ratio[1])}}},
      {"move", {{"type", "quintic"}, {"start", pair(o.start)}, {"target", pair(o.target)}, {"move_time", o.move_time},
                {"duration", o.duration}, {"control_period", o.control_period}, {"substeps", o.substeps},
                {"settle_band", o.settle_band}, {"j1_after_move", o.j1_after_move}}},
      {"controller",
       {{"c", pair(c.c)}, {"alpha", pair(c.alpha)}, {"beta", pair(c.beta)}, {"gamma", pair(c.gamma)},
        {"m1_toward", pair(c.m1_toward)}, {"m1_away", pair(c.m1_away)}, {"m21", pair(c.m21)}, {"kp", pair(c.kp)},
        {"kv", pair(c.kv)}, {"ki", pair(c.ki)}, {"dead_band_gain", pair(c.dead_band_gain)}, {"epsilon", c.epsilon},
        {"hierarchy_kp", c.hierarchy_kp}, {"latch_handover", c.latch_handover}}},
      {"table", table},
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
