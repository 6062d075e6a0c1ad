# An 18-DOF quadruped with the shape of a mini-cheetah / Unitree-class robot: a floating trunk and
# four 3-DOF legs (format: models/twist_tilt.yaml). Not a model of one particular robot: the
# layout is the MIT Mini Cheetah's (hips at the trunk's corners, +-0.19 m, +-0.05 m), the masses
# and inertias are of the size of the Mini Cheetah's and Unitree A1's published models, scaled to
# the masses below, and every value is approximate.
#
# Frames: every body frame is parallel to the trunk's at q = 0, legs straight down (-z). Each leg
# has hip abduction about x, hip flexion about y and the knee about y; the knee motor sits at the
# hip (the thigh's CoM is high, near the hip); the knees point backward: a negative knee angle
# swings the foot forward (the knee's range). The parameters describe a left leg (y outward is
# +y); the right legs are its mirror image in the trunk's x-z plane: their y offsets and their xy
# and yz products of inertia are negated, so left and right legs have the same parameters.
# l_bx, l_by: the hips' pivots in the trunk frame; l_hip: the flexion axis's lateral offset from
# the abduction pivot; l_thigh, l_shank: link lengths (the foot is l_shank below the knee, no body).
# d_T_z and d_S_z are the thigh's and shank's CoM offsets from the link's midpoint.
# Units: SI (kg, m, kg m^2, rad, N m).
name: quadruped
gravity: g0                 # acts along -z of the inertial frame N
base_body: trunk

bodies:
  # The trunk's six DOF as in models/twist_tilt.yaml: translation x, y, z, then Z-Y-X Tait-Bryan
  # angles through massless intermediate frames; the pitch stays away from the singularity at +-90 deg.
  - {name: base_x,     parent: world,      joint: {type: prismatic, axis: [1, 0, 0], coordinate: x}}
  - {name: base_y,     parent: base_x,     joint: {type: prismatic, axis: [0, 1, 0], coordinate: y}}
  - {name: base_z,     parent: base_y,     joint: {type: prismatic, axis: [0, 0, 1], coordinate: z}}
  - {name: base_yaw,   parent: base_z,     joint: {type: revolute,  axis: [0, 0, 1], coordinate: psi}}
  - {name: base_pitch, parent: base_yaw,   joint: {type: revolute,  axis: [0, 1, 0], coordinate: theta, range: [-1.2, 1.2]}}
  - name: trunk
    parent: base_pitch
    joint: {type: revolute, axis: [1, 0, 0], coordinate: phi}
    mass: m_B
    com: [d_B_x, d_B_y, d_B_z]
    inertia: [[I_B_xx, I_B_xy, I_B_xz], [I_B_xy, I_B_yy, I_B_yz], [I_B_xz, I_B_yz, I_B_zz]]

  # The legs are written out: a template's instances can set only the parent, the index and a yaw
  # about the parent's z (mount_yaw_deg), not the pivot's position nor a mirror image.
  # FR: front right leg (mirror image: y offsets and the xy, yz products negated)
  - name: FR_hip
    parent: trunk
    origin: [l_bx, -l_by, 0]
    joint: {type: revolute, axis: [1, 0, 0], coordinate: FR_abd, actuated: true, torque_limit: tau_abd_max, range: [-0.8, 0.8]}
    mass: m_H
    com: [d_H_x, -d_H_y, d_H_z]
    inertia: [[I_H_xx, -I_H_xy, I_H_xz], [-I_H_xy, I_H_yy, -I_H_yz], [I_H_xz, -I_H_yz, I_H_zz]]
  - name: FR_thigh
    parent: FR_hip
    origin: [0, -l_hip, 0]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: FR_flex, actuated: true, torque_limit: tau_flex_max, range: [-1.0, 2.5]}
    mass: m_T
    com: [d_T_x, -d_T_y, -l_thigh/2 + d_T_z]
    inertia: [[I_T_xx, -I_T_xy, I_T_xz], [-I_T_xy, I_T_yy, -I_T_yz], [I_T_xz, -I_T_yz, I_T_zz]]
  - name: FR_shank
    parent: FR_thigh
    origin: [0, 0, -l_thigh]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: FR_knee, actuated: true, torque_limit: tau_knee_max, range: [-2.7, -0.9]}
    mass: m_S
    com: [d_S_x, -d_S_y, -l_shank/2 + d_S_z]
    inertia: [[I_S_xx, -I_S_xy, I_S_xz], [-I_S_xy, I_S_yy, -I_S_yz], [I_S_xz, -I_S_yz, I_S_zz]]
  # FL: front left leg
  - name: FL_hip
    parent: trunk
    origin: [l_bx, l_by, 0]
    joint: {type: revolute, axis: [1, 0, 0], coordinate: FL_abd, actuated: true, torque_limit: tau_abd_max, range: [-0.8, 0.8]}
    mass: m_H
    com: [d_H_x, d_H_y, d_H_z]
    inertia: [[I_H_xx, I_H_xy, I_H_xz], [I_H_xy, I_H_yy, I_H_yz], [I_H_xz, I_H_yz, I_H_zz]]
  - name: FL_thigh
    parent: FL_hip
    origin: [0, l_hip, 0]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: FL_flex, actuated: true, torque_limit: tau_flex_max, range: [-1.0, 2.5]}
    mass: m_T
    com: [d_T_x, d_T_y, -l_thigh/2 + d_T_z]
    inertia: [[I_T_xx, I_T_xy, I_T_xz], [I_T_xy, I_T_yy, I_T_yz], [I_T_xz, I_T_yz, I_T_zz]]
  - name: FL_shank
    parent: FL_thigh
    origin: [0, 0, -l_thigh]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: FL_knee, actuated: true, torque_limit: tau_knee_max, range: [-2.7, -0.9]}
    mass: m_S
    com: [d_S_x, d_S_y, -l_shank/2 + d_S_z]
    inertia: [[I_S_xx, I_S_xy, I_S_xz], [I_S_xy, I_S_yy, I_S_yz], [I_S_xz, I_S_yz, I_S_zz]]
  # RR: rear right leg (mirror image: y offsets and the xy, yz products negated)
  - name: RR_hip
    parent: trunk
    origin: [-l_bx, -l_by, 0]
    joint: {type: revolute, axis: [1, 0, 0], coordinate: RR_abd, actuated: true, torque_limit: tau_abd_max, range: [-0.8, 0.8]}
    mass: m_H
    com: [d_H_x, -d_H_y, d_H_z]
    inertia: [[I_H_xx, -I_H_xy, I_H_xz], [-I_H_xy, I_H_yy, -I_H_yz], [I_H_xz, -I_H_yz, I_H_zz]]
  - name: RR_thigh
    parent: RR_hip
    origin: [0, -l_hip, 0]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: RR_flex, actuated: true, torque_limit: tau_flex_max, range: [-1.0, 2.5]}
    mass: m_T
    com: [d_T_x, -d_T_y, -l_thigh/2 + d_T_z]
    inertia: [[I_T_xx, -I_T_xy, I_T_xz], [-I_T_xy, I_T_yy, -I_T_yz], [I_T_xz, -I_T_yz, I_T_zz]]
  - name: RR_shank
    parent: RR_thigh
    origin: [0, 0, -l_thigh]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: RR_knee, actuated: true, torque_limit: tau_knee_max, range: [-2.7, -0.9]}
    mass: m_S
    com: [d_S_x, -d_S_y, -l_shank/2 + d_S_z]
    inertia: [[I_S_xx, -I_S_xy, I_S_xz], [-I_S_xy, I_S_yy, -I_S_yz], [I_S_xz, -I_S_yz, I_S_zz]]
  # RL: rear left leg
  - name: RL_hip
    parent: trunk
    origin: [-l_bx, l_by, 0]
    joint: {type: revolute, axis: [1, 0, 0], coordinate: RL_abd, actuated: true, torque_limit: tau_abd_max, range: [-0.8, 0.8]}
    mass: m_H
    com: [d_H_x, d_H_y, d_H_z]
    inertia: [[I_H_xx, I_H_xy, I_H_xz], [I_H_xy, I_H_yy, I_H_yz], [I_H_xz, I_H_yz, I_H_zz]]
  - name: RL_thigh
    parent: RL_hip
    origin: [0, l_hip, 0]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: RL_flex, actuated: true, torque_limit: tau_flex_max, range: [-1.0, 2.5]}
    mass: m_T
    com: [d_T_x, d_T_y, -l_thigh/2 + d_T_z]
    inertia: [[I_T_xx, I_T_xy, I_T_xz], [I_T_xy, I_T_yy, I_T_yz], [I_T_xz, I_T_yz, I_T_zz]]
  - name: RL_shank
    parent: RL_thigh
    origin: [0, 0, -l_thigh]
    joint: {type: revolute, axis: [0, 1, 0], coordinate: RL_knee, actuated: true, torque_limit: tau_knee_max, range: [-2.7, -0.9]}
    mass: m_S
    com: [d_S_x, d_S_y, -l_shank/2 + d_S_z]
    inertia: [[I_S_xx, I_S_xy, I_S_xz], [I_S_xy, I_S_yy, I_S_yz], [I_S_xz, I_S_yz, I_S_zz]]

variants:
  full: {}                                                 # 18 DOF, floating trunk
  fixed_base: {fixed: [x, y, z, psi, theta, phi]}          # 12 DOF, trunk held in place (on a stand)

parameter_sets:
  nominal:                  # CoM offsets off the links' axes and small products of inertia
    g0: 9.81
    tau_abd_max: 18
    tau_flex_max: 18
    tau_knee_max: 28
    l_bx: 0.19
    l_by: 0.05
    l_hip: 0.062
    l_thigh: 0.21
    l_shank: 0.21
    m_B: 9
    d_B_x: 0.008
    d_B_y: 0.002
    d_B_z: -0.004
    I_B_xx: 0.04
    I_B_yy: 0.12
    I_B_zz: 0.14
    I_B_xy: 0.0002
    I_B_xz: 0.0015
    I_B_yz: -0.0001
    m_H: 0.6
    d_H_x: -0.003
    d_H_y: 0.036
    d_H_z: 0.0005
    I_H_xx: 0.00042
    I_H_yy: 0.00062
    I_H_zz: 0.00049
    I_H_xy: 0.00006
    I_H_xz: 0.000001
    I_H_yz: 0.000001
    m_T: 1.0
    d_T_x: -0.003
    d_T_y: 0.016
    d_T_z: 0.075
    I_T_xx: 0.0055
    I_T_yy: 0.0051
    I_T_zz: 0.0014
    I_T_xy: -0.000005
    I_T_xz: 0.00034
    I_T_yz: 0.00002
    m_S: 0.2
    d_S_x: 0.006
    d_S_y: 0.001
    d_S_z: -0.005
    I_S_xx: 0.00075
    I_S_yy: 0.00076
    I_S_zz: 0.00002
    I_S_xy: 0.000001
    I_S_xz: -0.00002
    I_S_yz: 0.000001
  simple:                   # diagonal tensors, every CoM on its link's axis
    inherit: nominal
    d_B_x: 0
    d_B_y: 0
    d_B_z: 0
    I_B_xy: 0
    I_B_xz: 0
    I_B_yz: 0
    d_H_x: 0
    d_H_z: 0
    I_H_xy: 0
    I_H_xz: 0
    I_H_yz: 0
    d_T_x: 0
    d_T_y: 0
    I_T_xy: 0
    I_T_xz: 0
    I_T_yz: 0
    d_S_x: 0
    d_S_y: 0
    I_S_xy: 0
    I_S_xz: 0
    I_S_yz: 0
