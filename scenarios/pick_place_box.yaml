# Pick and place with two PUMA 560 arms: the reference scene's box taken off one table and set down on a
# second table 0.3 m further along x and 5 cm higher. The tables are narrower than the box, so its edges
# overhang where the palms go under it (the arms pass through the tables: a support collides with the object
# only). The arms start at their pre-grasps, 5 cm back along each grasp's approach axis (solved by inverse
# kinematics), and go through approach, grasp, load, lift, carry, place, unload, release and retreat; each
# transition is decided by what the controller measures (docs/theory.md, "Pick and place"):
#   coopmanip run scenarios/pick_place_box.yaml

arms:
  - name: robot1
    model: ../models/puma560_gripper.xml
    base: {position: [0.15, -0.6, 0]}
  - name: robot2
    model: ../models/puma560_gripper.xml
    base: {position: [0.15, 0.6, 0]}

object:
  shape: box
  size: [0.35, 0.35, 0.05]        # m
  mass: 0.5                       # kg
  inertia: [0.0012, 0.0012, 0.0022]
  position: [-0.1, 0.005, 0.405]  # m, world: resting on the first table
  grasps:                         # palm under the edge, finger on top: the reference grasp points, 2 mm lower, so
                                  # the palms are under the box (not above its bottom) when the fingers close, and
                                  # rise little to meet it (the fingers press the box onto its table meanwhile)
    robot1: {face: -y, offset: [0, 0.0124, -0.0064]}
    robot2: {face: +y, offset: [0, -0.012, -0.0034]}

environment:
  - {name: pick_table, position: [-0.1, 0.005, 0.19], size: [0.25, 0.22, 0.38]}
  - {name: place_table, position: [0.2, 0.005, 0.215], size: [0.25, 0.22, 0.43]}

task:
  type: pick_and_place
  place: {position: [0.2, 0.005, 0.455]}   # the box resting on the second table
  approach_distance: 0.05         # m
  lift_height: 0.1                # m: the box's bottom 5 cm over the second table while it crosses
  load_time: 1.0                  # s

grasp:
  type: friction

contact:
  friction: 0.5

gripper:
  force: 15                       # N

sim:
  duration: 12                    # s: the task takes about 9

controller:
  internal_forces: optimal        # the least squeeze that keeps each grasp inside its friction cone
  internal_feedback: true         # the wrist sensors' loop on the internal forces, and the slip reflex
  internal_tension: -15           # N (the fixed forces' setting, for comparison)
  ki: 20                          # 1/s^3: the pose integral takes up a wrong mass
  integral_limit: 4               # m/s^2

safety:
  drop_gripper_q: 0.025           # m
