# The gains of the schemes that have their own (docs/schemes.md, "Gains"): the leader's operational-space
# stiffness (the followers hold on to it) and the object impedance's, each over a small sweep on the three
# Pandas' table, nominal, 8 s. The best of each is what studies/schemes_*.yaml use.
#   coopmanip batch studies/scheme_gains.yaml
scenario: ../scenarios/three_panda_table.yaml
duration: 8
parameters:
  gains:
    variants:
      leader_kp_30: {controller.scheme: leader_follower, controller.kp: 30, controller.kv: 11}
      leader_kp_300: {controller.scheme: leader_follower, controller.kp: 300, controller.kv: 35}
      leader_kp_1000: {controller.scheme: leader_follower, controller.kp: 1000, controller.kv: 63}
      object_k_600: {controller.scheme: object_impedance, controller.object_impedance.stiffness: 600, controller.object_impedance.damping: 120, controller.object_impedance.rotational_stiffness: 30}
      object_k_2000: {controller.scheme: object_impedance, controller.object_impedance.stiffness: 2000, controller.object_impedance.damping: 250, controller.object_impedance.rotational_stiffness: 60}
      object_k_5000: {controller.scheme: object_impedance, controller.object_impedance.stiffness: 5000, controller.object_impedance.damping: 400, controller.object_impedance.rotational_stiffness: 100}
