# The object's tracking gains on the default scenario: kp x kv, 3 x 3 = 9 cases of 5 s.
#   coopmanip batch studies/gain_sweep.yaml --plots
scenario: ../scenarios/two_puma_box.yaml
duration: 5
set:
  controller.internal_forces: optimal
parameters:
  controller.kp: [50, 100, 200]
  controller.kv: [10, 20, 30]
