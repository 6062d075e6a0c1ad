# The reference of experiments/payload.hpp (tests/test_payload.cpp): a free base with two revolute
# arms, and a payload on a fixed joint of the base, derived with and without it. The base's six
# coordinates are those of the copters (models/twist_tilt.yaml): x, y, z, then Z-Y-X Euler angles
# through massless frames.
#
# The format requires a body's inertia to be positive definite, so the payload has a small isotropic
# one, I_p about its centre. It turns with the base, so its kinetic energy is that of I_p on the
# base: the variants without the payload (parameter set without_payload) carry I_p in the base's
# own inertia (I_p_on_base), and the two derivations differ by the point mass m_p at r_B alone.
name: payload
gravity: g0

bodies:
  - {name: base_x,     parent: world,      joint: {type: prismatic, axis: [1, 0, 0], coordinate: x}}
  - {name: base_y,     parent: base_x,     joint: {type: prismatic, axis: [0, 1, 0], coordinate: y}}
  - {name: base_z,     parent: base_y,     joint: {type: prismatic, axis: [0, 0, 1], coordinate: z}}
  - {name: base_yaw,   parent: base_z,     joint: {type: revolute,  axis: [0, 0, 1], coordinate: psi}}
  - {name: base_pitch, parent: base_yaw,   joint: {type: revolute,  axis: [0, 1, 0], coordinate: theta, range: [-1.2, 1.2]}}
  - name: base
    parent: base_pitch
    joint: {type: revolute, axis: [1, 0, 0], coordinate: phi}
    mass: m_B
    com: [c_B_x, c_B_y, c_B_z]
    inertia: [[I_B_xx + I_p_on_base, I_B_xy, I_B_xz], [I_B_xy, I_B_yy + I_p_on_base, I_B_yz],
              [I_B_xz, I_B_yz, I_B_zz + I_p_on_base]]
  - name: arm1
    parent: base
    origin: [0.2, 0, 0.01]
    joint: {type: revolute, axis: [1, 0, 0], coordinate: alpha}
    mass: m_A
    com: [0.08, 0.01, -0.005]
    inertia: [[0.0002, 0.00001, 0], [0.00001, 0.0009, 0.00002], [0, 0.00002, 0.001]]
  - name: arm2
    parent: base
    origin: [-0.15, 0.1, -0.02]
    mount_yaw_deg: 120
    joint: {type: revolute, axis: [0, 0.6, 0.8], coordinate: beta}
    mass: m_C
    com: [0, 0.06, 0.01]
    inertia: [[0.0007, 0, 0.00003], [0, 0.0001, 0], [0.00003, 0, 0.0007]]
  - name: payload
    parent: base
    origin: [r_x, r_y, r_z]
    joint: {type: fixed}
    mass: m_p
    com: [0, 0, 0]
    inertia: [[I_p, 0, 0], [0, I_p, 0], [0, 0, I_p]]

variants:
  free_with_payload: {}
  free: {remove: [payload]}
  spherical_with_payload: {fixed: [x, y, z]}
  spherical: {fixed: [x, y, z], remove: [payload]}

parameter_sets:
  with_payload:
    g0: 9.80665
    m_B: 1.2
    c_B_x: 0.01
    c_B_y: -0.02
    c_B_z: 0.005
    I_B_xx: 0.012
    I_B_yy: 0.014
    I_B_zz: 0.022
    I_B_xy: 0.0005
    I_B_xz: -0.0003
    I_B_yz: 0.0002
    m_A: 0.3
    m_C: 0.25
    m_p: 0.35          # 20 % of the system's 1.75 kg
    r_x: 0.05
    r_y: -0.03
    r_z: 0.02
    I_p: 0.00001
    I_p_on_base: 0
  without_payload:
    inherit: with_payload
    I_p_on_base: 0.00001   # I_p
