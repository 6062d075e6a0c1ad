# A 7-DOF serial arm with the shape and approximate parameters of a KUKA LBR iiwa 14 R820, on a
# fixed base (format: models/twist_tilt.yaml). Not a manufacturer's model: a test of ttgen on a
# realistic industrial arm.
#
# Where the numbers come from (all approximate):
#  - geometry, masses, CoMs and principal inertias: the public iiwa14 URDF (IFL-CAMP iiwa_stack,
#    iiwa_description/urdf/iiwa14.xacro). Its joint spacing gives the published DH lengths:
#    base to shoulder d1 + d2 = 0.36, shoulder to elbow d3 + d4 = 0.42, elbow to wrist
#    d5 + d6 = 0.4, wrist to flange d7 + 0.045 = 0.126 (the flange itself is no body here).
#  - the URDF's link frames are rotated (each joint axis is its local z); here every body frame
#    stays parallel to the base frame at q = 0 (the arm straight up along +z), so the joint axes are
#    z, +y, z, -y, z, +y, z as the URDF's axes are at q = 0, and the URDF's CoMs and tensors are
#    re-expressed in these frames (a permutation and sign change of the axes, so the same values).
#  - products of inertia: the URDF's tensors are diagonal; the `urdf` set adds small products of
#    the size a CAD export shows (illustrative values, not measured), `simple` sets them to 0.
#  - torque limits: the iiwa 14 R820 data sheet (320, 320, 176, 176, 110, 40, 40 N m); ranges: the
#    data sheet's axis ranges (+-170, +-120, +-170, +-120, +-170, +-120, +-175 deg) in radians.
# Frames: body k's frame is at joint k's pivot; d<k> is that pivot in body k-1's frame (the base
# for k = 1). c<k>_* is body k's CoM and I<k>_* its inertia about the CoM, both in body k's frame.
# Units: SI (kg, m, kg m^2, rad, N m).
name: iiwa_arm
gravity: g0                 # acts along -z of the inertial frame N

bodies:
  - name: link1
    parent: world
    origin: [0, 0, d1]
    joint: {type: revolute, axis: [0, 0, 1], coordinate: q1, actuated: true, torque_limit: tau1_max, range: [-2.9670597, 2.9670597]}
    mass: m1
    com: [c1_x, c1_y, c1_z]
    inertia: [[I1_xx, I1_xy, I1_xz], [I1_xy, I1_yy, I1_yz], [I1_xz, I1_yz, I1_zz]]
  - name: link2
    parent: link1
    origin: [0, 0, d2]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: q2, actuated: true, torque_limit: tau2_max, range: [-2.0943951, 2.0943951]}
    mass: m2
    com: [c2_x, c2_y, c2_z]
    inertia: [[I2_xx, I2_xy, I2_xz], [I2_xy, I2_yy, I2_yz], [I2_xz, I2_yz, I2_zz]]
  - name: link3
    parent: link2
    origin: [0, 0, d3]
    joint: {type: revolute, axis: [0, 0, 1], coordinate: q3, actuated: true, torque_limit: tau3_max, range: [-2.9670597, 2.9670597]}
    mass: m3
    com: [c3_x, c3_y, c3_z]
    inertia: [[I3_xx, I3_xy, I3_xz], [I3_xy, I3_yy, I3_yz], [I3_xz, I3_yz, I3_zz]]
  - name: link4
    parent: link3
    origin: [0, 0, d4]
    joint: {type: revolute, axis: [0, -1, 0], coordinate: q4, actuated: true, torque_limit: tau4_max, range: [-2.0943951, 2.0943951]}
    mass: m4
    com: [c4_x, c4_y, c4_z]
    inertia: [[I4_xx, I4_xy, I4_xz], [I4_xy, I4_yy, I4_yz], [I4_xz, I4_yz, I4_zz]]
  - name: link5
    parent: link4
    origin: [0, 0, d5]
    joint: {type: revolute, axis: [0, 0, 1], coordinate: q5, actuated: true, torque_limit: tau5_max, range: [-2.9670597, 2.9670597]}
    mass: m5
    com: [c5_x, c5_y, c5_z]
    inertia: [[I5_xx, I5_xy, I5_xz], [I5_xy, I5_yy, I5_yz], [I5_xz, I5_yz, I5_zz]]
  - name: link6
    parent: link5
    origin: [0, 0, d6]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: q6, actuated: true, torque_limit: tau6_max, range: [-2.0943951, 2.0943951]}
    mass: m6
    com: [c6_x, c6_y, c6_z]
    inertia: [[I6_xx, I6_xy, I6_xz], [I6_xy, I6_yy, I6_yz], [I6_xz, I6_yz, I6_zz]]
  - name: link7
    parent: link6
    origin: [0, 0, d7]
    joint: {type: revolute, axis: [0, 0, 1], coordinate: q7, actuated: true, torque_limit: tau7_max, range: [-3.0543262, 3.0543262]}
    mass: m7
    com: [c7_x, c7_y, c7_z]
    inertia: [[I7_xx, I7_xy, I7_xz], [I7_xy, I7_yy, I7_yz], [I7_xz, I7_yz, I7_zz]]

variants:
  full: {}                                  # 7 DOF
  wrist_locked: {fixed: [q5, q6, q7]}       # 4 DOF: the wrist joints locked at 0

parameter_sets:
  urdf:                     # the URDF's masses, CoMs and principal inertias, plus small products
    g0: 9.81
    tau1_max: 320
    tau2_max: 320
    tau3_max: 176
    tau4_max: 176
    tau5_max: 110
    tau6_max: 40
    tau7_max: 40
    d1: 0.1575
    d2: 0.2025
    d3: 0.2045
    d4: 0.2155
    d5: 0.1845
    d6: 0.2155
    d7: 0.081
    m1: 4
    c1_x: 0
    c1_y: -0.03
    c1_z: 0.12
    I1_xx: 0.1
    I1_yy: 0.09
    I1_zz: 0.02
    I1_xy: 0.0001
    I1_xz: -0.0002
    I1_yz: 0.0012
    m2: 4
    c2_x: -0.0003
    c2_y: 0.042
    c2_z: 0.059
    I2_xx: 0.05
    I2_yy: 0.044
    I2_zz: 0.018
    I2_xy: -0.0001
    I2_xz: 0.0003
    I2_yz: -0.0011
    m3: 3
    c3_x: 0
    c3_y: 0.03
    c3_z: 0.13
    I3_xx: 0.08
    I3_yy: 0.075
    I3_zz: 0.01
    I3_xy: 0.0002
    I3_xz: 0.0001
    I3_yz: 0.0009
    m4: 2.7
    c4_x: 0
    c4_y: -0.034
    c4_z: 0.067
    I4_xx: 0.03
    I4_yy: 0.029
    I4_zz: 0.01
    I4_xy: -0.0001
    I4_xz: 0.0002
    I4_yz: -0.0008
    m5: 1.7
    c5_x: -0.0001
    c5_y: -0.021
    c5_z: 0.076
    I5_xx: 0.02
    I5_yy: 0.018
    I5_zz: 0.005
    I5_xy: 0.00005
    I5_xz: -0.0001
    I5_yz: 0.0005
    m6: 1.8
    c6_x: 0
    c6_y: 0.0004
    c6_z: 0.0006
    I6_xx: 0.005
    I6_yy: 0.0047
    I6_zz: 0.0036
    I6_xy: 0.00002
    I6_xz: 0.00001
    I6_yz: -0.00004
    m7: 0.3
    c7_x: 0
    c7_y: 0
    c7_z: 0.02
    I7_xx: 0.001
    I7_yy: 0.001
    I7_zz: 0.001
    I7_xy: 0.00001
    I7_xz: -0.00001
    I7_yz: 0.00001
  simple:                   # diagonal tensors, every CoM on its link's z axis
    inherit: urdf
    c2_x: 0
    c3_x: 0
    c4_x: 0
    c5_x: 0
    c1_y: 0
    c2_y: 0
    c3_y: 0
    c4_y: 0
    c5_y: 0
    c6_y: 0
    I1_xy: 0
    I1_xz: 0
    I1_yz: 0
    I2_xy: 0
    I2_xz: 0
    I2_yz: 0
    I3_xy: 0
    I3_xz: 0
    I3_yz: 0
    I4_xy: 0
    I4_xz: 0
    I4_yz: 0
    I5_xy: 0
    I5_xz: 0
    I5_yz: 0
    I6_xy: 0
    I6_xz: 0
    I6_yz: 0
    I7_xy: 0
    I7_xz: 0
    I7_yz: 0
