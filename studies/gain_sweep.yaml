# The object's tracking gains on the default scenario (the homework's two PUMAs and box, fixed -15 N squeeze):
# kp x kv around its 30 / 10, 3 x 3 = 9 cases of 5 s.
#   coopmanip batch studies/gain_sweep.yaml --plots
scenario: ../scenarios/two_puma_box.yaml
duration: 5
parameters:
  controller.kp: [15, 30, 60]   # 1/s^2
  controller.kv: [5, 10, 20]    # 1/s
