# The four-bar of models/mjcf/four_bar.xml (MuJoCo's idiom, read through
# MuJoCo's compiler: docs/MJCF.md) from the file's pose at rest to a pose
# the crank swings through (with its speed there) when driven at 5 N m
# for 0.4 s, the way back up not allowed to cross a forward singularity.
model: ../models/mjcf/four_bar.xml

start:
  q: [0, 0, 0, 0]
  v: [0, 0, 0, 0]
goal:
  q: [-0.24786412136232472, 0.09323262224920785, -0.12827354137798166, 0.28290504049109849]
  v: [-1.3719209859692867, 0.45968061448640241, -0.72265484376210687, 1.6348952152449912]

goal_tolerance: 0.1

planner:
  seed: 1
  time_limit: 60
