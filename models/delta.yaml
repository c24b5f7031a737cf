# The Delta robot of the shared reference task (delta_pick_place.md): three
# R-U-U legs at -90, 30 and 150 degrees about z, a platform that translates
# only. World frame z up, base plane z = 0; every link frame has the base's
# orientation at q = 0 (docs/MODEL_FORMAT.md, "Spatial models").
#
# Leg k: u_k = (cos alpha_k, sin alpha_k, 0) points outwards, a_k = z x u_k
# is the motor axis (so that theta_k > 0 turns the upper arm downwards).
# At q = 0 the upper arm lies along u_k and the forearm hangs along -z.
# The elbow's universal joint turns about a_k, then about u_k (perpendicular
# to a_k and to the forearm); the platform's turns about u_k, then a_k.
name: delta
space: spatial
gravity: [0.0, 0.0, -9.80665]

base:
  points:
    B0: [0.0, -0.3, 0.0]
    B1: [0.2598076211353316, 0.15, 0.0]
    B2: [-0.2598076211353316, 0.15, 0.0]

# Collision geometry (the reference's): the platform plate and the carried
# loudspeaker, checked against the belts and the box (problems/delta_pick_place.yaml).
#
# Upper arms: thin rods of 0.5 m and 0.1 kg along u_k (inertia m L^2 / 12
# about every axis across the rod, none along it); forearms: thin rods of
# 1.0 m and 0.1 kg along -z; the platform carries the loudspeaker (1.0 kg).
links:
  - name: upper0
    mass: 0.1
    com: [0.0, -0.25, 0.0]
    inertia: [0.0020833333333333, 0.0, 0.0020833333333333]
    points: {motor: [0.0, 0.0, 0.0], elbow: [0.0, -0.5, 0.0]}
  - name: upper1
    mass: 0.1
    com: [0.2165063509461097, 0.125, 0.0]
    inertia: [[0.0005208333333333, -0.0009021097956088, 0.0],
              [-0.0009021097956088, 0.0015625, 0.0],
              [0.0, 0.0, 0.0020833333333333]]
    points: {motor: [0.0, 0.0, 0.0], elbow: [0.4330127018922193, 0.25, 0.0]}
  - name: upper2
    mass: 0.1
    com: [-0.2165063509461097, 0.125, 0.0]
    inertia: [[0.0005208333333333, 0.0009021097956088, 0.0],
              [0.0009021097956088, 0.0015625, 0.0],
              [0.0, 0.0, 0.0020833333333333]]
    points: {motor: [0.0, 0.0, 0.0], elbow: [-0.4330127018922193, 0.25, 0.0]}
  - {name: forearm0, mass: 0.1, com: [0.0, 0.0, -0.5], inertia: [0.0083333333333333, 0.0083333333333333, 0.0],
     points: {elbow: [0.0, 0.0, 0.0], wrist: [0.0, 0.0, -1.0]}}
  - {name: forearm1, mass: 0.1, com: [0.0, 0.0, -0.5], inertia: [0.0083333333333333, 0.0083333333333333, 0.0],
     points: {elbow: [0.0, 0.0, 0.0], wrist: [0.0, 0.0, -1.0]}}
  - {name: forearm2, mass: 0.1, com: [0.0, 0.0, -0.5], inertia: [0.0083333333333333, 0.0083333333333333, 0.0],
     points: {elbow: [0.0, 0.0, 0.0], wrist: [0.0, 0.0, -1.0]}}
  - name: platform
    mass: 1.0
    com: [0.0, 0.0, 0.0]
    inertia: [0.0, 0.0, 0.0]      # it never turns
    points:
      P0: [0.0, -0.1, 0.0]
      P1: [0.0866025403784439, 0.05, 0.0]
      P2: [-0.0866025403784439, 0.05, 0.0]
    shapes:                       # in platform coordinates (axes the world's, origin p)
      - {shape: cylinder, center: [0.0, 0.0, 0.015], radius: 0.12, length: 0.03}   # the plate
      - {shape: box, center: [0.0, 0.035, -0.125], size: [0.17, 0.17, 0.25]}      # the loudspeaker

# Motors: 11 N m, 25 rad/s, [-25, 70] degrees, 0.8 N m s/rad. Passive
# joints: no damping, 25 rad/s.
joints:
  - {name: theta0, type: revolute, axis: [1.0, 0.0, 0.0], parent: base, parent_point: B0,
     child: upper0, child_point: motor, damping: 0.8, velocity_limit: 25,
     position_limits: [-0.4363323129985824, 1.2217304763960306], actuated: true, effort_limit: 11}
  - {name: elbow0, type: universal, axes: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0]],
     parent: upper0, parent_point: elbow, child: forearm0, child_point: elbow, velocity_limit: 25}
  - {name: wrist0, type: universal, axes: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0]],
     parent: forearm0, parent_point: wrist, child: platform, child_point: P0, velocity_limit: 25}
  - {name: theta1, type: revolute, axis: [-0.5, 0.8660254037844386, 0.0], parent: base, parent_point: B1,
     child: upper1, child_point: motor, damping: 0.8, velocity_limit: 25,
     position_limits: [-0.4363323129985824, 1.2217304763960306], actuated: true, effort_limit: 11}
  - {name: elbow1, type: universal, axes: [[-0.5, 0.8660254037844386, 0.0], [0.8660254037844386, 0.5, 0.0]],
     parent: upper1, parent_point: elbow, child: forearm1, child_point: elbow, velocity_limit: 25}
  - {name: wrist1, type: universal, axes: [[0.8660254037844386, 0.5, 0.0], [-0.5, 0.8660254037844386, 0.0]],
     parent: forearm1, parent_point: wrist, child: platform, child_point: P1, velocity_limit: 25}
  - {name: theta2, type: revolute, axis: [-0.5, -0.8660254037844386, 0.0], parent: base, parent_point: B2,
     child: upper2, child_point: motor, damping: 0.8, velocity_limit: 25,
     position_limits: [-0.4363323129985824, 1.2217304763960306], actuated: true, effort_limit: 11}
  - {name: elbow2, type: universal, axes: [[-0.5, -0.8660254037844386, 0.0], [-0.8660254037844386, 0.5, 0.0]],
     parent: upper2, parent_point: elbow, child: forearm2, child_point: elbow, velocity_limit: 25}
  - {name: wrist2, type: universal, axes: [[-0.8660254037844386, 0.5, 0.0], [-0.5, -0.8660254037844386, 0.0]],
     parent: forearm2, parent_point: wrist, child: platform, child_point: P2, velocity_limit: 25}

# The platform hangs from leg 0 in the spanning tree; legs 1 and 2 close on it.
loops:
  - [theta0, elbow0, wrist0, wrist1, elbow1, theta1]
  - [theta0, elbow0, wrist0, wrist2, elbow2, theta2]

end_effector: {link: platform, point: [0.0, 0.0, 0.0]}
