// One PD+ step of a two-link arm with robosync's installed control and plant libraries, then a
// second of closed-loop motion: prints the torque and the tracking error it ended with.
#include <cmath>
#include <cstdio>
#include <memory>

#include "robosync/control/coupling.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/plants/simulator.hpp"

int main() {
  using robosync::plants::PlanarArm;
  using robosync::plants::PlanarLink;
  auto arm = [] {
    return std::make_unique<PlanarArm>(std::vector<PlanarLink>{PlanarLink::uniform_rod(0.5, 2.0), PlanarLink::uniform_rod(0.4, 1.5)},
                                       robosync::plants::Plane::Vertical);
  };
  robosync::control::PdPlusController pd(arm(), Eigen::Vector2d(100, 100), Eigen::Vector2d(20, 20));
  robosync::plants::PlantSimulator plant(arm(), robosync::plants::JointState{Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d::Zero()}, 1);

  robosync::control::CoupledReference ref(2);
  ref.q = Eigen::Vector2d(0.0, 0.0);
  ref.qd.setZero();
  ref.qdd_base.setZero();
  ref.own_accel_gain.setZero();
  Eigen::VectorXd u(2), qdd(2), q = plant.state().q, qd = plant.state().qd;
  const double dt = 0.001;
  for (int k = 0; k < 1000; ++k) {
    q = plant.state().q;
    qd = plant.state().qd;
    robosync::control::ControlInput in{k * dt, &q, &qd, nullptr, &ref};
    if (pd.update(in, u, qdd) != robosync::control::ControlStatus::Ok) return 1;
    if (k == 0) std::printf("first torque: %.6f %.6f\n", u[0], u[1]);
    plant.advance(u, dt);
  }
  const double error = (plant.state().q - ref.q).norm();
  std::printf("tracking error after 1 s: %.3e rad (%s)\n", error, pd.describe().c_str());
  return std::isfinite(error) && error < 0.05 ? 0 : 2;
}
