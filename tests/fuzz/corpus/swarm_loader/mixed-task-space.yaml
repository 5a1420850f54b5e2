# A mixed swarm: two seed-B SCARA arms (2-DOF, non-redundant) and two seed-C redundant arms
# (3-DOF) coupled in task space, x_ri = x_d − Σ K_ij (x_i − x_j) on the planar end-effector, each
# tracking its own x_ri with seed C's optimal torque controller (docs/task-space.md). The arms
# have different joint counts, link lengths and dynamics; only their end-effectors are coupled.
# The bases share one origin (the plane's coordinates are the swarm's), the end-effectors start
# 5–16 cm apart and off the path, and the path lies where both kinds of arm reach comfortably.
name: mixed-task-space
control_period: 0.001
duration: 4.0
integration_substeps: 4
log_every: 10
robots:
  - id: scara1
    plant: {type: seed_b_scara}
    controller: {type: optimal_torque, kp: 900, kv: 60, tau_max: [100, 40]}
    initial: {q: [0.0, 1.6]}
  - id: scara2
    plant: {type: seed_b_scara}
    controller: {type: optimal_torque, kp: 900, kv: 60, tau_max: [100, 40]}
    initial: {q: [-0.3, 1.9]}
  - id: redundant1
    plant: {type: seed_c_redundant}
    controller:
      type: optimal_torque
      kp: 900
      kv: 60
      tau_max: [200, 50, 10]
      null_space: {ks0: 0.0, ks1: 0.0001, k0: 20}
    initial: {q: [-1.19, 2.045, 0.345]}
  - id: redundant2
    plant: {type: seed_c_redundant}
    controller:
      type: optimal_torque
      kp: 900
      kv: 60
      tau_max: [200, 50, 10]
      null_space: {ks0: 0.0, ks1: 0.0001, k0: 20}
    initial: {q: [-0.953, 2.174, 0.279]}
coupling: {space: task, topology: all-to-all, gain: 0.5}
trajectory: {type: line, start: [0.30, 0.10], goal: [0.20, -0.20], max_speed: 0.2, accel_time: 0.3}
