# The paper's weight throw (problems/five_bar_throw.yaml) with a crate in
# the way: a 0.2 m x 0.2 m box low on the left, where most throws swing the
# weight through. Of the obstacle-free plans of seeds 1-20 (`kinoatlas
# bench problems/five_bar_throw.yaml --seeds 1-20 --time-limit 120 --save
# DIR`: 19 solved, seed 9 not), 15 hit it (`kinoatlas check` of each against
# this problem: least distance 0); docs/RESULTS.md has the plans around it
# ("Every shipped problem").
model: ../models/five_bar.yaml

start:
  q: [1.4883902277104415, 0.4671745577216398, 2.3653051746204135, 0.3390449936962651, 1.6232703534308268]
  v: [0, 0, 0, 0, 0]
goal:
  q: [-2.2003289671234887, 0.9766878207847952, 2.3840215553861461, 1.0078742071966940, -2.1682546162441461]
  v: [-1.430612088309548, -8.236934400988266, 4.818671465738205, -0.984895566039733, 5.833770589599342]

goal_tolerance: 0.31622776601683794   # 0.1 sqrt(10), in the reference metric

singularity_avoidance:
  enabled: true
  margin: 0.054                       # |det(Phi_r)| = 0.81 |sin q3| >= 0.054, i.e. |sin q3| >= 1/15

planner:
  bidirectional: true
  action_time: 0.1                    # each random action held for up to 0.1 s
  actions_per_extension: 4            # 2 n_a, as the reference
  integrator: rk4
  step: 0.01                          # shorter where the state moves fast (integrator max_rotation)
  time_limit: 600
  seed: 1

obstacles:
  - {name: crate, shape: box, center: [-1.2, -1.0], size: [0.2, 0.2]}

collisions:
  clearance: 0.005                    # m, every link (capsules, the weight's ball) against the crate

atlas:
  chart_radius: 2.0
  sampling_radius: 4.0
