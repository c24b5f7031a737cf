# A simple pendulum: a 1 kg point mass on a massless 1 m rod, an open chain.
# q = 0 hangs straight down (the rod lies along -y in its own frame);
# positive q turns counter-clockwise. The torque limit is below m g l, so
# lifting it to the top needs a swing.
name: pendulum
gravity: [0.0, -9.80665]

links:
  - name: rod
    mass: 0.0
    com: [0.0, -0.5]
    inertia: 0.0
    points: {pivot: [0.0, 0.0], tip: [0.0, -1.0]}

joints:
  - {name: theta, type: revolute, axis: +z, parent: base, parent_point: [0.0, 0.0],
     child: rod, child_point: pivot, damping: 0.0, velocity_limit: 10,
     actuated: true, effort_limit: 3}

loads:
  - {name: bob, link: rod, mass: 1.0, com: tip, inertia: 0.0}

end_effector: {link: rod, point: tip}
