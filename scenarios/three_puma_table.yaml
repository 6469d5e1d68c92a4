# A second reference cell (the homework's Problem 1, scaled to what PUMA 560 arms reach): three PUMA 560 arms
# with their grippers clamp three edges of a square table top and carry it along y = 0.1 sin(2 pi t / 3) at
# z = 0.4 while every pair of grasps holds 5 N of compression (Problem 1's figure) and no internal moment.
# Only what differs from the reference scene is written here; everything else has the same defaults, and every
# value can be overridden: coopmanip run scenarios/three_puma_table.yaml --set arms.far.initial_q_deg=[...]
#
# The arms: left and right are the reference scene's robot1 and robot2; far is robot1's whole setup (base and
# joint angles) turned 90 degrees about the world z axis through the table's centre, so it reaches the table's
# +x edge as robot1 reaches its -y edge.

arms:
  - name: left
    model: ../models/puma560_gripper.xml
    base: {position: [0.15, -0.6, 0]}
    initial_q_deg: [90, -22.5, 212, 90, 100, 180]
  - name: right
    model: ../models/puma560_gripper.xml
    base: {position: [0.15, 0.6, 0]}
    initial_q_deg: [90, 202.5, -28, -90, 97, 180]
  - name: far
    model: ../models/puma560_gripper.xml
    base: {position: [0.6, 0.15, 0], rpy_deg: [0, 0, 90]}
    initial_q_deg: [90, -22.5, 212, 90, 100, 180]

object:
  shape: box
  size: [0.35, 0.35, 0.05]        # m: a square table top
  mass: 0.75                      # kg (inertia: a solid box of that size and mass)
  position: [0, 0.005, 0.405]     # m, world: resting on the three palms

grasp:
  type: friction

controller:
  internal_tension: -5            # N, every member (three members: left-right, left-far, right-far)
  internal_moments: [0, 0, 0, 0, 0, 0, 0, 0, 0]  # N m: twist, bending y, z per grasp (3N for N >= 3)

trajectory:
  type: sine
  center: [0, 0, 0.4]
  amplitude: 0.1
  period: 3
