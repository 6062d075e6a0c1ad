# An octocopter of twist-tilt arms: the arm of McCown's copter (models/twist_tilt.yaml, same
# parameters) mounted eight times, 45 degrees apart (30 DOF in free flight). The 45-degree mounts
# carry sqrt(2) into the equations.
#
# Frames: every body has a frame whose origin is its joint's pivot; `origin` is that pivot in the
# parent's frame, `mount_yaw_deg` a constant rotation about the parent's z axis applied before the
# joint, `axis` the joint axis in the body frame. `com` is the centre of mass and `inertia` the
# inertia tensor about it, both in the body frame. Every string is an expression in the parameters
# below (GiNaC syntax); a parameter whose value in the chosen set is exactly 0 is a structural zero.
# Units: SI (kg, m, kg m^2, rad, N).
name: octo_twist_tilt
gravity: g0                 # acts along -z of the inertial frame N
base_body: base             # the body whose motion carries the arms (used by drop-propeller-translation)
defaults: {variant: quarter, params: ideal}   # what ttgen uses when --variant / --params are not given

bodies:
  # The base's six DOF (eq. 2.1-2.5): translation x, y, z, then Z-Y-X Tait-Bryan angles through
  # massless intermediate frames (B' and B''). `range` is where checks and tests sample a
  # coordinate: the pitch stays away from the Z-Y-X singularity at +-90 deg.
  - {name: base_x,     parent: world,      joint: {type: prismatic, axis: [1, 0, 0], coordinate: x}}
  - {name: base_y,     parent: base_x,     joint: {type: prismatic, axis: [0, 1, 0], coordinate: y}}
  - {name: base_z,     parent: base_y,     joint: {type: prismatic, axis: [0, 0, 1], coordinate: z}}
  - {name: base_yaw,   parent: base_z,     joint: {type: revolute,  axis: [0, 0, 1], coordinate: psi}}
  - {name: base_pitch, parent: base_yaw,   joint: {type: revolute,  axis: [0, 1, 0], coordinate: theta, range: [-1.2, 1.2]}}
  - name: base
    parent: base_pitch
    joint: {type: revolute, axis: [1, 0, 0], coordinate: phi}
    mass: m_B
    com: [0, 0, 0]
    inertia: [[I_B_xx, I_B_xy, I_B_xz], [I_B_xy, I_B_yy, I_B_yz], [I_B_xz, I_B_yz, I_B_zz]]

# One arm (eq. 2.6-2.9); `instances` below mounts it 8 times. "{i}" in a name becomes the
# instance index, so the coordinates are alpha1..alpha8, beta1..beta8, gamma1..gamma8.
templates:
  arm:
    - name: arc{i}
      parent: "{parent}"
      joint: {type: revolute, axis: [1, 0, 0], coordinate: "alpha{i}", actuated: true, torque_limit: tau_alpha_max}
      mass: m_A
      com: [l_A + d_A_x, d_A_y, d_A_z]
      inertia: [[I_A_xx, I_A_xy, I_A_xz], [I_A_xy, I_A_yy, I_A_yz], [I_A_xz, I_A_yz, I_A_zz]]
    - name: shaft{i}
      parent: arc{i}
      origin: [l_S, 0, 0]
      joint: {type: revolute, axis: [0, 1, 0], coordinate: "beta{i}", actuated: true, torque_limit: tau_beta_max}
      mass: m_S
      com: [d_S_x, d_S_y, d_S_z]
      inertia: [[I_S_xx, I_S_xy, I_S_xz], [I_S_xy, I_S_yy, I_S_yz], [I_S_xz, I_S_yz, I_S_zz]]
    # The propeller's frame origin is the hub, on the spin axis at l_P from the tilt axis; thrust
    # c_p*gamma_dot^2 acts there along +z, drag -c_t*gamma_dot*|gamma_dot| about z (opposing the spin).
    - name: propeller{i}
      parent: shaft{i}
      origin: [0, 0, l_P]
      joint: {type: revolute, axis: [0, 0, 1], coordinate: "gamma{i}", actuated: true, fast: true, torque_limit: tau_gamma_max}
      mass: m_P
      com: [d_P_x, d_P_y, d_P_z]
      inertia: [[I_P_xx, I_P_xy, I_P_xz], [I_P_xy, I_P_yy, I_P_yz], [I_P_xz, I_P_yz, I_P_zz]]
      propeller: {thrust: c_p, drag: c_t}

# Arm i is mounted at (i-1)*45 deg about b3; neighbouring propellers spin in opposite directions.
instances:
  - {template: arm, i: 1, parent: base, mount_yaw_deg: 0, spin: +1}
  - {template: arm, i: 2, parent: base, mount_yaw_deg: 45, spin: -1}
  - {template: arm, i: 3, parent: base, mount_yaw_deg: 90, spin: +1}
  - {template: arm, i: 4, parent: base, mount_yaw_deg: 135, spin: -1}
  - {template: arm, i: 5, parent: base, mount_yaw_deg: 180, spin: +1}
  - {template: arm, i: 6, parent: base, mount_yaw_deg: 225, spin: -1}
  - {template: arm, i: 7, parent: base, mount_yaw_deg: 270, spin: +1}
  - {template: arm, i: 8, parent: base, mount_yaw_deg: 315, spin: -1}

variants:
  full:      {}                                            # 30 DOF free flight
  spherical: {fixed: [x, y, z]}                            # 27 DOF on a spherical joint
  quarter:   {fixed: [x, y, z, psi, theta, phi], remove: [arc2, arc3, arc4, arc5, arc6, arc7, arc8]}   # one arm, base fixed

# Appendix A. The inertias are printed there x 1e-7 kg m^2 and kept as printed (docs/ERRATA.md);
# Appendix A's "l = 414.77 m" is millimetres.
parameter_sets:
  cad:                      # full tensors and CoM offsets of the CAD assembly (the Simscape plant)
    g0: 9.80665
    c_p: 9.14e-5
    c_t: 4.04e-6
    tau_alpha_max: 2.352
    tau_beta_max: 2.352
    tau_gamma_max: 0.5968
    l_A: 0.28462
    l_S: 0.41477
    l_P: 0.02859
    m_B: 0.31843
    I_B_xx: 0.143700546
    I_B_yy: 0.143700546
    I_B_zz: 0.272965226
    I_B_xy: 0
    I_B_xz: 0
    I_B_yz: 0
    m_A: 0.33921
    d_A_x: 0
    d_A_y: 0.04866
    d_A_z: -0.00001
    I_A_xx: 1.36798695
    I_A_yy: 0.387065952
    I_A_zz: 1.75114087
    I_A_xy: 0.281976495
    I_A_xz: 0.0000314
    I_A_yz: 0.000007324
    m_S: 0.22047
    d_S_x: 0
    d_S_y: 0.01161
    d_S_z: 0.00127
    I_S_xx: 0.198608291
    I_S_yy: 0.003933947
    I_S_zz: 0.199349304
    I_S_xy: -0.000041687
    I_S_xz: 0.000000219
    I_S_yz: -0.000324996
    m_P: 0.049
    d_P_x: 0.00001
    d_P_y: 0
    d_P_z: 0
    I_P_xx: 0.000516211
    I_P_yy: 0.000005781
    I_P_zz: 0.000519918
    I_P_xy: 0
    I_P_xz: -0.000000657
    I_P_yz: 0
  ideal:                    # the thesis's modelling assumptions (2.1.2, 2.2): diagonals, CoM on the axes
    inherit: cad
    I_B_xy: 0
    I_B_xz: 0
    I_B_yz: 0
    d_A_y: 0
    d_A_z: 0
    I_A_xy: 0
    I_A_xz: 0
    I_A_yz: 0
    d_S_y: 0
    d_S_z: 0
    I_S_xy: 0
    I_S_xz: 0
    I_S_yz: 0
    d_P_x: 0
    I_P_xz: 0
