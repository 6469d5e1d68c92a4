# Two PUMA 560 arms and two Franka Panda arms carry a long panel together (N = 4: six members of the virtual
# linkage, twelve internal moments). The PUMAs hold the panel's long edges as in the reference scene (palm
# under, finger on top), raised on 0.2 m risers so the panel is at the Pandas' working height; the Pandas pinch
# the tabs at its ends, which stand on uprights 10 cm above the panel. Every pair of grasps holds 3 N of
# compression and no internal moment while the panel follows y = 0.1 sin(2 pi t / 3); for a point-to-point move:
#   coopmanip run scenarios/four_arm_panel.yaml --set trajectory.type=point_to_point \
#     --set trajectory.target=[0.05,0.05,0.66]
#
# Why the tabs: four grasps in one plane (a flat panel held at its edges) leave the virtual linkage without a
# member for the panel's out-of-plane twist, so G is singular there (docs/theory.md, "coplanar four"); raised
# grasps make the linkage a proper tetrahedron.
#
# Why 3 N: each Panda's grasp meets three members, nearly all along x, so 5 N on each asks its fingers for
# 14 N of sideways friction out of the 15 N two pads hold at 15 N of grip and mu 0.5 (friction use 0.95). At
# 3 N it is 0.6. (The PUMA's gripper takes at most 21.3 N, so the grip cannot go much higher.)
#
# The PUMAs have the reference scene's joint angles; the Pandas stand as in three_panda_table.yaml relative to
# their grasp (0.545 m away, facing it, 0.6 m below it: on 10.5 cm plinths), so they have the same joint angles.

arms:
  - name: left
    model: ../models/puma560_gripper.xml
    base: {position: [0.15, -0.6, 0.2]}
    initial_q_deg: [90, -22.5, 212, 90, 100, 180]
  - name: right
    model: ../models/puma560_gripper.xml
    base: {position: [0.15, 0.6, 0.2]}
    initial_q_deg: [90, 202.5, -28, -90, 97, 180]
  - name: near
    model: ../models/panda.xml
    base: {position: [-1.025, 0, 0.105]}
    initial_q_deg: [46.884, -36.013, -42.440, -127.077, -143.314, 163.904, 75.682]
    initial_gripper: 0.01
  - name: far
    model: ../models/panda.xml
    base: {position: [1.025, 0, 0.105], rpy_deg: [0, 0, 180]}
    initial_q_deg: [46.884, -36.013, -42.440, -127.077, -143.314, 163.904, 75.682]
    initial_gripper: 0.01

object:
  shape: box
  size: [0.8, 0.35, 0.05]         # m: the panel, long along x
  mass: 1.0                       # kg, spread over panel, uprights and tabs by volume
  position: [0, 0.005, 0.605]     # m, world: the panel's centre, resting on the PUMAs' palms
  parts:                          # object axes, from the panel's centre
    - {position: [-0.39, 0, 0.075], size: [0.02, 0.1, 0.1]}   # uprights
    - {position: [0.39, 0, 0.075], size: [0.02, 0.1, 0.1]}
    - {position: [-0.45, 0, 0.1], size: [0.1, 0.1, 0.05]}     # tabs the Pandas pinch
    - {position: [0.45, 0, 0.1], size: [0.1, 0.1, 0.05]}

grasp:
  type: friction

controller:
  internal_tension: -3            # N, every member (six); see below
  internal_moments: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]

trajectory:
  type: sine
  center: [0, 0, 0.61]            # the object's COM (8 mm above the panel's centre)
  amplitude: 0.1
  period: 3
