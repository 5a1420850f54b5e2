# Three seed-C redundant arms (3-DOF in the plane: one degree of redundancy each) coupled in task
# space and tracking a circle with their end-effectors: x_ri = x_d − Σ K_ij (x_i − x_j), each
# tracked by seed C's optimal torque controller with null-space damping (docs/task-space.md).
# The arms start at rest 9–17 cm apart, in different postures; the circle (radius 0.1 m around
# (0.4, 0) m, 4 s per turn) stays 0.3–0.5 m from the bases, well inside the 0.70 m reach.
name: three-redundant
control_period: 0.001
duration: 6.0
integration_substeps: 4
log_every: 10
defaults:
  plant: {type: seed_c_redundant}
  controller:
    type: optimal_torque
    kp: 900                   # ω_n = 30 rad/s, critically damped (k_v = 2 ω_n)
    kv: 60
    tau_max: [200, 50, 10]    # seed C's limits [N m]
    # Seed C's eq. (28) schedule with Ks0 = 0: damping always on, at its full k0 above 0.1 mJ of
    # null-space kinetic energy. The seed's 1–2 J leave these slow motions undamped
    # (docs/task-space.md, "Null-space damping in a swarm").
    null_space: {ks0: 0.0, ks1: 0.0001, k0: 20}
robots:
  - {id: red1, initial: {q: [-0.881, 1.727, -0.546]}}   # x = (0.50, 0.00) m, on the circle's start
  - {id: red2, initial: {q: [-0.864, 1.730, 0.033]}}    # x = (0.45, 0.08) m
  - {id: red3, initial: {q: [-0.740, 1.499, -0.959]}}   # x = (0.55, -0.06) m
coupling: {space: task, topology: ring, gain: 0.5}
trajectory:
  type: sinusoid              # in task space: x_d(t) = offset + amplitude ⊙ sin(2π f t + phase) [m]
  offset: [0.40, 0.0]
  amplitude: [0.10, 0.10]
  frequency: [0.25, 0.25]
  phase: [1.5707963267948966, 0.0]
