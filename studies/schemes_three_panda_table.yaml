# The control schemes side by side on three Pandas carrying the table (docs/schemes.md): each scheme with its
# own gains (studies/scheme_gains.yaml chose them), under the nominal model, a box 30 % heavier than believed,
# 40 % less friction, a 5 N push for 0.2 s and 0.5 N of wrist force/torque noise: 8 x 5 = 40 cases of 8 s.
# The augmented object runs with and without its sensed internal force loop, each with the virtual linkage
# and with G⁺.
#   coopmanip batch studies/schemes_three_panda_table.yaml     (scripts/schemes.py makes the tables)
scenario: ../scenarios/three_panda_table.yaml
duration: 8
parameters:
  variant:
    variants:
      augmented_object: {controller.scheme: augmented_object}
      augmented_object_pseudo_inverse: {controller.scheme: augmented_object, controller.load_distribution: pseudo_inverse}
      augmented_object_open_loop: {controller.scheme: augmented_object, controller.internal_feedback: false}
      augmented_object_pseudo_inverse_open_loop: {controller.scheme: augmented_object, controller.load_distribution: pseudo_inverse, controller.internal_feedback: false}
      decentralized: {controller.scheme: decentralized}
      leader_follower: {controller.scheme: leader_follower, controller.kp: 1000, controller.kv: 63}
      object_impedance: {controller.scheme: object_impedance}
      object_impedance_virtual_linkage: {controller.scheme: object_impedance, controller.load_distribution: virtual_linkage}
  condition:
    variants:
      nominal: {}
      mass_x1.3: {errors.object_mass: 1.3}
      friction_x0.6: {errors.friction: 0.6}
      push_5N: {disturbance.push.force: [5, 0, 0], disturbance.push.at: 4, disturbance.push.duration: 0.2}
      ft_noise_0.5N: {sensors.ft_noise: 0.5}
