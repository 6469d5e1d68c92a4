# The eight-Panda table turned 90 deg and tilted 40: no candidate of any arm follows it, each is followed to its first failure.
# Eight Franka Panda arms carry a banquet table top (0.8 m square, 3 cm thick, 2 kg), the cell built from the
# task alone: two lugs stand on each edge, every hand comes straight down onto one and pinches it across its
# 2 cm, and coopmanip solves every joint angle (`coopmanip scene scenarios/eight_panda_table.yaml --ik`). The
# top is lifted 8 cm, tilted 8 deg about x, turned 15 deg about the vertical and set back, in 8 s, while the
# optimiser holds the least squeeze that keeps all eight grasps inside their friction cones.
#
# N = 8: 18 members of the virtual linkage, 24 internal moments, 56 DOF in all (6 object, 42 internal, 8 of the
# arms' redundancy). The lugs are alternately 6 and 12 cm tall round the table: eight grasps in one plane leave
# the virtual linkage without members for the top's out-of-plane twists, so G would be singular
# (docs/theory.md, "coplanar four"; the panel's tabs in four_arm_panel.yaml are there for the same reason).
# Each arm stands 0.333 m out from its lug, facing it, as in pick_place_table.yaml: 0.4 m from its neighbour
# on the same edge and 0.71 m from the one round the corner.
#
# The lugs are pinched radially, so a compression between them pushes every lug along its squeeze: with the fixed
# forces (`--set controller.internal_forces=fixed`) the grippers' 15 N hold it at internal_tension 0, and at -3 N
# one lug slides 6 mm off its pads. The optimiser chooses no compression either, and 5 N of grip.
#   coopmanip check scenarios/eight_panda_table.yaml
#   coopmanip run scenarios/eight_panda_table.yaml

arms:
  - name: p1
    model: ../models/panda.xml
    base: {position: [-0.200, -0.703, 0], rpy_deg: [0, 0, 90]}
    initial_gripper: 0.028                # m per finger: the pads 2 mm clear of the 2 cm lug
  - name: p2
    model: ../models/panda.xml
    base: {position: [0.200, -0.703, 0], rpy_deg: [0, 0, 90]}
    initial_gripper: 0.028
  - name: p3
    model: ../models/panda.xml
    base: {position: [0.703, -0.200, 0], rpy_deg: [0, 0, -180]}
    initial_gripper: 0.028
  - name: p4
    model: ../models/panda.xml
    base: {position: [0.703, 0.200, 0], rpy_deg: [0, 0, -180]}
    initial_gripper: 0.028
  - name: p5
    model: ../models/panda.xml
    base: {position: [0.200, 0.703, 0], rpy_deg: [0, 0, -90]}
    initial_gripper: 0.028
  - name: p6
    model: ../models/panda.xml
    base: {position: [-0.200, 0.703, 0], rpy_deg: [0, 0, -90]}
    initial_gripper: 0.028
  - name: p7
    model: ../models/panda.xml
    base: {position: [-0.703, 0.200, 0], rpy_deg: [0, 0, 0]}    # and back
    initial_gripper: 0.028
  - name: p8
    model: ../models/panda.xml
    base: {position: [-0.703, -0.200, 0], rpy_deg: [0, 0, 0]}    # and back
    initial_gripper: 0.028

object:
  shape: box
  size: [0.8, 0.8, 0.03]          # m: the top
  mass: 2.0                       # kg, spread over the top and its lugs
  position: [0, 0, 0.45]          # m, world: the top's centre, in the hands
  parts:                          # the lugs, 3 cm in from the edges, 0.2 m either side of each edge's middle
    - {position: [-0.200, -0.370, 0.045], size: [0.06, 0.02, 0.06]}
    - {position: [0.200, -0.370, 0.075], size: [0.06, 0.02, 0.12]}
    - {position: [0.370, -0.200, 0.045], size: [0.02, 0.06, 0.06]}
    - {position: [0.370, 0.200, 0.075], size: [0.02, 0.06, 0.12]}
    - {position: [0.200, 0.370, 0.045], size: [0.06, 0.02, 0.06]}
    - {position: [-0.200, 0.370, 0.075], size: [0.06, 0.02, 0.12]}
    - {position: [-0.370, 0.200, 0.045], size: [0.02, 0.06, 0.06]}
    - {position: [-0.370, -0.200, 0.075], size: [0.02, 0.06, 0.12]}
  grasps:                         # each grasp frame: x straight down into its lug, z across it (the squeeze)
    p1: {position: [-0.200, -0.370, 0.050], rpy_deg: [0, 90, -90]}
    p2: {position: [0.200, -0.370, 0.110], rpy_deg: [0, 90, -90]}
    p3: {position: [0.370, -0.200, 0.050], rpy_deg: [0, 90, 0]}
    p4: {position: [0.370, 0.200, 0.110], rpy_deg: [0, 90, 0]}
    p5: {position: [0.200, 0.370, 0.050], rpy_deg: [0, 90, 90]}
    p6: {position: [-0.200, 0.370, 0.110], rpy_deg: [0, 90, 90]}
    p7: {position: [-0.370, 0.200, 0.050], rpy_deg: [0, 90, 180]}
    p8: {position: [-0.370, -0.200, 0.110], rpy_deg: [0, 90, 180]}

grasp:
  type: friction

controller:
  internal_forces: optimal        # the least squeeze that keeps each grasp inside its friction cone
  internal_feedback: true         # the wrist sensors' loop on the internal forces, and the slip reflex
  internal_tension: 0             # N, every member: the fixed forces' setting (see above)

sim:
  duration: 9                     # s: the 8 s task after the grasp settles, and its end at rest

trajectory:
  type: waypoints                 # the top's frame (its centre of mass, 2.8 mm above the top's centre) in the world
  waypoints:
    - {t: 0, position: [0, 0, 0.4528]}
    - {t: 1.5, position: [0, 0, 0.5328]}                       # lift 8 cm
    - {t: 3.5, position: [0, 0, 0.5328], rpy_deg: [8, 0, 0]}    # tilt 8 deg about x
    - {t: 5.5, position: [0, 0, 0.5328], rpy_deg: [40, 0, 90]}   # turn 15 deg about the vertical
    - {t: 8, position: [0, 0, 0.4528], rpy_deg: [0, 0, 0]}    # and back

safety:
  drop_gripper_q: 0.038           # m: a Panda finger closes 3 cm onto the 2 cm lug; past 3.8 cm it holds nothing
