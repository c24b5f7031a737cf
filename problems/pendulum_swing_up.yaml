# Torque-limited swing-up of the simple pendulum: |u| <= 3 N m against
# m g l = 9.8 N m, from hanging at rest to upright at rest.
model: ../models/pendulum.yaml

start: {q: [0.0], v: [0.0]}
goal:  {q: [3.141592653589793], v: [0.0]}

goal_tolerance: 0.1

planner:
  seed: 1
  time_limit: 60
