# How often the pick and place of scenarios/pick_place_box.yaml succeeds when the world is not what the
# scenario says: 50 draws (seed 1) of the box's mass (±30 %), the friction of the pads, the box and the tables
# (±40 %), and where the box lies on its table (±2 cm in x and y, ±10° about the vertical; the controller finds
# it by measuring it). Once with the optimal internal forces and the sensed loops (the scenario's), once with
# the fixed −15 N beside them for comparison. docs/robustness.md, "Pick and place", has the table.
#   coopmanip batch studies/pick_place_robustness.yaml
scenario: ../scenarios/pick_place_box.yaml
duration: 14
parameters:
  controller.internal_forces: [optimal, fixed]
  errors.object_mass: {uniform: [0.7, 1.3]}
  errors.friction: {uniform: [0.6, 1.4]}
  errors.object_x: {uniform: [-0.02, 0.02]}
  errors.object_y: {uniform: [-0.02, 0.02]}
  errors.object_yaw_deg: {uniform: [-10, 10]}
samples: 50
seed: 1
