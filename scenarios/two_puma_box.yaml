# The reference scene (the homework's Problem 2): two PUMA 560 arms with prismatic grippers carry a 0.5 kg box
# along y = 0.15 sin(2 pi t / 3) at z = 0.4 while squeezing it with 15 N.
# Every value here can be overridden on the command line: coopmanip run --set controller.kp=40 ...
# `coopmanip run --help` and README.md list every setting with its range and unit.

# The cell: coopmanip composes the simulated world from it (floor, cameras, each arm mounted at its base with its
# names prefixed by the arm's name, the object); `coopmanip scene THIS_FILE --export cell.xml` writes it out.
arms:
  - name: robot1
    model: ../models/puma560_gripper.xml  # one arm with its gripper (paths relative to this file)
    base: {position: [0.15, -0.6, 0]}     # m, world; orientation: rpy_deg or quaternion (default: none)
    initial_q_deg: [90, -22.5, 212, 90, 100, 180]  # one per arm joint
    initial_gripper: 0.0                  # m, open
    # end_effector: end_effector, grasp_site: grasp, gripper_joint: gripper (the defaults; none: no gripper)
  - name: robot2
    model: ../models/puma560_gripper.xml
    base: {position: [0.15, 0.6, 0]}
    initial_q_deg: [90, 202.5, -28, -90, 97, 180]
    initial_gripper: 0.0

object:
  shape: box                      # box or cylinder
  size: [0.35, 0.35, 0.05]        # m, full extents (cylinder: diameter, diameter, length)
  mass: 0.5                       # kg
  inertia: [0.0012, 0.0012, 0.0022]  # kg m^2 about the COM (the course's values; default: a solid box)
  position: [0, 0.005, 0.405]     # m, world: resting on both palms

grasp:
  type: friction                  # friction: pads squeeze the box; weld: rigid equality constraints

contact:
  friction: 0.5

gripper:
  force: 15                       # N, added on each gripper joint in every mode

sim:
  timestep: 0.001                 # s
  duration: 10                    # s of sim time

control:
  rate: 1000                      # Hz

controller:
  kp: 30                          # 1/s^2
  kv: 10                          # 1/s
  internal_tension: -15           # N (negative: compression)
  internal_moments: [0, 0, 0, 0, 0]  # N m: twist, bending y1, z1, y2, z2
  velocity_filter: 0.005          # s, low-pass on the measured object twist
  # The wrist force/torque sensors close the loop on the internal forces the arms make (a PI on the sensed
  # tension) and grip harder where a pad nears sliding: the homework's -15 N is carried by the pads' friction at
  # the edge of sliding, and open loop (false: the homework's controller) the pads slide 8 mm in 10 s.
  internal_feedback: true

stabilise:                        # the grasp-stabilising phase before cooperative control
  damping: 10                     # 1/s
  speed: 0.1                      # m/s: both grippers slower than this...
  cycles: 40                      # ...for more than this many cycles

trajectory:
  type: sine                      # sine, hold, circle_xy, circle_yz, point_to_point
  center: [0, 0, 0.4]             # m
  amplitude: 0.15                 # m
  period: 3                       # s
  target: [0, 0.1, 0.45]          # m (point_to_point)

safety:
  torque_limit: 200               # N m
  safe_damping: 10                # 1/s
  drop_gripper_q: 0.025           # m: a gripper closed past half the object's thickness has dropped it
  max_slip: 0.02                  # m: a grasp point that slid this far on the object has lost it
  stabilise_timeout: 5            # s: a grasp not settled by then latches (the arms cannot reach or hold it)
