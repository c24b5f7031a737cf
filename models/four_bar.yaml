# The four-bar of the lift task (shared reference: four_bar_lift.md).
# In this task's frame y points down, so gravity is +y; angles are
# counter-clockwise in that frame (axes +z), e(th) = (cos th, sin th).
# Collision geometry: capsules of radius 0.02 m along the links, a ball of
# 0.2 m for the load.
name: four_bar
gravity: [0.0, 9.80665]

base:
  points: {J1: [0.0, 0.0], J4: [-0.5, 0.0]}

links:
  - name: link2          # crank, J1 -> J2 (L1 = 1.0 m)
    mass: 1.0
    com: [0.5, 0.0]
    inertia: 0.0833333333333333
    points: {J1: [0.0, 0.0], J2: [1.0, 0.0]}
    shapes:
      - {shape: capsule, from: J1, to: J2, radius: 0.02}
  - name: link3          # coupler, J2 -> J3 (L2 = 1.1 m)
    mass: 1.0
    com: [0.55, 0.0]
    inertia: 0.1008333333333333
    points: {J2: [0.0, 0.0], J3: [1.1, 0.0], load: [0.55, -0.3]}
    shapes:
      - {shape: capsule, from: J2, to: J3, radius: 0.02}
      - {shape: sphere, center: load, radius: 0.2}   # inertia 0.016 = 2/5 m r^2
  - name: link4          # follower, J3 -> J4 (L3 = 1.0 m)
    mass: 1.0
    com: [0.5, 0.0]
    inertia: 0.0833333333333333
    points: {J3: [0.0, 0.0], J4: [1.0, 0.0]}
    shapes:
      - {shape: capsule, from: J3, to: J4, radius: 0.02}

joints:
  - {name: q1, type: revolute, axis: +z, parent: base,  parent_point: J1, child: link2, child_point: J1,
     damping: 0.2,  velocity_limit: 9.42477796076938, actuated: true, effort_limit: 10}
  - {name: q2, type: revolute, axis: +z, parent: link2, parent_point: J2, child: link3, child_point: J2,
     damping: 0.05, velocity_limit: 9.42477796076938}
  - {name: q3, type: revolute, axis: +z, parent: link3, parent_point: J3, child: link4, child_point: J3,
     damping: 0.05, velocity_limit: 9.42477796076938}
  - {name: q4, type: revolute, axis: +z, parent: link4, parent_point: J4, child: base,  child_point: J4,
     damping: 0.05, velocity_limit: 9.42477796076938}

loops:
  - [q1, q2, q3, q4]

loads:
  - {name: load, link: link3, mass: 1.0, com: load, inertia: 0.016}

end_effector: {link: link3, point: load}
