# Three identical 2-link arms in a vertical plane, mutually synchronized (seed A) with PD+ on
# the coupled reference, all-to-all coupling, a sinusoidal q_d. Different initial states: the
# swarm first pulls together, then tracks q_d as one.
name: three-arms-pdplus
control_period: 0.001        # s
duration: 10.0               # s
integration_substeps: 2      # RK4 steps per control period
seed: 1
log_every: 10                # CSV row every 10 control periods

defaults:
  plant:
    type: planar
    plane: vertical
    gravity: 9.81
    links:
      - {length: 0.50, mass: 2.0, com: 0.25, inertia: 0.042, friction: 0.10}
      - {length: 0.40, mass: 1.5, com: 0.20, inertia: 0.020, friction: 0.05}
  controller:
    type: pdplus
    kp: [100, 100]
    kd: [20, 20]
    acceleration: implicit

robots:
  - id: arm1
    initial: {q: [0.4, -0.3]}
  - id: arm2
    initial: {q: [-0.5, 0.6], qd: [0.5, 0.0]}
  - id: arm3
    initial: {q: [0.1, 0.9]}

coupling:
  topology: all-to-all
  gain: [1.0, 1.0]
  missing_peer: drop

trajectory:
  type: sinusoid
  offset: [0.0, 0.2]
  amplitude: [0.5, 0.3]
  frequency: [0.25, 0.4]   # Hz
  phase: [0.0, 1.5708]
