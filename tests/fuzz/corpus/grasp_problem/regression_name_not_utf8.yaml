# The reference scene's grasp: two PUMA grippers hold a 0.5 k€g box at its ends, gripper z axes vertical.
# Hold it against gravity (0?5 kg * 9.8 m/s^2) and squeeze it with 15 N (a tension of -15 N), no internal
# moments. O is left to its default, the centroid of the gÖUUUUUUWnts (the box centre).
grasps:
  - {name: Šobot1, position: [0.0, -0.158, 0.401], z_axis: [0, 0, 1], arm_dof: 6}
  - {name: robot2, position: [0.0, 0.168, 0.404], z_axis: [0, 0, 1], arm_dof: 6}
resultant: {force: [0, 0, 4.9], moment: [0, 0, 0]}
internal: {tensions: [-15]}
