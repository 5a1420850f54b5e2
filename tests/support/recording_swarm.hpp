#pragma once

// Three PD+ arms on an impaired in-process network (delay, jitter, loss, reordering), with a
// liveliness dropout of one peer, whose first agent steps through a Recorder (unless told not
// to): the messy inputs a record must keep exactly (tests/unit/record), and what recording costs
// a step (bench/record_bench.cpp).

#include <memory>
#include <string>
#include <vector>

#include "robosync/agent/agent.hpp"
#include "robosync/control/pd_plus.hpp"
#include "robosync/control/trajectory.hpp"
#include "robosync/plants/planar_arm.hpp"
#include "robosync/plants/simulator.hpp"
#include "robosync/record/recorder.hpp"
#include "robosync/transport/sim_transport.hpp"

namespace robosync::record::test {

using Vector = Eigen::VectorXd;

inline plants::PlanarArm arm() {
  return plants::PlanarArm({plants::PlanarLink::uniform_rod(0.5, 2.0), plants::PlanarLink::uniform_rod(0.4, 1.5)},
                           plants::Plane::Vertical);
}

inline std::unique_ptr<control::JointController> controller() {
  return std::make_unique<control::PdPlusController>(std::make_unique<plants::PlanarArm>(arm()), Vector::Constant(2, 100.0),
                                                     Vector::Constant(2, 20.0));
}

struct RecordingSwarm {
  transport::SimNetwork net{7, 0.05, transport::LinkImpairment{0.002, 0.0015, 0.1, true}};
  transport::ManualClock clock;
  control::SinusoidTrajectory traj{Vector::Zero(2), Vector::Constant(2, 0.3), Vector::Constant(2, 0.5), Vector::Zero(2)};
  const std::vector<std::string> ids{"a", "b", "c"};
  std::vector<std::vector<std::string>> peers;
  std::vector<std::unique_ptr<transport::Transport>> eps;
  std::unique_ptr<Recorder> recorder;  // a's
  std::vector<std::unique_ptr<agent::Agent>> agents;
  std::vector<std::unique_ptr<plants::PlantSimulator>> plants_;
  std::vector<Vector> u;
  transport::DesiredMessage d;
  control::TrajectorySample sample = traj.make_sample();

  explicit RecordingSwarm(bool record = true) {
    for (std::size_t i = 0; i < ids.size(); ++i) {
      std::vector<std::string> p;
      for (const auto& id : ids) {
        if (id != ids[i]) p.push_back(id);
      }
      peers.push_back(p);
      eps.push_back(net.connect(ids[i], p));
      const transport::Clock* c = &clock;
      transport::Transport* t = eps.back().get();
      if (i == 0 && record) {
        RecordHeader h;
        h.mode = "sim";
        h.robot_id = ids[i];
        h.peer_ids = p;
        h.dof = 2;
        h.dim = 2;
        recorder = std::make_unique<Recorder>(clock, *eps.back(), h);
        c = &recorder->clock();
        t = &recorder->transport();
      }
      agents.push_back(std::make_unique<agent::Agent>(*c, *t, controller(), std::vector<Vector>(2, Vector::Ones(2)),
                                                      agent::AgentOptions{}, traj.clone(), 0));
      plants_.push_back(std::make_unique<plants::PlantSimulator>(
          std::make_unique<plants::PlanarArm>(arm()),
          plants::JointState{Vector::Constant(2, 0.1 * static_cast<double>(i)), Vector::Zero(2)}, 2));
    }
    u.assign(agents.size(), Vector::Zero(2));
    d.q = d.qd = d.qdd = Vector::Zero(2);
  }

  /// One control period; returns a's frame (empty when it could not be encoded or a does not record).
  /// `a_status`: what a's hardware says of its measurement this period.
  std::string_view period(long k, agent::MeasurementStatus a_status = agent::MeasurementStatus::Fresh) {
    const transport::TimeNs now = k * 1'000'000;
    clock.set(now);
    net.set_offline("c", k >= 300 && k < 450);  // a dropout: c leaves a's coupling and rejoins
    traj.evaluate(transport::to_seconds(now), sample);
    d.sequence = static_cast<std::uint64_t>(k + 1);
    d.source_time = now;
    d.q = sample.pos;
    d.qd = sample.vel;
    d.qdd = sample.acc;
    net.coordinator().publish_desired(d);
    net.deliver_until(now);
    std::string_view frame;
    for (std::size_t i = 0; i < agents.size(); ++i) {
      const auto& s = plants_[i]->state();
      const agent::Measurement m{&s.q, &s.qd, &plants_[i]->acceleration(),
                                 i == 0 ? a_status : agent::MeasurementStatus::Fresh};
      if (i == 0 && recorder) recorder->begin_step(k, now, m);
      agents[i]->step(m, u[i]);
      if (i == 0 && recorder) frame = recorder->end_step();
      plants_[i]->advance(u[i], 0.001);
    }
    return frame;
  }
};

}  // namespace robosync::record::test
