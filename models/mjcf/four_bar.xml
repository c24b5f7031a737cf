<!-- A four-bar linkage written as MuJoCo users write one: in the x-z plane
     (gravity along -z), hinges about y, masses from geoms of a density,
     capsules by fromto, a body turned by a quaternion, and a class of
     defaults for the bars. The loop closes with one connect, at the pose
     the file describes. kinoatlas reads it through MuJoCo's compiler
     (docs/MJCF.md). -->
<mujoco model="four_bar_mjcf">
  <compiler angle="radian"/>
  <option gravity="0 0 -9.81" timestep="0.0001" integrator="RK4"/>
  <default>
    <default class="bar">
      <joint type="hinge" axis="0 1 0" damping="0.05"/>
      <geom type="capsule" size="0.02" density="1000"/>
    </default>
  </default>
  <worldbody>
    <body name="crank" childclass="bar">
      <joint name="q1" damping="0.2" range="-3.2 3.2" limited="true"/>
      <geom fromto="0 0 0 0 0 1"/>
      <body name="coupler" pos="0 0 1" quat="0.085817050617 0 0.996310912227 0">
        <joint name="q2"/>
        <geom fromto="0 0 0 1.099999995522 0 0"/>
        <geom name="load" type="sphere" size="0.1" pos="0.549999997761 0 0" density="2000"/>
        <site name="end_effector" pos="0.549999997761 0 0"/>
        <body name="follower" pos="1.099999995522 0 0">
          <joint name="q3"/>
          <geom fromto="0 0 0 -0.436363633730 0 0.899770403663"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="q4" body1="follower" body2="world" anchor="-0.436363633730 0 0.899770403663" solref="0.0002 1"
             solimp="0.9999 0.9999 0.0001 0.5 2"/>
  </equality>
  <actuator>
    <motor name="crank_motor" joint="q1" gear="2" ctrlrange="-5 5" ctrllimited="true"/>
  </actuator>
  <custom>
    <numeric name="kinoatlas:velocity_limit:q1" data="10"/>
    <numeric name="kinoatlas:velocity_limit:q2" data="10"/>
    <numeric name="kinoatlas:velocity_limit:q3" data="10"/>
    <numeric name="kinoatlas:velocity_limit:q4" data="10"/>
  </custom>
</mujoco>
