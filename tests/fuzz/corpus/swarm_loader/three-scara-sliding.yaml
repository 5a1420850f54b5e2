# Three seed-B SCARA arms (Table 1 plant with its servo model) under seed B's hierarchical
# sliding-mode controller with a dead-band, each tracking its coupled reference q_ri (seed A).
# The arms start apart and off the switching line, so each first runs the hierarchy (link 2 on
# proportional control until |s_1| < epsilon), then they synchronize and make the seed's kind of
# move: a rest-to-rest quintic (docs/scara-sliding-mode.md explains the choices).
name: three-scara-sliding
control_period: 0.001   # the seed's 1 ms
duration: 5.0
defaults:
  plant: {type: seed_b_scara}
  controller:
    type: sliding_mode          # every gain defaults to the seed's Table 3 value
    dead_band_width: 0.0005     # the seed's narrow dead-band (Fig. 4a); M_d = -0.5
robots:
  - {id: scara1, initial: {q: [0.0, 0.0]}}
  - {id: scara2, initial: {q: [0.1, -0.1]}}
  - {id: scara3, initial: {q: [-0.1, 0.05]}}
coupling: {topology: all-to-all, gain: 0.2}
trajectory: {type: quintic, start: [0, 0], goal: [1.0, 0.5], move_time: 2.0}
