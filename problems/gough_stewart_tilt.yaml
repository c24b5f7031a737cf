# The reference tilt of the Gough-Stewart platform (docs/REFERENCE_TASKS.md,
# "The Gough-Stewart tilt"): from home at rest to p = (0.10, 0.05, 0.78),
# roll 12, pitch -8, yaw 20 degrees, moving at dp/dt = (0.3, 0, 0.2) m/s,
# w = (1, 0, 0) rad/s. The platform's pose and twist are solved for the
# joint states (docs/PROBLEM_FORMAT.md, "States in task space"); the leg
# lengths and rates they give are the reference's. The margin is the
# reference's |s| >= 0.2: with the model's singularity factor, det(Phi_r)
# is s.
model: ../models/gough_stewart.yaml

start:
  end_effector: {position: [0.0, 0.0, 0.70], orientation: [0, 0, 0]}
goal:
  end_effector:
    position: [0.10, 0.05, 0.78]
    orientation: [12, -8, 20]          # roll, pitch, yaw (degrees), R = Rz Ry Rx
    velocity: [0.3, 0.0, 0.2]
    angular_velocity: [1.0, 0.0, 0.0]  # world frame, rad/s

singularity_avoidance:
  enabled: true
  margin: 0.2

planner:
  seed: 1
  time_limit: 120
  # Open loop the platform under force control is unstable (errors grow
  # about e^(4.6 t)): RK4 steps of at most 5 ms, whose error is 32 times
  # smaller than at 10 ms, keep an open-loop replay of a 4 s plan within
  # a millimetre (docs/GOUGH_STEWART.md, "Executed on MuJoCo").
  step: 0.005
