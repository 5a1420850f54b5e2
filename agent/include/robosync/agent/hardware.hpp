#pragma once

// The seam between an agent and its arm (docs/hardware.md): ros2_control's hardware_interface
// reduced to what a control step needs. activate()/deactivate() are its lifecycle, read() hands
// the step its measurement and says how fresh it is, write() takes the step's command. The arm
// the agent simulates itself (`hardware: sim`) is one implementation; a driver reached over
// ros2_control's topics (`hardware: ros2_control`, robosync/ros2/ros2_control_hardware.hpp) is
// another; a vendor SDK would be a third.

#include <memory>
#include <string>
#include <vector>

#include "robosync/agent/agent.hpp"
#include "robosync/plants/simulator.hpp"

namespace robosync::agent {

class Hardware {
 public:
  virtual ~Hardware() = default;
  [[nodiscard]] virtual int dof() const noexcept = 0;
  /// ros2_control's on_activate: read() and write() are called every control period from now
  /// on. Not real-time; throws std::runtime_error when the hardware cannot start.
  virtual void activate(TimeNs now) = 0;
  /// on_deactivate: no command any more (the driver's own stop takes the arm). Idempotent.
  virtual void deactivate(TimeNs now) noexcept = 0;
  /// ros2_control's read(): the measurement for the step at `now` (CLOCK_MONOTONIC) into `m`,
  /// whose vectors point into the hardware until the next read(); m.status says how fresh it
  /// is. Real-time safe: noexcept, and no allocation in robosync's code once running (tested
  /// for SimulatedHardware; a middleware's own calls are the vendor's).
  virtual void read(TimeNs now, Measurement& m) noexcept = 0;
  /// write(): the step's command `u` in the controller's units (the plant model's input gain
  /// turns it into joint effort, τ = K u). Real-time safe.
  virtual void write(TimeNs now, const Vector& u) noexcept = 0;
  /// Why the last read() was Stale or Fault, for the log; empty otherwise. Not real-time.
  [[nodiscard]] virtual std::string problem() const = 0;
};

/// The arm simulated inside the agent's process. It lives in real time, as a physical one would:
/// read() first moves it under the command held since the last write() for as long as actually
/// passed since the last read() (a late step means a longer zero-order hold, not a slower
/// world), in RK4 steps no longer than the nominal period. Always Fresh.
class SimulatedHardware final : public Hardware {
 public:
  SimulatedHardware(std::unique_ptr<plants::RigidBodyModel> model, plants::JointState initial, int substeps,
                    double control_period_s);
  [[nodiscard]] int dof() const noexcept override { return static_cast<int>(u_.size()); }
  void activate(TimeNs now) override;
  void deactivate(TimeNs now) noexcept override;
  void read(TimeNs now, Measurement& m) noexcept override;
  void write(TimeNs now, const Vector& u) noexcept override;
  [[nodiscard]] std::string problem() const override { return {}; }
  [[nodiscard]] plants::PlantSimulator& plant() noexcept { return plant_; }
  [[nodiscard]] const plants::PlantSimulator& plant() const noexcept { return plant_; }

 private:
  plants::PlantSimulator plant_;
  double period_s_;
  Vector u_;
  TimeNs last_read_ = 0;
  bool active_ = false;
};

/// The measurement an external hardware would hand a step `delay` after it was taken, for
/// `robosync sim` (docs/hardware.md, "What the delay costs"): push() the arm's true state once
/// per control period, read the state of `delay` earlier, linearly interpolated between periods
/// (the initial state before the first). Storage sized at construction; no allocation after.
class MeasurementDelay {
 public:
  MeasurementDelay(int dof, double delay_s, double period_s);
  void push(const Vector& q, const Vector& qd, const Vector& qdd) noexcept;
  /// The delayed state, as of the last push(); valid until the next push().
  [[nodiscard]] Measurement measurement() const noexcept { return {&q_, &qd_, &qdd_, MeasurementStatus::Fresh}; }
  [[nodiscard]] double delay_s() const noexcept { return delay_s_; }

 private:
  double delay_s_;
  std::size_t whole_;  // periods in the delay, rounded down
  double fraction_;    // the rest, in periods
  std::vector<Vector> q_hist_, qd_hist_, qdd_hist_;  // ring of whole_ + 2 entries
  std::size_t head_ = 0, size_ = 0;
  Vector q_, qd_, qdd_;
};

}  // namespace robosync::agent
