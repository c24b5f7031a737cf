# The planar 3-RRR (models/three_rrr.yaml, docs/THREE_RRR.md): carry the
# 0.5 kg payload from rest at platform pose (x, y, phi) = (-0.15, 0, -0.3)
# to rest at (0.15, 0.05, 0.3) (m, m, rad), with |u| <= 8 N m against
# holding torques of up to 6.1 N m, never crossing a forward singularity.
# The states are the inverse kinematics of those poses in the working mode
# of every elbow negative.
model: ../models/three_rrr.yaml

start:
  q: [-0.953945844894839, -1.987122216020565, 2.641068060915403, 2.288041312882948, -2.449609567425316, -0.138431745457632, -2.698164961962162, -1.461643249515139, -2.423377095702285]
  v: [0, 0, 0, 0, 0, 0, 0, 0, 0]
goal:
  q: [-0.046319770724964, -2.164774216115624, 2.511093986840588, 1.079240771238943, -1.376393025839702, 0.597152254600759, 3.124364775415068, -2.288028251201883, -0.536336524213185]
  v: [0, 0, 0, 0, 0, 0, 0, 0, 0]

goal_tolerance: 0.4242640687119285   # 0.1 sqrt(18), as the throw's 0.1 sqrt(10)

singularity_avoidance:
  enabled: true
  margin: 0.0005                      # 1/15 of the largest |det(Phi_r)| (0.0070) over the mode's workspace

planner:
  seed: 1
  time_limit: 120
