# The three-arms-pdplus swarm with two arms behind ros2_control's topics (docs/hardware.md):
# arm1 is simulated by its own agent, arm2 and arm3 are driven through a driver's joint_states
# and a forward effort controller's commands. `robosync launch` starts a robosync-robot for each
# (robot_process: true), a simulated driver speaking exactly those topics; with a real arm, drop
# robot_process and point joint_states, commands and joints at its controller_manager.
# `robosync sim` models each driver's measurement delay (measurement_delay, default one period).
# K_d is 10, not the 20 of three-arms-pdplus: a driver adds its measurement's age and its
# command's hold to the loop (about 1-2 ms at 1 kHz, docs/hardware.md), and the velocity loop of
# these light arms tolerates about (pi/2) lambda_min(M) / K_d of delay: 1.3 ms with K_d = 20
# (`robosync sim` diverges from 1.5 ms on), 3 ms and more with K_d = 10.
name: external-hardware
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
    kd: [10, 10]
    acceleration: implicit

robots:
  - id: arm1
    initial: {q: [0.4, -0.3]}
  - id: arm2
    initial: {q: [-0.5, 0.6], qd: [0.5, 0.0]}
    plant:
      type: planar
      plane: vertical
      gravity: 9.81
      links:
        - {length: 0.50, mass: 2.0, com: 0.25, inertia: 0.042, friction: 0.10}
        - {length: 0.40, mass: 1.5, com: 0.20, inertia: 0.020, friction: 0.05}
      hardware: ros2_control
      robot_process: true
      ros2_control:
        joints: [shoulder, elbow]       # the driver's names; matched by name, not by order
        measurement_timeout: 0.01       # s: older, and the agent trips its safe stop
  - id: arm3
    initial: {q: [0.1, 0.9]}
    plant:
      type: planar
      plane: vertical
      gravity: 9.81
      links:
        - {length: 0.50, mass: 2.0, com: 0.25, inertia: 0.042, friction: 0.10}
        - {length: 0.40, mass: 1.5, com: 0.20, inertia: 0.020, friction: 0.05}
      hardware: ros2_control
      robot_process: true
      ros2_control:
        joint_states: /arm3/joint_states
        commands: /arm3/forward_effort_controller/commands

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
