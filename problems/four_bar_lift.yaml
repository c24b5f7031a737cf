# The four-bar lift (shared reference: four_bar_lift.md): from hanging at
# rest to held up at rest with |u| <= 10 N m, so the crank has to swing.
model: ../models/four_bar.yaml

start:
  q: [1.266103673046205, 1.875488980166699, 1.875488980763652, 1.266103673203655]
  v: [0, 0, 0, 0]
goal:
  q: [-2.498091546180760, 2.498091544128014, 2.498091545489701, -2.498091543436972]
  v: [0, 0, 0, 0]

goal_tolerance: 0.28284271247461906   # 0.1 sqrt(8), rates weighted by 1/3

singularity_avoidance:
  enabled: true
  margin: 0.07333333333333333         # |det(Phi_r)| = 1.1 |sin q3| >= 1.1 / 15, as the five-bar's 1/15

planner:
  seed: 1
  time_limit: 60
