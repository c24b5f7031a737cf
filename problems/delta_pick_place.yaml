# The reference pick-and-place (docs/REFERENCE_TASKS.md, "The Delta pick-and-place"): pick
# the loudspeaker from belt 1 on the move, lift it over the box's wall and
# place it in the box on belt 2, at rest. Start: platform centre
# (-0.30, 0, -1.10) moving with the belt at (0, -0.5, 0) m/s; goal
# (0.25, 0, -1.12) at rest. Given in task space: the loader solves the
# loops and the platform's position from q = 0 (arms horizontal, forearms
# hanging), which lands on the elbow-out branch; `kinoatlas problem
# problems/delta_pick_place.yaml --print-states` prints the joint states
# (tests/test_delta.cpp checks them against the reference's angles and rates).
model: ../models/delta.yaml

start:
  end_effector: {position: [-0.30, 0.0, -1.10], velocity: [0.0, -0.5, 0.0]}
goal:
  end_effector: {position: [0.25, 0.0, -1.12]}

goal_tolerance: 0.5477225575051661   # 0.1 sqrt(30), as the throw's 0.1 sqrt(10)

singularity_avoidance:
  enabled: true
  # det(Phi_r) = c s with s = det[n0; n1; n2] of the forearm directions and
  # |c| <= 0.91 over the reachable workspace within the motor limits
  # (docs/DELTA.md): |det(Phi_r)| >= 0.1 keeps |s| >= 0.11 > 0.1.
  margin: 0.1

planner:
  seed: 1
  time_limit: 600

# World boxes (the reference's): two belts 0.025 thick, their tops at
# z = -1.40, and the open box on belt 2 (floor and four walls 0.005 thick,
# the walls' tops at z = -1.20).
obstacles:
  - {name: belt1, shape: box, center: [-0.425, 0.0, -1.4125], size: [0.65, 4.0, 0.025]}
  - {name: belt2, shape: box, center: [0.425, 0.0, -1.4125], size: [0.65, 4.0, 0.025]}
  - {name: box_floor, shape: box, center: [0.25, 0.0, -1.3975], size: [0.4, 0.4, 0.005]}
  - {name: box_wall_in, shape: box, center: [0.0525, 0.0, -1.2975], size: [0.005, 0.4, 0.195]}
  - {name: box_wall_out, shape: box, center: [0.4475, 0.0, -1.2975], size: [0.005, 0.4, 0.195]}
  - {name: box_wall_front, shape: box, center: [0.25, -0.1975, -1.2975], size: [0.39, 0.005, 0.195]}
  - {name: box_wall_back, shape: box, center: [0.25, 0.1975, -1.2975], size: [0.39, 0.005, 0.195]}

collisions:
  clearance: 0.005                    # m, the platform's plate and loudspeaker against every obstacle
