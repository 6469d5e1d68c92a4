# The reference homework's Problem 1: three people hold a table with one 7-DOF arm each.
# Seen from above (z up, out of the page); O is the table's centre; lengths in m.
#
#                           y
#                           ^
#  bob (-1, 0.5)  o---------|---------+
#                 |         |         |
#                 |         O---------o alice (1, 0)   --> x
#                 |                   |
# carol (-1, -0.5) o-------------------+
#
# Hold it up: 100 N vertical, no horizontal force, no net moment about O,
# 5 N compression between each pair of grasps, no internal moments.
reference: [0, 0, 0]
grasps:
  - {name: alice, position: [1.0, 0.0, 0.0], arm_dof: 7}
  - {name: bob, position: [-1.0, 0.5, 0.0], arm_dof: 7}
  - {name: carol, position: [-1.0, -0.5, 0.0], arm_dof: 7}
members: [[1, 2], [1, 3], [2, 3]]
resultant: {force: [0, 0, 100], moment: [0, 0, 0]}
internal:
  tensions: [-5, -5, -5]
  moments: [0, 0, 0, 0, 0, 0, 0, 0, 0]
