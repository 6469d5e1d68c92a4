# How the friction grasp holds against model errors (docs/robustness.md), as a grid: the fixed -15 N squeeze
# against the optimal internal forces with the sensed loops (internal force feedback, the joint disturbance
# observer), under errors in the object's mass, the friction and the arms' masses. 2 x 3 x 2 x 2 = 24 cases of
# 10 s; a case that drops the box latches and is a row like the others.
#   coopmanip batch studies/robustness.yaml --plots
scenario: ../scenarios/two_puma_box.yaml
duration: 10
set:
  controller.internal_feedback: true
  controller.disturbance_observer: true
parameters:
  controller.internal_forces: [fixed, optimal]
  errors.object_mass: [1.0, 1.3]
  errors.friction: [1.0, 0.8, 0.6]
  errors.arm_mass: [[1, 1], [0.85, 1]]
