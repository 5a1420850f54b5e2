# The three-arm demo on an impaired network, in `robosync sim` and, with apply_to_dds, in real
# runs over DDS alike: 10 ms one way, 2 ms jitter and 5 % loss on every link (the coordinator's
# q_d stream too). 200 Hz with gains for 200 Hz (the demo's kp 100, kd 20 are for 1 kHz), and
# peers used up to 0.2 s old, so a sweep of the delay (docs/impairment.md) sees the coupling
# degrade rather than peers drop out at the default 50 ms peer_timeout.
name: three-arms-impaired
control_period: 0.005
duration: 10.0
integration_substeps: 2
seed: 5
log_every: 4

defaults:
  plant:
    type: planar
    plane: vertical
    links:
      - {length: 0.50, mass: 2.0, com: 0.25, inertia: 0.042, friction: 0.10}
      - {length: 0.40, mass: 1.5, com: 0.20, inertia: 0.020, friction: 0.05}
  controller:
    type: pdplus
    kp: [30, 30]
    kd: [6, 6]

# The arms start within 0.05 rad of q_d(0) = [0, 0.5] at rest (q̇_d(0) is not zero): the
# start-up transient is short, so a sweep's errors are the network's, not the initial offsets'.
robots:
  - {id: arm1, initial: {q: [0.05, 0.50]}}
  - {id: arm2, initial: {q: [-0.05, 0.52]}}
  - {id: arm3, initial: {q: [0.0, 0.46]}}

coupling:
  topology: all-to-all
  gain: [1.0, 1.0]

trajectory:
  type: sinusoid
  offset: [0.0, 0.2]
  amplitude: [0.5, 0.3]
  frequency: [0.25, 0.4]
  phase: [0.0, 1.5708]

agent:
  peer_timeout: 0.2
  desired_timeout: 0.1

network:
  apply_to_dds: true
  default: {delay: 0.010, jitter: 0.002, loss: 0.05}

dds:
  lease: 0.5

runtime:
  ready_timeout: 30
  start_delay: 0.3
