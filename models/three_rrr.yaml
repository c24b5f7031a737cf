# A planar 3-RRR parallel robot in a vertical plane (y up): three legs of two
# links each, from the corners of an equilateral base triangle to those of a
# triangular platform; the motors turn the three proximal links. Two
# independent loops (9 joints, 7 moving links), three degrees of freedom
# (platform x, y and orientation). Parameters: see docs/THREE_RRR.md.
# Joint angles are relative and counter-clockwise-positive (axis +z); each
# leg link's frame has its origin at its first joint and its x axis along
# the link; the platform frame has its origin at the platform's centre.
name: three_rrr
gravity: [0.0, -9.80665]

base:
  points: {Aa: [0.0, 0.4], Ab: [-0.34641016151377546, -0.2], Ac: [0.34641016151377546, -0.2]}

links:
  - name: a1             # proximal link of leg a: motor -> elbow (0.3 m)
    mass: 0.4
    com: [0.15, 0.0]
    inertia: 0.003      # m L^2 / 12
    points: {Aa: [0.0, 0.0], Ba: [0.3, 0.0]}
    shapes:
      - {shape: capsule, from: Aa, to: Ba, radius: 0.015}
  - name: a2             # distal link of leg a: elbow -> platform corner (0.3 m)
    mass: 0.3
    com: [0.15, 0.0]
    inertia: 0.00225
    points: {Ba: [0.0, 0.0], Ca: [0.3, 0.0]}
    shapes:
      - {shape: capsule, from: Ba, to: Ca, radius: 0.015}
  - name: b1             # proximal link of leg b: motor -> elbow (0.3 m)
    mass: 0.4
    com: [0.15, 0.0]
    inertia: 0.003      # m L^2 / 12
    points: {Ab: [0.0, 0.0], Bb: [0.3, 0.0]}
    shapes:
      - {shape: capsule, from: Ab, to: Bb, radius: 0.015}
  - name: b2             # distal link of leg b: elbow -> platform corner (0.3 m)
    mass: 0.3
    com: [0.15, 0.0]
    inertia: 0.00225
    points: {Bb: [0.0, 0.0], Cb: [0.3, 0.0]}
    shapes:
      - {shape: capsule, from: Bb, to: Cb, radius: 0.015}
  - name: c1             # proximal link of leg c: motor -> elbow (0.3 m)
    mass: 0.4
    com: [0.15, 0.0]
    inertia: 0.003      # m L^2 / 12
    points: {Ac: [0.0, 0.0], Bc: [0.3, 0.0]}
    shapes:
      - {shape: capsule, from: Ac, to: Bc, radius: 0.015}
  - name: c2             # distal link of leg c: elbow -> platform corner (0.3 m)
    mass: 0.3
    com: [0.15, 0.0]
    inertia: 0.00225
    points: {Bc: [0.0, 0.0], Cc: [0.3, 0.0]}
    shapes:
      - {shape: capsule, from: Bc, to: Cc, radius: 0.015}
  - name: platform       # equilateral triangle, corners 0.1 m from its centre
    mass: 0.6
    com: [0.0, 0.0]
    inertia: 0.003      # m R^2 / 2 (0.6 kg)
    points: {O: [0.0, 0.0], Ca: [0.0, 0.1], Cb: [-0.08660254037844387, -0.05], Cc: [0.08660254037844387, -0.05]}
    shapes:
      - {shape: sphere, center: O, radius: 0.05}

joints:
  - {name: aq1, type: revolute, parent: base, parent_point: Aa, child: a1, child_point: Aa,
     damping: 0.05, velocity_limit: 10, actuated: true, effort_limit: 8}
  - {name: aq2, type: revolute, parent: a1, parent_point: Ba, child: a2, child_point: Ba,
     damping: 0.01, velocity_limit: 20}
  - {name: aq3, type: revolute, parent: a2, parent_point: Ca, child: platform, child_point: Ca,
     damping: 0.01, velocity_limit: 20}
  - {name: bq1, type: revolute, parent: base, parent_point: Ab, child: b1, child_point: Ab,
     damping: 0.05, velocity_limit: 10, actuated: true, effort_limit: 8}
  - {name: bq2, type: revolute, parent: b1, parent_point: Bb, child: b2, child_point: Bb,
     damping: 0.01, velocity_limit: 20}
  - {name: bq3, type: revolute, parent: b2, parent_point: Cb, child: platform, child_point: Cb,
     damping: 0.01, velocity_limit: 20}
  - {name: cq1, type: revolute, parent: base, parent_point: Ac, child: c1, child_point: Ac,
     damping: 0.05, velocity_limit: 10, actuated: true, effort_limit: 8}
  - {name: cq2, type: revolute, parent: c1, parent_point: Bc, child: c2, child_point: Bc,
     damping: 0.01, velocity_limit: 20}
  - {name: cq3, type: revolute, parent: c2, parent_point: Cc, child: platform, child_point: Cc,
     damping: 0.01, velocity_limit: 20}

# base -> leg a -> platform -> leg b (or c) -> base.
loops:
  - [aq1, aq2, aq3, bq3, bq2, bq1]
  - [aq1, aq2, aq3, cq3, cq2, cq1]

loads:
  - {name: payload, link: platform, mass: 0.5, com: O, inertia: 0.0005}

end_effector: {link: platform, point: O}

# The branches of the inverse kinematics: the sign of each elbow.
working_mode: [aq2, bq2, cq2]
