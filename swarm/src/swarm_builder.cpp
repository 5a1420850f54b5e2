#include <algorithm>
#include <stdexcept>

#include "robosync/swarm/swarm_spec.hpp"

namespace robosync::swarm {

std::unique_ptr<plants::RigidBodyModel> make_plant(const PlantSpec& spec) {
  return std::make_unique<plants::PlanarArm>(spec.links, spec.plane, spec.gravity);
}

std::unique_ptr<control::JointController> make_controller(const RobotSpec& robot) {
  if (robot.controller.type == "optimal_torque") {
    throw std::invalid_argument("optimal_torque tracks the end-effector: it runs only in a task-space swarm");
  }
  if (robot.controller.type == "sliding_mode") {
    // Seed B's law knows only its per-joint model (3); the arm's model (an exact copy of the
    // simulated plant, as for pdplus) serves only the acceleration it publishes to its peers.
    if (robot.plant.links.size() != 2) {
      throw std::invalid_argument("sliding_mode is seed B's 2-DOF controller; this plant has " +
                                  std::to_string(robot.plant.links.size()) + " joints");
    }
    return std::make_unique<control::SlidingModeController>(robot.controller.sliding, make_plant(robot.plant));
  }
  if (robot.controller.type != "pdplus") throw std::invalid_argument("unknown controller type '" + robot.controller.type + "'");
  // The controller gets its own copy of the model: an exact model of the simulated plant.
  return std::make_unique<control::PdPlusController>(make_plant(robot.plant), robot.controller.kp, robot.controller.kd,
                                                     robot.controller.acceleration);
}

std::unique_ptr<control::CoupledTracker> make_tracker(const RobotSpec& robot, control::CouplingSpace space) {
  if (space == control::CouplingSpace::Joint) return std::make_unique<control::JointSpaceTracker>(make_controller(robot));
  if (robot.controller.type != "optimal_torque") {
    throw std::invalid_argument("'" + robot.controller.type + "' is a joint-space controller; a task-space swarm needs optimal_torque");
  }
  // As for pdplus, the controller's model is an exact copy of the simulated plant.
  return std::make_unique<control::TaskSpaceTracker>(
      std::make_unique<control::OptimalTorqueController>(make_plant(robot.plant), robot.controller.optimal));
}

std::unique_ptr<control::Trajectory> make_trajectory(const TrajectorySpec& spec, int dim) {
  if (spec.type == "sinusoid") {
    return std::make_unique<control::SinusoidTrajectory>(spec.offset, spec.amplitude, spec.frequency, spec.phase);
  }
  if (spec.type == "quintic") return std::make_unique<control::QuinticTrajectory>(spec.start, spec.goal, spec.move_time);
  if (spec.type == "hold") {
    const Vector zero = Vector::Zero(dim);
    return std::make_unique<control::SinusoidTrajectory>(spec.start, zero, zero, zero);
  }
  if (spec.type == "line") {
    if (dim != 2 || spec.start.size() != 2 || spec.goal.size() != 2) {
      throw std::invalid_argument("a line runs in the 2-D task plane");
    }
    return std::make_unique<control::TrapezoidalLineTrajectory>(control::Vector2(spec.start[0], spec.start[1]),
                                                                control::Vector2(spec.goal[0], spec.goal[1]),
                                                                spec.max_speed, spec.accel_time);
  }
  throw std::invalid_argument("unknown trajectory type '" + spec.type + "'");
}

control::CouplingGraph make_coupling_graph(const SwarmSpec& swarm) {
  const int p = static_cast<int>(swarm.robots.size());
  const int n = swarm.dim();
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

transport::LinkImpairment link_impairment(const SwarmSpec& swarm, const std::string& from, const std::string& to) {
  transport::LinkImpairment l = swarm.network.default_link;
  for (const auto& o : swarm.network.links) {
    if (o.from == from && o.to == to) l = o.impairment;
  }
  return l;
}

transport::InboundImpairment inbound_impairment(const SwarmSpec& swarm, int robot, const std::vector<std::string>& peer_ids) {
  const std::string& me = swarm.robots.at(static_cast<std::size_t>(robot)).id;
  transport::InboundImpairment c;
  c.seed = swarm.seed;
  std::size_t capacity = 16;
  for (const auto& peer : peer_ids) {
    c.peers.push_back(link_impairment(swarm, peer, me));
    capacity = std::max(capacity, transport::held_capacity(c.peers.back(), swarm.control_period_s));
  }
  c.desired = link_impairment(swarm, transport::SimNetwork::kCoordinatorId, me);
  c.capacity = std::max(capacity, transport::held_capacity(c.desired, swarm.control_period_s));
  for (const auto& d : swarm.network.dropouts) {
    if (d.robot == me) c.offline.push_back({transport::from_seconds(d.from_s), transport::from_seconds(d.to_s)});
  }
  return c;
}

}  // namespace robosync::swarm
