# The 6-UPS Gough-Stewart platform of the reference task (gough_stewart.md,
# docs/REFERENCE_TASKS.md): six legs, each a universal joint at the base
# joint B_i, a cylinder, an actuated prismatic joint along the leg, a
# piston and a spherical joint at the platform joint P_i. World frame z up,
# base plane z = 0. Every link frame has the world's orientation at q = 0
# (docs/MODEL_FORMAT.md): there each leg points along its home direction
# u_i and has length 0 (the piston's frame, at the spherical joint's centre,
# sits on the cylinder's, at the universal joint's centre), so that the
# prismatic coordinate l_i is the leg's length, joint centre to joint
# centre. The platform hangs from leg 0 in the tree; loops 1 to 5 close
# legs 1 to 5 (5 x 6 = 30 closure rows, 36 coordinates, 6 freedoms).
#
# Leg i: u_i = (P_i - B_i) / l at home (p = (0, 0, 0.7), R = I, l = 0.755110839 m);
# universal joint about a_i = z x u_i (normalised), then b_i = a_i x u_i;
# spherical joint about a_i, b_i, then u_i (its gimbal lock, a quarter
# turn about b_i between piston and platform, lies far outside the stroke).
# Shapes (cylinders 0.4 m long along the legs, the plates) are for the page:
# the task checks no collisions.
name: gough_stewart
space: spatial
gravity: [0.0, 0.0, -9.80665]

base:
  shapes:                         # the base plate, for the page
    - {shape: cylinder, center: [0.0, 0.0, -0.01], axis: [0.0, 0.0, 1.0], radius: 0.55, length: 0.02}
  points:
    B0: [0.4829629131445342, -0.1294095225512604, 0.0]
    B1: [0.4829629131445342, 0.1294095225512604, 0.0]
    B2: [-0.1294095225512605, 0.4829629131445342, 0.0]
    B3: [-0.3535533905932737, 0.3535533905932738, 0.0]
    B4: [-0.3535533905932738, -0.3535533905932737, 0.0]
    B5: [-0.1294095225512603, -0.4829629131445342, 0.0]

links:
  - {name: cylinder0, mass: 1.5, com: [-0.07173274832632572, -0.02191003162841254, 0.1854032452024343],
     inertia: [[0.01755584608833721, -0.0007465417226958076, 0.006317255055320382], [-0.0007465417226958076, 0.01977197649416993, 0.001929540709037939], [0.006317255055320382, 0.001929540709037939, 0.003672177417492858]],
     shapes: [{shape: cylinder, center: [-0.07173274832632572, -0.02191003162841254, 0.1854032452024343], axis: [-0.3586637416316286, -0.1095501581420627, 0.9270162260121716], radius: 0.04, length: 0.4}]}
  - {name: piston0, mass: 0.5, com: [0.07173274832632572, 0.02191003162841254, -0.1854032452024343],
     inertia: [[0.005847660706793696, -0.0002501569632191215, 0.002116834588712619], [-0.0002501569632191215, 0.006590258790151679, 0.0006465653954846427], [0.002116834588712619, 0.0006465653954846427, 0.001195413836387958]],
     shapes: [{shape: cylinder, center: [0.07173274832632572, 0.02191003162841254, -0.1854032452024343], axis: [-0.3586637416316286, -0.1095501581420627, 0.9270162260121716], radius: 0.025, length: 0.4}]}
  - {name: cylinder1, mass: 1.5, com: [-0.07173274832632572, 0.02191003162841254, 0.1854032452024343],
     inertia: [[0.01755584608833721, 0.0007465417226958076, 0.006317255055320382], [0.0007465417226958076, 0.01977197649416993, -0.001929540709037939], [0.006317255055320382, -0.001929540709037939, 0.003672177417492858]],
     shapes: [{shape: cylinder, center: [-0.07173274832632572, 0.02191003162841254, 0.1854032452024343], axis: [-0.3586637416316286, 0.1095501581420627, 0.9270162260121716], radius: 0.04, length: 0.4}]}
  - {name: piston1, mass: 0.5, com: [0.07173274832632572, -0.02191003162841254, -0.1854032452024343],
     inertia: [[0.005847660706793696, 0.0002501569632191215, 0.002116834588712619], [0.0002501569632191215, 0.006590258790151679, -0.0006465653954846427], [0.002116834588712619, -0.0006465653954846427, 0.001195413836387958]],
     shapes: [{shape: cylinder, center: [0.07173274832632572, -0.02191003162841254, -0.1854032452024343], axis: [-0.3586637416316286, 0.1095501581420627, 0.9270162260121716], radius: 0.025, length: 0.4}]}
  - {name: cylinder2, mass: 1.5, com: [0.05484101815108867, -0.05116736651966747, 0.1854032452024343],
     inertia: [[0.01857141979587218, 0.001332883476123033, -0.004829658799323285], [0.001332883476123033, 0.01875640278663496, 0.00450613300557415], [-0.004829658799323285, 0.00450613300557415, 0.003672177417492858]],
     shapes: [{shape: cylinder, center: [0.05484101815108867, -0.05116736651966747, 0.1854032452024343], axis: [0.2742050907554434, -0.2558368325983373, 0.9270162260121716], radius: 0.04, length: 0.4}]}
  - {name: piston2, mass: 0.5, com: [-0.05484101815108867, 0.05116736651966747, -0.1854032452024343],
     inertia: [[0.006187966984230854, 0.0004466328841043848, -0.001618359352053943], [0.0004466328841043848, 0.00624995251271452, 0.001509949831692391], [-0.001618359352053943, 0.001509949831692391, 0.001195413836387958]],
     shapes: [{shape: cylinder, center: [-0.05484101815108867, 0.05116736651966747, -0.1854032452024343], axis: [0.2742050907554434, -0.2558368325983373, 0.9270162260121716], radius: 0.025, length: 0.4}]}
  - {name: cylinder3, mass: 1.5, com: [0.01689173017523704, -0.07307739814807999, 0.1854032452024343],
     inertia: [[0.01986446798955132, 0.0005863417534272238, -0.001487596255997095], [0.0005863417534272238, 0.01746335459295582, 0.006435673714612088], [-0.001487596255997095, 0.006435673714612088, 0.003672177417492858]],
     shapes: [{shape: cylinder, center: [0.01689173017523704, -0.07307739814807999, 0.1854032452024343], axis: [0.08445865087618522, -0.3653869907404, 0.9270162260121716], radius: 0.04, length: 0.4}]}
  - {name: piston3, mass: 0.5, com: [-0.01689173017523704, 0.07307739814807999, -0.1854032452024343],
     inertia: [[0.006621251554393513, 0.0001964759208852628, -0.0004984752366586758], [0.0001964759208852628, 0.005816667942551864, 0.002156515227177033], [-0.0004984752366586758, 0.002156515227177033, 0.001195413836387958]],
     shapes: [{shape: cylinder, center: [-0.01689173017523704, 0.07307739814807999, -0.1854032452024343], axis: [0.08445865087618522, -0.3653869907404, 0.9270162260121716], radius: 0.025, length: 0.4}]}
  - {name: cylinder4, mass: 1.5, com: [0.01689173017523707, 0.07307739814807999, 0.1854032452024343],
     inertia: [[0.01986446798955132, -0.0005863417534272249, -0.001487596255997098], [-0.0005863417534272249, 0.01746335459295582, -0.006435673714612088], [-0.001487596255997098, -0.006435673714612088, 0.003672177417492858]],
     shapes: [{shape: cylinder, center: [0.01689173017523707, 0.07307739814807999, 0.1854032452024343], axis: [0.08445865087618536, 0.3653869907404, 0.9270162260121716], radius: 0.04, length: 0.4}]}
  - {name: piston4, mass: 0.5, com: [-0.01689173017523707, -0.07307739814807999, -0.1854032452024343],
     inertia: [[0.006621251554393512, -0.0001964759208852631, -0.0004984752366586767], [-0.0001964759208852631, 0.005816667942551864, -0.002156515227177033], [-0.0004984752366586767, -0.002156515227177033, 0.001195413836387958]],
     shapes: [{shape: cylinder, center: [-0.01689173017523707, -0.07307739814807999, -0.1854032452024343], axis: [0.08445865087618536, 0.3653869907404, 0.9270162260121716], radius: 0.025, length: 0.4}]}
  - {name: cylinder5, mass: 1.5, com: [0.05484101815108861, 0.05116736651966747, 0.1854032452024343],
     inertia: [[0.01857141979587219, -0.001332883476123032, -0.00482965879932328], [-0.001332883476123032, 0.01875640278663496, -0.00450613300557415], [-0.00482965879932328, -0.00450613300557415, 0.003672177417492855]],
     shapes: [{shape: cylinder, center: [0.05484101815108861, 0.05116736651966747, 0.1854032452024343], axis: [0.274205090755443, 0.2558368325983373, 0.9270162260121717], radius: 0.04, length: 0.4}]}
  - {name: piston5, mass: 0.5, com: [-0.05484101815108861, -0.05116736651966747, -0.1854032452024343],
     inertia: [[0.006187966984230856, -0.0004466328841043842, -0.001618359352053941], [-0.0004466328841043842, 0.00624995251271452, -0.001509949831692391], [-0.001618359352053941, -0.001509949831692391, 0.001195413836387956]],
     shapes: [{shape: cylinder, center: [-0.05484101815108861, -0.05116736651966747, -0.1854032452024343], axis: [0.274205090755443, 0.2558368325983373, 0.9270162260121717], radius: 0.025, length: 0.4}]}
  - name: platform
    mass: 10.0
    com: [0.0, 0.0, 0.0]
    inertia: [0.225, 0.225, 0.45]
    shapes:                       # the plate, for the page
      - {shape: cylinder, center: [0.0, 0.0, 0.0], axis: [0.0, 0.0, 1.0], radius: 0.33, length: 0.02}
    points:
      p0: [0.2121320343559643, -0.2121320343559643, 0.0]
      p1: [0.2121320343559643, 0.2121320343559643, 0.0]
      p2: [0.07764571353075624, 0.2897777478867205, 0.0]
      p3: [-0.2897777478867205, 0.07764571353075631, 0.0]
      p4: [-0.2897777478867205, -0.07764571353075625, 0.0]
      p5: [0.0776457135307561, -0.2897777478867206, 0.0]

# Legs: 200 N, 1 m/s, a stroke of [0.55, 0.95] m, 20 N s/m; passive joints 10 rad/s, no damping.
joints:
  - {name: base0, type: universal, axes: [[0.292117223797062, -0.9563825215681733, 0.0], [-0.8865821157681323, -0.2707974063575053, -0.3750212216797212]],
     parent: base, parent_point: B0, child: cylinder0, child_point: [0.0, 0.0, 0.0], velocity_limit: 10}
  - {name: l0, type: prismatic, direction: [-0.3586637416316286, -0.1095501581420627, 0.9270162260121716], parent: cylinder0, parent_point: [0.0, 0.0, 0.0],
     child: piston0, child_point: [0.0, 0.0, 0.0], damping: 20, velocity_limit: 1.0,
     position_limits: [0.55, 0.95], actuated: true, effort_limit: 200}
  - {name: top0, type: spherical, axes: [[0.292117223797062, -0.9563825215681733, 0.0], [-0.8865821157681323, -0.2707974063575053, -0.3750212216797212], [-0.3586637416316286, -0.1095501581420627, 0.9270162260121716]],
     parent: piston0, parent_point: [0.0, 0.0, 0.0], child: platform, child_point: p0, velocity_limit: 10}
  - {name: base1, type: universal, axes: [[-0.292117223797062, -0.9563825215681733, 0.0], [-0.8865821157681323, 0.2707974063575053, -0.3750212216797212]],
     parent: base, parent_point: B1, child: cylinder1, child_point: [0.0, 0.0, 0.0], velocity_limit: 10}
  - {name: l1, type: prismatic, direction: [-0.3586637416316286, 0.1095501581420627, 0.9270162260121716], parent: cylinder1, parent_point: [0.0, 0.0, 0.0],
     child: piston1, child_point: [0.0, 0.0, 0.0], damping: 20, velocity_limit: 1.0,
     position_limits: [0.55, 0.95], actuated: true, effort_limit: 200}
  - {name: top1, type: spherical, axes: [[-0.292117223797062, -0.9563825215681733, 0.0], [-0.8865821157681323, 0.2707974063575053, -0.3750212216797212], [-0.3586637416316286, 0.1095501581420627, 0.9270162260121716]],
     parent: piston1, parent_point: [0.0, 0.0, 0.0], child: platform, child_point: p1, velocity_limit: 10}
  - {name: base2, type: universal, axes: [[0.6821929475149255, 0.7311721974753266, 0.0], [0.6778084910686035, -0.6324039316174057, -0.3750212216797212]],
     parent: base, parent_point: B2, child: cylinder2, child_point: [0.0, 0.0, 0.0], velocity_limit: 10}
  - {name: l2, type: prismatic, direction: [0.2742050907554434, -0.2558368325983373, 0.9270162260121716], parent: cylinder2, parent_point: [0.0, 0.0, 0.0],
     child: piston2, child_point: [0.0, 0.0, 0.0], damping: 20, velocity_limit: 1.0,
     position_limits: [0.55, 0.95], actuated: true, effort_limit: 200}
  - {name: top2, type: spherical, axes: [[0.6821929475149255, 0.7311721974753266, 0.0], [0.6778084910686035, -0.6324039316174057, -0.3750212216797212], [0.2742050907554434, -0.2558368325983373, 0.9270162260121716]],
     parent: piston2, parent_point: [0.0, 0.0, 0.0], child: platform, child_point: p2, velocity_limit: 10}
  - {name: base3, type: universal, axes: [[0.9743101713119878, 0.2252103240928465, 0.0], [0.2087736246995286, -0.9032013379749113, -0.3750212216797211]],
     parent: base, parent_point: B3, child: cylinder3, child_point: [0.0, 0.0, 0.0], velocity_limit: 10}
  - {name: l3, type: prismatic, direction: [0.08445865087618522, -0.3653869907404, 0.9270162260121716], parent: cylinder3, parent_point: [0.0, 0.0, 0.0],
     child: piston3, child_point: [0.0, 0.0, 0.0], damping: 20, velocity_limit: 1.0,
     position_limits: [0.55, 0.95], actuated: true, effort_limit: 200}
  - {name: top3, type: spherical, axes: [[0.9743101713119878, 0.2252103240928465, 0.0], [0.2087736246995286, -0.9032013379749113, -0.3750212216797211], [0.08445865087618522, -0.3653869907404, 0.9270162260121716]],
     parent: piston3, parent_point: [0.0, 0.0, 0.0], child: platform, child_point: p3, velocity_limit: 10}
  - {name: base4, type: universal, axes: [[-0.9743101713119878, 0.2252103240928469, 0.0], [0.208773624699529, 0.9032013379749113, -0.3750212216797211]],
     parent: base, parent_point: B4, child: cylinder4, child_point: [0.0, 0.0, 0.0], velocity_limit: 10}
  - {name: l4, type: prismatic, direction: [0.08445865087618536, 0.3653869907404, 0.9270162260121716], parent: cylinder4, parent_point: [0.0, 0.0, 0.0],
     child: piston4, child_point: [0.0, 0.0, 0.0], damping: 20, velocity_limit: 1.0,
     position_limits: [0.55, 0.95], actuated: true, effort_limit: 200}
  - {name: top4, type: spherical, axes: [[-0.9743101713119878, 0.2252103240928469, 0.0], [0.208773624699529, 0.9032013379749113, -0.3750212216797211], [0.08445865087618536, 0.3653869907404, 0.9270162260121716]],
     parent: piston4, parent_point: [0.0, 0.0, 0.0], child: platform, child_point: p4, velocity_limit: 10}
  - {name: base5, type: universal, axes: [[-0.682192947514926, 0.7311721974753261, 0.0], [0.6778084910686032, 0.6324039316174063, -0.375021221679721]],
     parent: base, parent_point: B5, child: cylinder5, child_point: [0.0, 0.0, 0.0], velocity_limit: 10}
  - {name: l5, type: prismatic, direction: [0.274205090755443, 0.2558368325983373, 0.9270162260121717], parent: cylinder5, parent_point: [0.0, 0.0, 0.0],
     child: piston5, child_point: [0.0, 0.0, 0.0], damping: 20, velocity_limit: 1.0,
     position_limits: [0.55, 0.95], actuated: true, effort_limit: 200}
  - {name: top5, type: spherical, axes: [[-0.682192947514926, 0.7311721974753261, 0.0], [0.6778084910686032, 0.6324039316174063, -0.375021221679721], [0.274205090755443, 0.2558368325983373, 0.9270162260121717]],
     parent: piston5, parent_point: [0.0, 0.0, 0.0], child: platform, child_point: p5, velocity_limit: 10}

loops:
  - [base0, l0, top0, top1, l1, base1]
  - [base0, l0, top0, top2, l2, base2]
  - [base0, l0, top0, top3, l3, base3]
  - [base0, l0, top0, top4, l4, base4]
  - [base0, l0, top0, top5, l5, base5]

# det(Phi_r) = -0.3^3 s prod_i l_i^2 cos(base_i_2) cos(top_i_2), s the
# reference's determinant (docs/GOUGH_STEWART.md): the singularity function,
# its margin and b are then s itself.
singularity_factor:
  constant: -0.027
  powers: {l0: 2, l1: 2, l2: 2, l3: 2, l4: 2, l5: 2}
  cosines: [base0_2, top0_2, base1_2, top1_2, base2_2, top2_2, base3_2, top3_2, base4_2, top4_2, base5_2, top5_2]

end_effector: {link: platform, point: [0.0, 0.0, 0.0]}
