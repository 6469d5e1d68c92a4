<!--
  The reference scene (coopmanip): two PUMA 560 arms with prismatic grippers carry a 0.5 kg box.
  Load it through coopmanip (sim::WorldModel): the two include elements are expanded with the mount body name as a
  prefix (robot1_end_effector, ...), which MuJoCo 2.2's own include cannot do.

  Contacts: the friction grasp holds only with elliptic cones, impratio 10, the Newton solver and stiff
  solref/solimp on pads and box (set on the pads in puma560_gripper.xml and on the box here).
  The welds are inactive here; the weld grasp turns them on and the pad collisions off, and sets their relative
  pose after the arms are placed.
-->
<mujoco model="two_puma_box">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.8" solver="Newton" cone="elliptic" impratio="10" iterations="50"/>
  <size njmax="600" nconmax="120"/>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.84" rgb2="0.72 0.72 0.75" width="300" height="300"/>
    <material name="floor" texture="grid" texrepeat="6 6" reflectance="0.05"/>
  </asset>
  <worldbody>
    <light name="sun" pos="0.5 0 3" dir="-0.2 0 -1" directional="true" diffuse="0.7 0.7 0.7"/>
    <geom name="ground" type="box" size="1.5 1.5 0.05" pos="0 0 0" material="floor"/>
    <camera name="front" pos="1.5 0 0.5" xyaxes="0 1 0 0 0 1"/>
    <camera name="top" pos="1.5 0 2.0" xyaxes="0 1 0 -1.6 0 1.5"/>

    <body name="robot1" pos="0.15 -0.6 0">
      <include file="puma560_gripper.xml"/>
    </body>
    <body name="robot2" pos="0.15 0.6 0">
      <include file="puma560_gripper.xml"/>
    </body>

    <!-- 0.35 x 0.35 x 0.05 m, 0.5 kg, the course's inertia; its ends rest on both palms. -->
    <body name="object" pos="0 0.005 0.405">
      <freejoint name="object"/>
      <inertial pos="0 0 0" mass="0.5" diaginertia="0.0012 0.0012 0.0022"/>
      <geom name="object" type="box" size="0.175 0.175 0.025" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" rgba="0.85 0.55 0.2 1"/>
    </body>
  </worldbody>
  <equality>
    <weld name="robot1_grasp" body1="robot1_end_effector" body2="object" active="false" solref="0.002 1" solimp="0.9999 0.9999 0.001"/>
    <weld name="robot2_grasp" body1="robot2_end_effector" body2="object" active="false" solref="0.002 1" solimp="0.9999 0.9999 0.001"/>
  </equality>
</mujoco>
