# The three-arm demo swarm on two DDS implementations at once: the coordinator and arm1 on
# Fast DDS, arm2 and arm3 on Cyclone DDS. They talk over standard RTPS (same type names, key,
# XCDR1 and QoS on the wire: docs/dds.md, "Cyclone DDS"), so the swarm synchronizes as on one
# vendor. `robosync sim` ignores the middleware keys (virtual time has no DDS).
name: mixed-vendor
control_period: 0.002        # s (500 Hz: three processes and a coordinator on a small machine)
duration: 8.0                # s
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
  - id: arm1                 # dds.middleware: Fast DDS
    initial: {q: [0.4, -0.3]}
  - id: arm2
    middleware: cyclonedds
    initial: {q: [-0.5, 0.6], qd: [0.5, 0.0]}
  - id: arm3
    middleware: cyclonedds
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

dds:
  middleware: fastdds        # the coordinator and every robot without its own `middleware`
