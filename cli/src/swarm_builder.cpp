#include <stdexcept>

#include "robosync/cli/swarm_spec.hpp"

namespace robosync::cli {

std::unique_ptr<plants::RigidBodyModel> make_plant(const PlantSpec& spec) {
  return std::make_unique<plants::PlanarArm>(spec.links, spec.plane, spec.gravity);
}

std::unique_ptr<control::JointController> make_controller(const RobotSpec& robot) {
  if (robot.controller.type == "sliding_mode") {
    // Seed B's controller knows only its per-joint model (3), never the plant's full model.
    if (robot.plant.links.size() != 2) {
      throw std::invalid_argument("sliding_mode is seed B's 2-DOF controller; this plant has " +
                                  std::to_string(robot.plant.links.size()) + " joints");
    }
    return std::make_unique<control::SlidingModeController>(robot.controller.sliding);
  }
  if (robot.controller.type != "pdplus") throw std::invalid_argument("unknown controller type '" + robot.controller.type + "'");
  // The controller gets its own copy of the model: an exact model of the simulated plant.
  return std::make_unique<control::PdPlusController>(make_plant(robot.plant), robot.controller.kp, robot.controller.kd,
                                                     robot.controller.acceleration);
}

std::unique_ptr<control::Trajectory> make_trajectory(const TrajectorySpec& spec, int dof) {
  if (spec.type == "sinusoid") {
    return std::make_unique<control::SinusoidTrajectory>(spec.offset, spec.amplitude, spec.frequency, spec.phase);
  }
  if (spec.type == "quintic") return std::make_unique<control::QuinticTrajectory>(spec.start, spec.goal, spec.move_time);
  if (spec.type == "hold") {
    const Vector zero = Vector::Zero(dof);
    return std::make_unique<control::SinusoidTrajectory>(spec.start, zero, zero, zero);
  }
  throw std::invalid_argument("unknown trajectory type '" + spec.type + "'");
}

control::CouplingGraph make_coupling_graph(const SwarmSpec& swarm) {
  const int p = static_cast<int>(swarm.robots.size());
  const int n = swarm.dof();
  const auto& c = swarm.coupling;
  if (c.topology == "all-to-all") return control::CouplingGraph::all_to_all(p, c.gain);
  if (c.topology == "ring") return control::CouplingGraph::ring(p, c.gain);
  if (c.topology == "star") return control::CouplingGraph::star(p, swarm.index_of(c.center), c.gain);
  control::CouplingGraph g(p, n);
  if (c.topology == "explicit") {
    for (const auto& e : c.edges) g.add_edge(swarm.index_of(e.robot), swarm.index_of(e.peer), e.gain);
  }
  return g;
}

}  // namespace robosync::cli
