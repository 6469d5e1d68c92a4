# The optimal internal forces on the default scenario under drawn model errors: the object's mass and COM and the
# pads' friction, 32 draws from seed 1 (the same draws on every machine). 32 cases of 5 s.
#   coopmanip batch studies/mass_friction_sampled.yaml --plots
scenario: ../scenarios/two_puma_box.yaml
duration: 5
set:
  controller.internal_forces: optimal
  controller.internal_feedback: true
parameters:
  errors.object_mass: {uniform: [0.8, 1.4]}
  errors.friction: {normal: [0.8, 0.1]}
  errors.object_com: {choice: [[0, 0, 0], [0, 0.02, 0], [0, -0.02, 0]]}
samples: 32
seed: 1
