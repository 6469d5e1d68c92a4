# Pick and place with three Franka Panda arms: a table top (0.35 m square, 3 cm thick, 0.75 kg) lifted off a
# rack and laid on a fixture 0.2 m on, turned 90 deg about the vertical (clockwise seen from above). The top
# carries a lug on three of its edges; each hand comes straight down onto its lug and pinches it across its
# 2 cm, so the quarter turn is the hands' last joint turning (a Panda pinching the top's edge from the side
# would have to turn its hand about the squeeze axis, which no pose of its wrist reaches). The arms stand
# round the midpoint between rack and fixture, each facing it, 20 deg round from its lug's side so that the
# turn carries every hand across its arm's front. Every joint angle is solved from the grasps
# (`coopmanip scene scenarios/pick_place_table.yaml --ik`); the feasibility check follows the whole task:
#   coopmanip check scenarios/pick_place_table.yaml
#   coopmanip run scenarios/pick_place_table.yaml

arms:
  - name: left
    model: ../models/panda.xml
    base: {position: [-0.171, -0.470, 0], rpy_deg: [0, 0, 70]}    # 0.5 m from the midpoint, facing it
    initial_gripper: 0.028                # m per finger: the pads 2 mm clear of the 2 cm lug
  - name: right
    model: ../models/panda.xml
    base: {position: [0.171, 0.470, 0], rpy_deg: [0, 0, -110]}
    initial_gripper: 0.028
  - name: back
    model: ../models/panda.xml
    base: {position: [-0.470, 0.171, 0], rpy_deg: [0, 0, -20]}
    initial_gripper: 0.028

object:
  shape: box
  size: [0.35, 0.35, 0.03]        # m: the top
  mass: 0.75                      # kg, spread over the top and its lugs
  position: [-0.1, 0, 0.45]       # m, world: resting on the rack
  parts:                          # the lugs, standing on the top 3 cm in from three of its edges
    - {position: [0, -0.145, 0.045], size: [0.06, 0.02, 0.06]}
    - {position: [0, 0.145, 0.045], size: [0.06, 0.02, 0.06]}
    - {position: [-0.145, 0, 0.045], size: [0.02, 0.06, 0.06]}
  grasps:                         # each grasp frame: x straight down into its lug, z across it (the squeeze)
    left: {position: [0, -0.145, 0.05], rpy_deg: [0, 90, -90]}
    right: {position: [0, 0.145, 0.05], rpy_deg: [0, 90, 90]}
    back: {position: [-0.145, 0, 0.05], rpy_deg: [0, 90, 180]}

environment:                      # narrower than the top: it overhangs both
  - {name: rack, position: [-0.1, 0, 0.2175], size: [0.2, 0.2, 0.435]}
  - {name: fixture, position: [0.1, 0, 0.2175], size: [0.2, 0.2, 0.435], rpy_deg: [0, 0, -90]}

task:
  type: pick_and_place
  place: {position: [0.1, 0, 0.45], rpy_deg: [0, 0, -90]}   # the top resting on the fixture, turned
  approach_distance: 0.05         # m: each hand starts 5 cm above its lug
  lift_height: 0.1                # m
  load_time: 1.0                  # s

grasp:
  type: friction

sim:
  duration: 11                    # s: the task takes about 10

controller:
  internal_forces: optimal        # the least squeeze that keeps each grasp inside its friction cone
  internal_feedback: true         # the wrist sensors' loop on the internal forces, and the slip reflex
  internal_tension: -5            # N (the fixed forces' setting, for comparison)

safety:
  drop_gripper_q: 0.038           # m: a Panda finger closes 3 cm onto the 2 cm lug (its pads give a few mm); past 3.8 cm it holds nothing
