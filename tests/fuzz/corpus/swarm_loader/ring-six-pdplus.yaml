# Six 2-link vertical arms in a ring (each coupled to its two neighbours), on a network with a
# few milliseconds of delay, jitter and 2 % loss per link.
name: ring-six-pdplus
control_period: 0.001
duration: 12.0
integration_substeps: 2
seed: 7
log_every: 10

defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {length: 0.50, mass: 2.0, com: 0.25, inertia: 0.042, friction: 0.10}
      - {length: 0.40, mass: 1.5, com: 0.20, inertia: 0.020, friction: 0.05}
  controller:
    type: pdplus
    kp: [100, 100]
    kd: [20, 20]

robots:
  - {id: arm1, initial: {q: [0.6, -0.4]}}
  - {id: arm2, initial: {q: [-0.4, 0.5]}}
  - {id: arm3, initial: {q: [0.2, 0.9]}}
  - {id: arm4, initial: {q: [-0.7, -0.2]}}
  - {id: arm5, initial: {q: [0.0, 0.0], qd: [1.0, -1.0]}}
  - {id: arm6, initial: {q: [0.3, 0.3]}}

coupling:
  topology: ring
  gain: 1.5

trajectory:
  type: sinusoid
  offset: [0.0, 0.2]
  amplitude: [0.5, 0.3]
  frequency: [0.25, 0.4]
  phase: [0.0, 1.5708]

agent:
  peer_timeout: 0.05
  rejoin_blend: 0.2
  peer_prediction: reference

network:
  lease: 0.1
  default: {delay: 0.002, jitter: 0.001, loss: 0.02}
