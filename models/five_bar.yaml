# The five-bar of the paper's weight-throw task (shared reference:
# five_bar_throw.md). Vertical plane, y up. Collision geometry: a capsule
# of radius 0.02 m along every link, a ball of 0.2 m for the weight. Joint angles are relative and
# clockwise-positive, hence every axis is -z. Each link frame has its origin
# at the link's first joint and its x axis along the link, so that the
# absolute direction of link k is (cos phi_k, -sin phi_k) with phi2 = q1,
# phi3 = phi2 + q2, ... exactly as in the reference.
name: five_bar
gravity: [0.0, -9.80665]

base:
  points: {J5: [0.0, 0.0], J1: [0.6472, 0.0]}

links:
  - name: link2          # proximal link A, J1 -> elbow A (L2 = 1.14 m)
    mass: 0.5
    com: [0.57, 0.0]
    inertia: 0.05415     # m L^2 / 12
    points: {J1: [0.0, 0.0], A: [1.14, 0.0]}
    shapes:
      - {shape: capsule, from: J1, to: A, radius: 0.02}
  - name: link3          # distal link A, elbow A -> Q (L3 = 0.9 m)
    mass: 0.5
    com: [0.45, 0.0]
    inertia: 0.03375
    points: {A: [0.0, 0.0], Q: [0.9, 0.0]}
    shapes:
      - {shape: capsule, from: A, to: Q, radius: 0.02}
      - {shape: sphere, center: Q, radius: 0.2}   # the weight (reference: r = 0.2 m)
  - name: link4          # distal link B, Q -> elbow B (L4 = 0.9 m)
    mass: 0.5
    com: [0.45, 0.0]
    inertia: 0.03375
    points: {Q: [0.0, 0.0], B: [0.9, 0.0]}
    shapes:
      - {shape: capsule, from: Q, to: B, radius: 0.02}
  - name: link5          # proximal link B, elbow B -> J5 (L5 = 1.14 m)
    mass: 0.5
    com: [0.57, 0.0]
    inertia: 0.05415
    points: {B: [0.0, 0.0], J5: [1.14, 0.0]}
    shapes:
      - {shape: capsule, from: B, to: J5, radius: 0.02}

joints:
  - {name: q1, type: revolute, axis: -z, parent: base,  parent_point: J1, child: link2, child_point: J1,
     damping: 0.2,  velocity_limit: 25, actuated: true, effort_limit: 15}
  - {name: q2, type: revolute, axis: -z, parent: link2, parent_point: A,  child: link3, child_point: A,
     damping: 0.05, velocity_limit: 25}
  - {name: q3, type: revolute, axis: -z, parent: link3, parent_point: Q,  child: link4, child_point: Q,
     damping: 0.05, velocity_limit: 25}
  - {name: q4, type: revolute, axis: -z, parent: link4, parent_point: B,  child: link5, child_point: B,
     damping: 0.05, velocity_limit: 25}
  - {name: q5, type: revolute, axis: -z, parent: link5, parent_point: J5, child: base,  child_point: J5,
     damping: 0.2,  velocity_limit: 25, actuated: true, effort_limit: 15}

# base -> link2 -> link3 -> link4 -> link5 -> base: Phi = (x, y, q1+...+q5).
loops:
  - [q1, q2, q3, q4, q5]

loads:
  - {name: weight, link: link3, mass: 1.0, com: Q, inertia: 0.016}   # 2/5 m r^2, r = 0.2 m

end_effector: {link: link3, point: Q}

# The four working modes are the signs of the elbow angles (paper, Sec. V).
working_mode: [q2, q4]
