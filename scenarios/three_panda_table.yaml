# Three Franka Panda arms carry the table of the homework's Problem 1 (the three-person table), scaled to
# what Pandas reach: a 0.35 m square top, 5 cm thick, 0.75 kg, at 0.6 m. Each hand pinches one edge between
# its fingers (squeezing vertically) and the three carry it along y = 0.1 sin(2 pi t / 3) while every pair of
# grasps holds 5 N of compression and no internal moment. The arms are redundant (7 joints): a posture task in
# each arm's null space holds its self-motion at the initial pose without touching the table.
#
# The arms stand 0.7 m from the table's centre on three sides (the open side faces the front camera, +x),
# each facing it. The cell is symmetric: every
# arm has the same joint angles, solved once by damped least squares for the grasp pose (hand approach
# horizontal toward the centre, fingers opening vertically) as the solution with the widest margin to the
# joint limits near a relaxed reach. Panda's joint 6 range (-1 to 215 deg) leaves a horizontal approach at
# this height only with the wrist turned over (joint 5 near -143 deg), hence the pose.

arms:
  - name: left
    model: ../models/panda.xml
    base: {position: [0, -0.7, 0], rpy_deg: [0, 0, 90]}
    initial_q_deg: [46.884, -36.013, -42.440, -127.077, -143.314, 163.904, 75.682]
    initial_gripper: 0.01
  - name: right
    model: ../models/panda.xml
    base: {position: [0, 0.7, 0], rpy_deg: [0, 0, -90]}
    initial_q_deg: [46.884, -36.013, -42.440, -127.077, -143.314, 163.904, 75.682]
    initial_gripper: 0.01
  - name: back
    model: ../models/panda.xml
    base: {position: [-0.7, 0, 0]}
    initial_q_deg: [46.884, -36.013, -42.440, -127.077, -143.314, 163.904, 75.682]
    initial_gripper: 0.01

object:
  shape: box
  size: [0.35, 0.35, 0.05]        # m: a square table top
  mass: 0.75                      # kg (inertia: a solid box of that size and mass)
  position: [0, 0, 0.595]         # m, world: resting on the three lower fingers, 2 cm below the grasp

grasp:
  type: friction

controller:
  internal_tension: -5            # N, every member
  internal_moments: [0, 0, 0, 0, 0, 0, 0, 0, 0]

trajectory:
  type: sine
  center: [0, 0, 0.6]
  amplitude: 0.1
  period: 3
