# The three-arm swarm on an impaired network: 5 ms delay with 4 ms jitter and reordering on
# every link, 10 % loss into arm3, and arm2 cut off from the network between 4 s and 6 s.
# While it is gone arm1 and arm3 drop it from their coupling and arm2 tracks its own copy of
# q_d; when it returns it is blended back in over rejoin_blend.
name: three-arms-dropout
control_period: 0.001
duration: 10.0
integration_substeps: 2
seed: 3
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
  - {id: arm1, initial: {q: [0.4, -0.3]}}
  - {id: arm2, initial: {q: [-0.5, 0.6]}}
  - {id: arm3, initial: {q: [0.1, 0.9]}}

coupling:
  topology: all-to-all
  gain: 1.0

trajectory:
  type: sinusoid
  offset: [0.0, 0.2]
  amplitude: [0.5, 0.3]
  frequency: [0.25, 0.4]
  phase: [0.0, 1.5708]

agent:
  peer_timeout: 0.05
  desired_timeout: 0.02
  rejoin_blend: 0.3

network:
  lease: 0.05
  default: {delay: 0.005, jitter: 0.004, reorder: true}
  links:
    - {from: arm1, to: arm3, loss: 0.1}
    - {from: arm2, to: arm3, loss: 0.1}
  dropouts:
    - {robot: arm2, from: 4.0, to: 6.0}
