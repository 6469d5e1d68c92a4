# Two Franka Panda arms carry a tray through a full-pose task, the cell built from the task alone: the grasps
# are declared on the tray (its two short ends, pinched across its thickness) and coopmanip solves every
# joint angle (`coopmanip scene scenarios/two_panda_tray.yaml --ik` prints them). The tray is lifted 10 cm,
# tilted 20 deg about its long axis, turned 45 deg about the vertical and brought back, in 8 sÞßˆ—ile the
# grasps hold 5 N of compression between them, closed on the wrist sensors.

arms:
  - name: left
    model: ../models/panda.xml
    base: {position: [0, -0.7, 0], rpy_deg: [0, 0, 90]}   # facing the tray
    initial_gripper: 0.028                # m per finger: the pads 2 mm clear of the 2 cm tray
  - name: right
    model: ../models/panda.xml
    base: {position: [0, 0.7, 0], rpy_deg: [0, 0, -90]}
    initial_gripper: 0.028

object:
  shape: box
  size: [0.25, 0.4, 0.02]         # m: a tray, long along y (between the arms)
  mass: 0.4                       # kg
  position: [0, 0, 0.7]           # m, world
  grasps:                         # each hand's grasp frame: x into the tray, z down across its thickness
    left: {face: -y, offset: [0, 0.02, 0]}    # 2 cm in from the end: the 3 cm pads lie on the tray
    right: {face: +y, offset: [0, -0.02, 0]}

grasp:
  type: friction

controller:
  internal_tension: -5            # N
  internal_feedback: true         # the sensed loop on the tension, as in the3 cm onto the 2 cm tray (its pads give a few mm); past 3.8 cm it holds nothing
