#include "robosync/lab/experiments/redundant_nullspace.hpp"

#include <Eigen/LU>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "robosync/plot/plot.hpp"
#include "robosync/control/optimal_torque.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/plants/simulator.hpp"

namespace robosync::lab::experiments {

using namespace plot;
namespace {

using Eigen::Vector2d;
using Eigen::VectorXd;
using plants::PlanarLink;

// The seed's task (section 3.1).
const Vector2d kLineStart(0.4, 0.3);
const Vector2d kLineGoal(0.4, -0.3);
constexpr double kMaxSpeed = 1.0;   // m/s
constexpr double kAccelTime = 0.1;  // s
constexpr double kKp = 40000.0;
constexpr double kKv = 400.0;
constexpr std::array<double, 3> kTauMax{200.0, 50.0, 10.0};  // N m
constexpr double kStickInterval = 0.05;  // s between drawn arm poses

/// One control step's record (the CSV row and the plots' data).
struct Row {
  double t;
  Vector2d xd, x;
  double error;
  VectorXd q, qd, tau, tau_star;
  double ks, kn;
  int saturated_joints;
  double sigma_min, sigma_max, damping;
};

struct Run {
  NullspaceRunSummary summary;
  std::vector<Row> rows;
};

Run simulate(const plants::PlanarArm& arm, const VectorXd& q0, const RedundantNullspaceOptions& o, bool damping,
             const std::string& name) {
  const int n = arm.dof();
  control::OptimalTorqueParams params;
  params.kp = Vector2d::Constant(kKp);
  params.kv = Vector2d::Constant(kKv);
  params.tau_max = Eigen::Vector3d(kTauMax[0], kTauMax[1], kTauMax[2]);
  if (damping) params.null_space = control::NullSpaceSchedule{1.0, 2.0, 20.0};

  control::OptimalTorqueController ctl(arm.clone(), params);
  plants::PlantSimulator plant(arm.clone(), plants::JointState{q0, VectorXd::Zero(n)}, o.substeps);
  const control::TrapezoidalLineTrajectory line(kLineStart, kLineGoal, kMaxSpeed, kAccelTime);
  control::TrajectorySample s = line.make_sample();
  auto diag = ctl.make_diagnostics();
  VectorXd u = VectorXd::Zero(n);

  Run run;
  NullspaceRunSummary& sum = run.summary;
  sum.name = name;
  sum.null_space_damping = damping;
  sum.max_abs_tau = VectorXd::Zero(n);
  sum.saturated_fraction_per_joint = VectorXd::Zero(n);
  sum.min_sigma_ratio = std::numeric_limits<double>::infinity();
  const long last = std::lround(o.duration_s / o.control_period_s);
  const long move_end = std::lround(line.duration() / o.control_period_s);
  long saturated_steps = 0, kn_steps = 0, damped_steps = 0;
  VectorXd saturated_per_joint = VectorXd::Zero(n);
  double prev_q3 = q0[n - 1];
  const long progress_every = std::max(1L, last / 10);

  for (long k = 0; k <= last; ++k) {
    const double t = static_cast<double>(k) * o.control_period_s;
    const plants::JointState& st = plant.state();
    line.evaluate(t, s);
    const control::TaskReference ref{s.pos, s.vel, s.acc, Vector2d::Zero()};
    const auto status = ctl.update(ref, st.q, st.qd, u, diag);
    if (status != control::OptimalTorqueStatus::Ok || !st.q.allFinite()) {
      sum.diverged = true;
      sum.diverged_at_s = t;
      break;
    }
    run.rows.push_back(Row{t, s.pos, diag.x, diag.error.norm(), st.q, st.qd, diag.tau, diag.tau_star, diag.ks, diag.kn,
                           diag.saturated_joints, diag.sigma_min, diag.sigma_max, diag.damping});
    ++sum.steps;
    sum.ks_max = std::max(sum.ks_max, diag.ks);
    sum.ks_final = diag.ks;
    if (k == move_end) sum.ks_at_move_end = diag.ks;
    sum.max_position_error_m = std::max(sum.max_position_error_m, diag.error.norm());
    sum.final_position_error_m = diag.error.norm();
    sum.max_abs_tau = sum.max_abs_tau.cwiseMax(diag.tau.cwiseAbs());
    for (int j = 0; j < n; ++j) {
      if (std::abs(diag.tau[j]) >= params.tau_max[j]) saturated_per_joint[j] += 1.0;
    }
    saturated_steps += diag.saturated ? 1 : 0;
    kn_steps += diag.kn > 0.0 ? 1 : 0;
    damped_steps += diag.damping > 0.0 ? 1 : 0;
    sum.min_sigma_ratio = std::min(sum.min_sigma_ratio, diag.sigma_min / diag.sigma_max);
    const double q3 = st.q[n - 1];
    if (k > 0 && (q3 > 0.0) != (prev_q3 > 0.0)) sum.q3_sign_changes_s.push_back(t);
    prev_q3 = q3;
    if (o.progress && k % progress_every == 0) o.progress(name, t, o.duration_s);
    if (k < last) plant.advance(u, o.control_period_s);
  }
  const double steps = static_cast<double>(std::max(1L, sum.steps));
  sum.saturated_fraction = static_cast<double>(saturated_steps) / steps;
  sum.saturated_fraction_per_joint = saturated_per_joint / steps;
  sum.kn_active_fraction = static_cast<double>(kn_steps) / steps;
  sum.damping_active_fraction = static_cast<double>(damped_steps) / steps;
  if (sum.diverged) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    sum.ks_final = sum.final_position_error_m = nan;
  }
  return run;
}

void write_csv(const Run& run, const std::filesystem::path& file) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  const int n = run.rows.empty() ? 0 : static_cast<int>(run.rows.front().q.size());
  out << "t,xd,yd,x,y,position_error";
  for (const char* col : {"q", "qd", "tau", "tau_star"}) {
    for (int j = 1; j <= n; ++j) out << ',' << col << j;
  }
  out << ",ks,kn,saturated_joints,sigma_min,sigma_max,damping\n";
  for (const Row& r : run.rows) {
    out << fmt::format("{:.4f},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}", r.t, r.xd.x(), r.xd.y(), r.x.x(), r.x.y(), r.error);
    for (const VectorXd* v : {&r.q, &r.qd, &r.tau, &r.tau_star}) {
      for (int j = 0; j < n; ++j) out << fmt::format(",{:.9g}", (*v)[j]);
    }
    out << fmt::format(",{:.9g},{:.9g},{},{:.9g},{:.9g},{:.9g}\n", r.ks, r.kn, r.saturated_joints, r.sigma_min,
                       r.sigma_max, r.damping);
  }
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

Series time_series(const Run& run, const std::string& label, const std::function<double(const Row&)>& f) {
  Series s{label, {}, {}, "lines"};
  for (const Row& r : run.rows) {
    s.x.push_back(r.t);
    s.y.push_back(f(r));
  }
  return s;
}

/// The seed's Figs. 3/6 (arm in the plane, joint angles), 4/7 (joint torques), 5/8 (K_s, error).
void write_plots(const Run& run, const plants::PlanarArm& arm, const std::filesystem::path& dir) {
  const std::string& name = run.summary.name;
  const std::string title = name + (run.summary.null_space_damping ? " (null-space damping, Ks0 1, Ks1 2, k0 20)"
                                                                   : " (optimal torque alone)");
  const int n = arm.dof();

  Panel plane{title + ": arm every 50 ms", "x [m]", "y [m]", false, false, {}};
  const long stride = std::max(1L, std::lround(kStickInterval / (run.rows.size() > 1 ? run.rows[1].t - run.rows[0].t : 1.0)));
  for (std::size_t i = 0; i < run.rows.size(); i += static_cast<std::size_t>(stride)) {
    Series pose{"", {0.0}, {0.0}, "linespoints lc rgb '#999999' pt 7 ps 0.4"};
    double phi = 0.0, px = 0.0, py = 0.0;
    for (int j = 0; j < n; ++j) {
      phi += run.rows[i].q[j];
      px += arm.links()[static_cast<std::size_t>(j)].length * std::cos(phi);
      py += arm.links()[static_cast<std::size_t>(j)].length * std::sin(phi);
      pose.x.push_back(px);
      pose.y.push_back(py);
    }
    plane.series.push_back(std::move(pose));
  }
  Series path{"end-effector path", {}, {}, "lines lw 2 lc rgb '#d62728'"};
  Series desired{"desired line", {kLineStart.x(), kLineGoal.x()}, {kLineStart.y(), kLineGoal.y()}, "lines dt 2 lc rgb 'black'"};
  for (const Row& r : run.rows) {
    path.x.push_back(r.x.x());
    path.y.push_back(r.x.y());
  }
  plane.series.push_back(std::move(desired));
  plane.series.push_back(std::move(path));
  plane.equal_axes = true;
  Panel angles{title + ": joint angles", "t [s]", "q [rad]", false, false, {}};
  for (int j = 0; j < n; ++j) {
    angles.series.push_back(time_series(run, fmt::format("q{}", j + 1), [j](const Row& r) { return r.q[j]; }));
  }
  write_png({plane, angles}, dir / (name + "_arm.png"), 2, 1200, 520);

  std::vector<Panel> torques;
  for (int j = 0; j < n; ++j) {
    Panel p{fmt::format("{}: joint {} torque", name, j + 1), "t [s]", "tau [N m]", false, false, {}};
    p.series.push_back(time_series(run, "tau (applied)", [j](const Row& r) { return r.tau[j]; }));
    p.series.push_back(time_series(run, "tau* (before saturation)", [j](const Row& r) { return r.tau_star[j]; }));
    const double lim = kTauMax[static_cast<std::size_t>(j)];
    p.series.push_back(time_series(run, "limits ±τ_{max}", [lim](const Row&) { return lim; }));
    p.series.back().style = "lines dt 2 lc rgb 'black'";
    p.series.push_back(time_series(run, "", [lim](const Row&) { return -lim; }));
    p.series.back().style = "lines dt 2 lc rgb 'black'";
    torques.push_back(std::move(p));
  }
  write_png(torques, dir / (name + "_torques.png"), 1, 900, 300);

  Panel ks{title + ": null-space kinetic energy", "t [s]", "K_s [J]", false, false,
           {time_series(run, "K_s", [](const Row& r) { return r.ks; })}};
  Panel kn{"null-space gain", "t [s]", "k_n [1/s]", false, false,
           {time_series(run, "k_n", [](const Row& r) { return r.kn; })}};
  Panel err{"position error", "t [s]", "|x_d - x| [m]", false, true,
            {time_series(run, "|e|", [](const Row& r) { return std::max(r.error, 1e-12); })}};
  write_png({ks, kn, err}, dir / (name + "_energy_error.png"), 1, 900, 300);
}

nlohmann::json to_json(const NullspaceRunSummary& s) {
  using nlohmann::json;
  const auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  const auto vec = [&](const VectorXd& v) {
    json a = json::array();
    for (Eigen::Index k = 0; k < v.size(); ++k) a.push_back(num(v[k]));
    return a;
  };
  return json{{"null_space_damping", s.null_space_damping},
              {"steps", s.steps},
              {"ks_max", num(s.ks_max)},
              {"ks_final", num(s.ks_final)},
              {"ks_at_move_end", num(s.ks_at_move_end)},
              {"saturated_fraction", num(s.saturated_fraction)},
              {"saturated_fraction_per_joint", vec(s.saturated_fraction_per_joint)},
              {"max_position_error_m", num(s.max_position_error_m)},
              {"final_position_error_m", num(s.final_position_error_m)},
              {"max_abs_tau_nm", vec(s.max_abs_tau)},
              {"q3_sign_changes_s", s.q3_sign_changes_s},
              {"kn_active_fraction", num(s.kn_active_fraction)},
              {"damping_active_fraction", num(s.damping_active_fraction)},
              {"min_sigma_ratio", num(s.min_sigma_ratio)},
              {"diverged", s.diverged},
              {"diverged_at_s", s.diverged ? json(s.diverged_at_s) : json(nullptr)}};
}

double manipulability(const plants::PlanarArm& arm, const VectorXd& q, plants::TaskJacobian& J) {
  arm.jacobian(q, J);
  return std::sqrt(std::max(0.0, (J * J.transpose()).determinant()));
}

}  // namespace

const std::vector<ArmPreset>& arm_presets() {
  static const std::vector<ArmPreset> presets = [] {
    const auto rods = [](std::vector<double> l, std::vector<double> m) {
      std::vector<PlanarLink> links;
      for (std::size_t i = 0; i < l.size(); ++i) links.push_back(PlanarLink::uniform_rod(l[i], m[i]));
      return links;
    };
    return std::vector<ArmPreset>{
        {"seed", "l = 0.30, 0.25, 0.15 m; m = 4.0, 2.5, 1.0 kg (make_seed_c_redundant_arm)",
         plants::make_seed_c_redundant_arm().links()},
        {"light-distal", "l = 0.30, 0.25, 0.15 m; m = 4.0, 1.5, 0.5 kg", rods({0.30, 0.25, 0.15}, {4.0, 1.5, 0.5})},
        {"heavy-distal", "l = 0.30, 0.25, 0.15 m; m = 4.0, 3.5, 2.0 kg", rods({0.30, 0.25, 0.15}, {4.0, 3.5, 2.0})},
        {"long-distal", "l = 0.25, 0.25, 0.25 m; m = 4.0, 2.5, 1.0 kg", rods({0.25, 0.25, 0.25}, {4.0, 2.5, 1.0})},
    };
  }();
  return presets;
}

const ArmPreset& arm_preset(const std::string& name) {
  std::string known;
  for (const ArmPreset& p : arm_presets()) {
    if (p.name == name) return p;
    known += (known.empty() ? "" : ", ") + p.name;
  }
  throw std::invalid_argument("unknown arm '" + name + "'; known arms: " + known);
}

VectorXd initial_configuration(const plants::PlanarArm& arm, const Vector2d& x) {
  if (arm.dof() != 3) {
    throw std::invalid_argument(fmt::format("initial_configuration: needs a 3-link arm, got {} links", arm.dof()));
  }
  const double l1 = arm.links()[0].length, l2 = arm.links()[1].length, l3 = arm.links()[2].length;
  plants::TaskJacobian J(2, 3);
  VectorXd best;
  double best_w = -1.0;
  // φ (the last link's absolute angle) on a 0.01° grid, both elbow branches of the wrist point.
  constexpr int kSamples = 36000;
  for (int i = 0; i < kSamples; ++i) {
    const double phi = -std::numbers::pi + 2.0 * std::numbers::pi * i / kSamples;
    const Vector2d w = x - l3 * Vector2d(std::cos(phi), std::sin(phi));
    const double c2 = (w.squaredNorm() - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if (std::abs(c2) > 1.0) continue;
    for (const double sign : {1.0, -1.0}) {
      const double q2 = sign * std::acos(c2);
      const double q1 = std::atan2(w.y(), w.x()) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
      const double q3 = std::remainder(phi - q1 - q2, 2.0 * std::numbers::pi);
      if (q3 >= 0.0) continue;
      VectorXd q(3);
      q << std::remainder(q1, 2.0 * std::numbers::pi), q2, q3;
      const double m = manipulability(arm, q, J);
      if (m > best_w) {
        best_w = m;
        best = q;
      }
    }
  }
  if (best_w < 0.0) {
    throw std::invalid_argument(fmt::format("initial_configuration: ({}, {}) m is out of the arm's reach", x.x(), x.y()));
  }
  return best;
}

RedundantNullspaceResult run_redundant_nullspace(const RedundantNullspaceOptions& o) {
  if (!(o.control_period_s > 0.0) || !(o.duration_s > 0.0) || o.substeps < 1) {
    throw std::invalid_argument(fmt::format(
        "redundant-nullspace: control period {} s and duration {} s must be > 0 and substeps {} >= 1",
        o.control_period_s, o.duration_s, o.substeps));
  }
  const ArmPreset& preset = arm_preset(o.arm);
  const plants::PlanarArm arm(preset.links, plants::Plane::Horizontal);
  RedundantNullspaceResult result;
  result.arm = preset.name;
  result.q0 = o.q0 ? *o.q0 : initial_configuration(arm, kLineStart);
  if (result.q0.size() != arm.dof() || !result.q0.allFinite()) {
    throw std::invalid_argument(fmt::format("redundant-nullspace: q0 needs {} finite angles, got {}", arm.dof(),
                                            result.q0.size()));
  }
  const Run sim1 = simulate(arm, result.q0, o, false, "sim1");
  const Run sim2 = simulate(arm, result.q0, o, true, "sim2");
  result.sim1 = sim1.summary;
  result.sim2 = sim2.summary;
  if (o.out_dir.empty()) return result;

  std::filesystem::create_directories(o.out_dir);
  write_csv(sim1, o.out_dir / "sim1.csv");
  write_csv(sim2, o.out_dir / "sim2.csv");
  nlohmann::json summary{
      {"experiment", "redundant-nullspace"},
      {"seed", "C: optimal torque control of a redundant arm with null-space damping"},
      {"arm", {{"name", preset.name}, {"description", preset.description}}},
      {"initial_q_rad", std::vector<double>(result.q0.data(), result.q0.data() + result.q0.size())},
      {"line_m", {{kLineStart.x(), kLineStart.y()}, {kLineGoal.x(), kLineGoal.y()}}},
      {"kp", kKp},
      {"kv", kKv},
      {"tau_max_nm", kTauMax},
      {"control_period_s", o.control_period_s},
      {"substeps", o.substeps},
      {"duration_s", o.duration_s},
      {"sim1", to_json(result.sim1)},
      {"sim2", to_json(result.sim2)}};
  {
    std::ofstream out(o.out_dir / "summary.json");
    out << summary.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + (o.out_dir / "summary.json").string());
  }
  if (o.plots) {
    if (gnuplot_available()) {
      write_plots(sim1, arm, o.out_dir);
      write_plots(sim2, arm, o.out_dir);
    } else {
      spdlog::warn("redundant-nullspace: gnuplot with PNG output is missing; no plots (install gnuplot-nox)");
    }
  }
  return result;
}

}  // namespace robosync::lab::experiments
