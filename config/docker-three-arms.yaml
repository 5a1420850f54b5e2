# The demo swarm of docs/docker.md: config/three-arms-pdplus.yaml's three arms at 200 Hz, for
# containers (docker/demo.sh, `robosync compose`). In a container a control loop wakes up later
# than on the host (docs/docker.md, "Rate"), so the rate is modest, with gains stable at it:
# three-arms-pdplus's kp 100, kd 20 diverge at 200 Hz (robosync sim: within 0.1 s), and so does
# kd 10; kp 25, kd 5 converge (sync error below 1e-3 rad after 1.9 s, also with 5 ms + 5 ms
# jitter and 5 % loss in sim), and still do with kd 9. `robosync compose` rewrites the dds
# section for the containers' network; here it says what `robosync launch` would use.
name: docker-three-arms
control_period: 0.005        # s: 200 Hz
duration: 10.0               # s
integration_substeps: 4      # RK4 steps per control period
seed: 1
log_every: 2                 # CSV row every 2 control periods (100 Hz)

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
    kp: [25, 25]
    kd: [5, 5]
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

dds:
  domain: 160
  lease: 0.5                 # s: a killed container's agent leaves its peers' coupling after this
runtime:
  ready_timeout: 60          # s: containers start one after another on a busy host
  start_delay: 0.5
