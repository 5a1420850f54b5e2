name: fuzz-limits
control_period: 0.002
duration: 1.0
defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {length: 0.5, [0.1, 0.2]}
  limits: {q_min: -2.0, q_max: [2.0, .inf], qd_max: 5.0}
robots:
  - id: arm1
  - id: arm2
    limits: {qd_max: [3, 4]}
agent:
  sample_bounds: {position: 10, velocity: 100, acceleration: 1e4}
  peer_timeout: 0.05
coupling: {topology: ring, gain: [1.0, 0.5]}
trajectory: {type: quintic, start: [0, 0], goal: [0.5, 0.3], move_time: 0.8}
network:
  default: {de005, loss: 0.Ð1}
dds: {domain: 7, lease: 0.2}
