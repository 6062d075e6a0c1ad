# A one-body pendulum: the smallest model the loader accepts, so the fuzzer reaches derive() fast.
name: pendulum
gravity: g0
bodies:
  - name: link
    parent: world
    joint: {type: revolute, axis: [0, 1, 0], coordinate: th, actuated: true}
    mass: m
    com: [0, 0, -l]
    inertia: [[I, 0, 0], [0, I, 0], [0, 0, I_z]]
variants:
  all: {}
parameter_sets:
  nominal: {g0: 9.81, m: 1, l: 0.5, I: 0.02, I_z: 0.01}
  light: {inherit: nominal, m: 0.1}
