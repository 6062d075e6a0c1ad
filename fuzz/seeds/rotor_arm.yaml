# A twist-tilt arm with a propeller from a template, one instance, a variant that fixes the twist.
name: rotor_arm
gravity: g0
base_body: hub
bodies:
  - {name: hub, parent: world, joint: {type: fixed}}
templates:
  arm:
    - name: arc{i}
      parent: "{parent}"
      joint: {type: revolute, axis: [1, 0, 0], coordinate: "a{i}", actuated: true, torque_limit: tau}
      mass: m_A
      com: [l_A, d, 0]
      inertia: [[I_A, 0, 0], [0, I_A, 0], [0, 0, I_A]]
    - name: prop{i}
      parent: arc{i}
      origin: [l_A, 0, l_P]
      joint: {type: revolute, axis: [0, 0, 1], coordinate: "p{i}", actuated: true, fast: true}
      mass: m_P
      com: [0, 0, 0]
      inertia: [[I_P, 0, 0], [0, I_P, 0], [0, 0, 2*I_P]]
      propeller: {thrust: c_p, drag: c_t}
instances:
  - {template: arm, i: 1, parent: hub, mount_yaw_deg: 45, spin: -1}
variants:
  both: {}
  spin_only: {fixed: [a1]}
parameter_sets:
  cad: {g0: 9.81, tau: 2, m_A: 0.3, l_A: 0.3, d: 0.01, I_A: 0.001, l_P: 0.03, m_P: 0.05, I_P: 0.0001, c_p: 1e-4, c_t: 4e-6}
  ideal: {inherit: cad, d: 0}
