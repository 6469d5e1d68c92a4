<!--
  PUMA 560 with a prismatic gripper, one kinematic chain (coopmanip).

  Written from the reference setup's joint and link tables (docs/models.md). Joint origins are URDF-style
  (xyz, then fixed-axis roll-pitch-yaw), hence eulerseq="XYZ". Loadable on its own (the controller's model of
  one arm: base at the origin); a scenario's cell mounts it once per arm, every name prefixed with the arm's
  (io::composeScene).

  Deviations from the tables, on purpose:
  - lower_arm izz 0.0785 instead of 0.086: the tabled inertia violates ixx + iyy >= izz and MuJoCo refuses it.
  - gripper range -0.005 ... 0.068 m, damping 10 (the URDF's -0.06 ... 0 cannot close on the box).
  - armature: the motor rotor inertias reflected through the gear ratios (Corke's PUMA 560 data, Jm G^2),
    which a real PUMA has and which makes joint-space control tamer.
  The motors carry the reference setup's joint effort limits (URDF: 97.6, 186.4, 89.4, 24.2, 20.1, 21.3 N m,
  gripper 21.3 N) as their force ranges: what coopmanip's safety monitor and safe controller read as the
  arm's torque limits. coopmanip applies its torques directly (qfrc_applied); the motors stay at zero.
-->
<mujoco model="puma560_gripper">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.8"/>
  <worldbody>
    <!-- The pedestal, fixed to the mount frame (visual only). -->
    <geom name="pedestal" type="cylinder" fromto="0 0 0 0 0 0.6" size="0.08" contype="0" conaffinity="0" group="1" rgba="0.35 0.35 0.38 1"/>
    <body name="base" pos="0 0 0.66">
      <joint name="shoulder_yaw" type="hinge" axis="0 0 1" armature="0.78"/>
      <inertial pos="0 0 0" mass="34.4" diaginertia="0.18 0.18 0.35"/>
      <geom name="base_visual" type="cylinder" fromto="0 0 -0.06 0 0 0.06" size="0.09" contype="0" conaffinity="0" group="1" rgba="0.75 0.75 0.78 1"/>
      <body name="upper_arm" pos="0 0.2435 0" euler="-1.5707963267948966 0 0">
        <joint name="shoulder_pitch" type="hinge" axis="0 0 1" armature="2.32"/>
        <inertial pos="0.068 0.006 -0.016" mass="17.4" diaginertia="0.130 0.524 0.539"/>
        <geom name="upper_arm_visual" type="capsule" fromto="0 0 -0.02 0.4318 0 -0.02" size="0.06" contype="0" conaffinity="0" group="1" rgba="0.75 0.75 0.78 1"/>
        <body name="lower_arm" pos="0.4318 0 -0.0934">
          <joint name="elbow" type="hinge" axis="0 0 1" armature="0.58"/>
          <inertial pos="0 -0.143 0.014" mass="6.04" diaginertia="0.066 0.0125 0.0785"/>
          <geom name="lower_arm_visual" type="capsule" fromto="0 0 0 -0.0203 -0.4331 0" size="0.04" contype="0" conaffinity="0" group="1" rgba="0.75 0.75 0.78 1"/>
          <body name="wrist_hand" pos="-0.0203 -0.4331 0" euler="1.5707963267948966 0 0">
            <joint name="wrist_roll1" type="hinge" axis="0 0 1" armature="0.19"/>
            <inertial pos="0 0 -0.019" mass="0.82" diaginertia="0.0018 0.0018 0.0013"/>
            <geom name="wrist_hand_visual" type="sphere" size="0.035" contype="0" conaffinity="0" group="1" rgba="0.55 0.55 0.6 1"/>
            <body name="wrist_finger" pos="0 0 0" euler="0 1.5707963267948966 -3.141592653589793">
              <joint name="wrist_pitch" type="hinge" axis="0 0 1" armature="0.17"/>
              <inertial pos="0 0 0" mass="0.34" diaginertia="0.0003 0.0003 0.0004"/>
              <geom name="wrist_finger_visual" type="capsule" fromto="0 0 0 -0.07 0 0" size="0.025" contype="0" conaffinity="0" group="1" rgba="0.55 0.55 0.6 1"/>
              <body name="end_effector" pos="-0.07 0 0" euler="1.5707963267948966 0 0">
                <joint name="wrist_roll2" type="hinge" axis="1 0 0" armature="0.19"/>
                <inertial pos="0 0 0.032" mass="0.09" diaginertia="1.5e-4 1.5e-4 4e-5"/>
                <!-- The grasp frame, origin midway between the pads when they squeeze a 5 cm object: x along the approach (into the object, the end effector's -x), z along the squeeze (the end effector's z, down onto the finger), as every arm's (docs/models.md). -->
                <site name="grasp" pos="-0.025 0 -0.005" quat="0 0 0 1" size="0.01" group="3"/>
                <!-- Wrist force/torque sensing: the wrench the wrist applies to the hand, at the last joint. -->
                <site name="wrist_ft" pos="0 0 0" size="0.01" group="3"/>
                <!-- The palm pad: four 5 mm spheres at the corners of a 7 x 7 cm face (z = 0.020), 6 cm apart, on a visual plate. Spheres against the box keep one steady contact each, where box-on-box contacts jump between aligned faces (docs/models.md). -->
                <geom name="palm_pad_plate" type="box" pos="-0.025 0 0.025" size="0.035 0.035 0.004" contype="0" conaffinity="0" group="1" rgba="0.3 0.3 0.32 1"/>
                <geom name="palm_pad_1" type="sphere" pos="-0.055 -0.03 0.025" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                <geom name="palm_pad_2" type="sphere" pos="-0.055 0.03 0.025" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                <geom name="palm_pad_3" type="sphere" pos="0.005 -0.03 0.025" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                <geom name="palm_pad_4" type="sphere" pos="0.005 0.03 0.025" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                <geom name="palm_stem" type="box" pos="0 0 -0.0125" size="0.005 0.02 0.0425" contype="0" conaffinity="0" group="1" rgba="0.3 0.3 0.32 1"/>
                <body name="gripper_finger" pos="0 0 0">
                  <joint name="gripper" type="slide" axis="0 0 1" range="-0.005 0.068" damping="10"/>
                  <inertial pos="0 0 0" mass="0.04" diaginertia="1.5e-5 1.5e-5 4e-6"/>
                  <!-- The finger pad: the same, its face at z = -0.045 with the fingers open. -->
                  <geom name="finger_pad_plate" type="box" pos="-0.025 0 -0.05" size="0.035 0.035 0.004" contype="0" conaffinity="0" group="1" rgba="0.3 0.3 0.32 1"/>
                  <geom name="finger_pad_1" type="sphere" pos="-0.055 -0.03 -0.05" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                  <geom name="finger_pad_2" type="sphere" pos="-0.055 0.03 -0.05" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                  <geom name="finger_pad_3" type="sphere" pos="0.005 -0.03 -0.05" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                  <geom name="finger_pad_4" type="sphere" pos="0.005 0.03 -0.05" size="0.005" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_yaw_motor" joint="shoulder_yaw" forcerange="-97.6 97.6"/>
    <motor name="shoulder_pitch_motor" joint="shoulder_pitch" forcerange="-186.4 186.4"/>
    <motor name="elbow_motor" joint="elbow" forcerange="-89.4 89.4"/>
    <motor name="wrist_roll1_motor" joint="wrist_roll1" forcerange="-24.2 24.2"/>
    <motor name="wrist_pitch_motor" joint="wrist_pitch" forcerange="-20.1 20.1"/>
    <motor name="wrist_roll2_motor" joint="wrist_roll2" forcerange="-21.3 21.3"/>
    <motor name="gripper_motor" joint="gripper" forcerange="-21.3 21.3"/>
  </actuator>
  <sensor>
    <force name="wrist_force" site="wrist_ft"/>
    <torque name="wrist_torque" site="wrist_ft"/>
  </sensor>
</mujoco>
