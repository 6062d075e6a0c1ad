# A double pendulum: two links on revolute joints, the second about a skew axis, no propellers.
# A model that is not a multirotor, to show that ttgen takes any tree of rigid bodies
# (format: models/twist_tilt.yaml). Link frames hang from their pivots; at q = 0 the links
# point down -z. Units: SI.
name: double_pendulum
gravity: g0

bodies:
  - name: link1
    parent: world
    joint: {type: revolute, axis: [0, 1, 0], coordinate: q1, actuated: true, torque_limit: tau_max}
    mass: m1
    com: [d1_x, d1_y, -l1/2]
    inertia: [[I1_xx, I1_xy, 0], [I1_xy, I1_yy, 0], [0, 0, I1_zz]]
  # The elbow's axis lies in the link's x-y plane, 53.13 degrees from y (a unit axis that is not
  # a frame axis).
  - name: link2
    parent: link1
    origin: [0, 0, -l1]
    joint: {type: revolute, axis: [0.6, 0.8, 0], coordinate: q2, actuated: true, torque_limit: tau_max}
    mass: m2
    com: [0, 0, -l2/2]
    inertia: [[I2_xx, 0, 0], [0, I2_yy, 0], [0, 0, I2_zz]]

variants:
  two_links: {}
  one_link: {remove: [link2]}

parameter_sets:
  # Slender rods (I = m l^2 / 12 about the transverse axes), CoMs on the links' axes.
  rods:
    g0: 9.81
    tau_max: 5
    l1: 0.5
    l2: 0.4
    m1: 1.2
    m2: 0.8
    d1_x: 0
    d1_y: 0
    I1_xx: 0.025
    I1_yy: 0.025
    I1_zz: 0.0006
    I1_xy: 0
    I2_xx: 0.010667
    I2_yy: 0.010667
    I2_zz: 0.0004
  # The same with the first link's CoM off its axis and a product of inertia (as a CAD export).
  offset:
    inherit: rods
    d1_x: 0.012
    d1_y: -0.008
    I1_xy: 0.0011
    I1_zz: 0.004
