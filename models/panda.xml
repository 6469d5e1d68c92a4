<!--
  Franka Emika Panda (FER) with its parallel two-finger hand, one kinematic chain (coopmanip).

  Written from published numbers only (docs/models.md cites each): the modified-DH table and the joint limits of
  Franka's "Robot and interface specifications"; the link inertials of Gaz et al. (IEEE RA-L 4(4), 2019), in
  the DH link frames; Franka's self-collision capsules (franka_ros franka_arm.xacro, link frames); the hand's
  placement, mass and finger travel from the same specifications. No mesh, no third-party model file.

  Modified DH, T(i-1,i) = RotX(alpha) TransX(a) RotZ(q_i) TransZ(d): the body of joint i sits at
  (a, -d sin(alpha), d cos(alpha)), turned RotX(alpha), in the body of joint i - 1; each joint turns about its
  body's z axis.

  Ours, not Franka's (say so when comparing):
  - Finger joints measure closing travel: 0 is open (0.08 m between the pads, Franka's 0.04 m per finger),
    0.04 is closed. coopmanip's grippers close toward positive q and squeeze with a positive force.
  - The two fingers are coupled as in the real hand (one drive, mirrored fingers) by a joint equality;
    coopmanip applies the grip force to each finger.
  - The finger pads: 0.02 x 0.03 m rubber-like boxes at the tool point (Franka does not publish its fingertip
    geometry); friction and contact softness as the PUMA's pads.
  - Armature 0.1 kg m^2 on the arm joints: a stand-in for the reflected rotor inertia Franka does not publish.
  The motors carry the joint torque limits (87 N m joints 1-4, 12 N m joints 5-7) and the hand's continuous
  grasp force (70 N per finger) as force ranges: what coopmanip reads as the arm's torque limits. coopmanip
  applies its torques directly; the motors stay at zero. The custom numeric `velocity_limits` holds the arm
  joints' speed limits (rad/s), read by coopmanip's safety monitor.
  Capsules collide with other arms' capsules only (contype/conaffinity 2), never with the object or floor; the
  pads are the only geoms that touch the object.
-->
<mujoco model="panda">
  <!-- eulerseq as the PUMA's (this file uses quaternions only): one composed world has one compiler. -->
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <option timestep="0.001" gravity="0 0 -9.8"/>
  <custom>
    <numeric name="velocity_limits" data="2.175 2.175 2.175 2.175 2.61 2.61 2.61"/>
  </custom>
  <worldbody>
    <!-- link0: the base, fixed to the mount frame (visual only). -->
    <geom name="link0_visual" type="cylinder" fromto="0 0 0 0 0 0.14" size="0.075" contype="0" conaffinity="0" group="1" rgba="0.92 0.92 0.92 1"/>
    <body name="link1" pos="0 0 0.333">
      <joint name="joint1" type="hinge" axis="0 0 1" range="-2.8973 2.8973" armature="0.1"/>
      <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684" fullinertia="0.70337 0.70661 0.009117 -1.39e-4 6.772e-3 1.9169e-2"/>
      <geom name="link1_capsule" type="capsule" fromto="0 0 -0.333 0 0 -0.05" size="0.06" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
      <body name="link2" quat="0.7071067811865476 -0.7071067811865476 0 0">
        <joint name="joint2" type="hinge" axis="0 0 1" range="-1.7628 1.7628" armature="0.1"/>
        <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926" fullinertia="7.962e-3 2.811e-2 2.5995e-2 -3.925e-3 1.0254e-2 7.04e-4"/>
        <geom name="link2_capsule" type="capsule" fromto="0 0 -0.06 0 0 0.06" size="0.06" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
        <body name="link3" pos="0 -0.316 0" quat="0.7071067811865476 0.7071067811865476 0 0">
          <joint name="joint3" type="hinge" axis="0 0 1" range="-2.8973 2.8973" armature="0.1"/>
          <inertial pos="0.027518 0.039252 -0.066502" mass="3.228604" fullinertia="3.7242e-2 3.6155e-2 1.083e-2 -4.761e-3 -1.1396e-2 -1.2805e-2"/>
          <geom name="link3_capsule" type="capsule" fromto="0 0 -0.22 0 0 -0.07" size="0.06" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
          <body name="link4" pos="0.0825 0 0" quat="0.7071067811865476 0.7071067811865476 0 0">
            <joint name="joint4" type="hinge" axis="0 0 1" range="-3.0718 -0.0698" armature="0.1"/>
            <inertial pos="-0.05317 0.104419 0.027454" mass="3.587895" fullinertia="2.5853e-2 1.9552e-2 2.8323e-2 7.796e-3 -1.332e-3 8.641e-3"/>
            <geom name="link4_capsule" type="capsule" fromto="0 0 -0.06 0 0 0.06" size="0.06" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
            <body name="link5" pos="-0.0825 0.384 0" quat="0.7071067811865476 -0.7071067811865476 0 0">
              <joint name="joint5" type="hinge" axis="0 0 1" range="-2.8973 2.8973" armature="0.1"/>
              <inertial pos="-0.011953 0.041065 -0.038437" mass="1.225946" fullinertia="3.5549e-2 2.9474e-2 8.627e-3 -2.117e-3 -4.037e-3 2.29e-4"/>
              <geom name="link5_capsule" type="capsule" fromto="0 0 -0.31 0 0 -0.21" size="0.06" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
              <geom name="link5_forearm" type="capsule" fromto="0 0.08 -0.2 0 0.08 -0.06" size="0.025" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
              <body name="link6" quat="0.7071067811865476 0.7071067811865476 0 0">
                <joint name="joint6" type="hinge" axis="0 0 1" range="-0.0175 3.7525" armature="0.1"/>
                <inertial pos="0.060149 -0.014117 -0.010517" mass="1.666555" fullinertia="1.964e-3 4.354e-3 5.433e-3 1.09e-4 -1.158e-3 3.41e-4"/>
                <geom name="link6_capsule" type="capsule" fromto="0 0 -0.07 0 0 0.01" size="0.05" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
                <body name="link7" pos="0.088 0 0" quat="0.7071067811865476 0.7071067811865476 0 0">
                  <joint name="joint7" type="hinge" axis="0 0 1" range="-2.8973 2.8973" armature="0.1"/>
                  <inertial pos="0.010517 -0.004252 0.061597" mass="0.735522" fullinertia="1.2516e-2 1.0027e-2 4.815e-3 -4.28e-4 -1.196e-3 -7.41e-4"/>
                  <geom name="link7_capsule" type="capsule" fromto="0 0 -0.06 0 0 0.08" size="0.04" contype="2" conaffinity="2" group="1" rgba="0.25 0.25 0.27 1"/>
                  <geom name="link7_knob" type="capsule" fromto="0.038890873 0.038890873 0.082 0.045961941 0.045961941 0.082" size="0.03" contype="2" conaffinity="2" group="1" rgba="0.25 0.25 0.27 1"/>
                  <!-- The hand on the flange (0.107 m along link 7's z), turned -pi/4 about z: the end effector (Franka's hand). -->
                  <body name="end_effector" pos="0 0 0.107" quat="0.9238795325112867 0 0 -0.3826834323650898">
                    <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                    <!-- Wrist force/torque sensing: the wrench link 7 applies to the hand, at the flange. -->
                    <site name="wrist_ft" pos="0 0 0" size="0.01" group="3"/>
                    <!-- The grasp frame at the tool point, midway between the pads: x along the approach (hand z),
                         z along the squeeze (hand -y), as the PUMA's. -->
                    <site name="grasp" pos="0 0 0.1034" quat="0.5 0.5 -0.5 0.5" size="0.01" group="3"/>
                    <geom name="hand_capsule" type="capsule" fromto="0 -0.05 0.04 0 0.05 0.04" size="0.04" contype="2" conaffinity="2" group="1" rgba="0.92 0.92 0.92 1"/>
                    <geom name="hand_tip_capsule" type="capsule" fromto="0 -0.05 0.1 0 0.05 0.1" size="0.02" contype="0" conaffinity="0" group="3" rgba="0.92 0.92 0.92 0.3"/>
                    <body name="finger_left" pos="0 0 0.0584">
                      <joint name="gripper" type="slide" axis="0 -1 0" range="0 0.04" damping="10"/>
                      <inertial pos="0 0.046 0.025" mass="0.015" diaginertia="2e-6 2e-6 1e-6"/>
                      <geom name="finger_left_visual" type="box" pos="0 0.048 0.022" size="0.01 0.004 0.022" contype="0" conaffinity="0" group="1" rgba="0.25 0.25 0.27 1"/>
                      <geom name="finger_left_pad" type="box" pos="0 0.044 0.045" size="0.01 0.004 0.015" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                    </body>
                    <body name="finger_right" pos="0 0 0.0584">
                      <joint name="gripper_mirror" type="slide" axis="0 1 0" range="0 0.04" damping="10"/>
                      <inertial pos="0 -0.046 0.025" mass="0.015" diaginertia="2e-6 2e-6 1e-6"/>
                      <geom name="finger_right_visual" type="box" pos="0 -0.048 0.022" size="0.01 0.004 0.022" contype="0" conaffinity="0" group="1" rgba="0.25 0.25 0.27 1"/>
                      <geom name="finger_right_pad" type="box" pos="0 -0.044 0.045" size="0.01 0.004 0.015" solref="0.008 1" solimp="0.99 0.999 0.001" friction="0.5 0.005 0.0001" condim="3" group="0" rgba="0.2 0.2 0.22 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <!-- The real hand drives both fingers together: the right finger mirrors the left. -->
    <joint name="finger_coupling" joint1="gripper_mirror" joint2="gripper" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <motor name="joint1_motor" joint="joint1" forcerange="-87 87"/>
    <motor name="joint2_motor" joint="joint2" forcerange="-87 87"/>
    <motor name="joint3_motor" joint="joint3" forcerange="-87 87"/>
    <motor name="joint4_motor" joint="joint4" forcerange="-87 87"/>
    <motor name="joint5_motor" joint="joint5" forcerange="-12 12"/>
    <motor name="joint6_motor" joint="joint6" forcerange="-12 12"/>
    <motor name="joint7_motor" joint="joint7" forcerange="-12 12"/>
    <motor name="gripper_motor" joint="gripper" forcerange="-70 70"/>
    <motor name="gripper_mirror_motor" joint="gripper_mirror" forcerange="-70 70"/>
  </actuator>
  <sensor>
    <force name="wrist_force" site="wrist_ft"/>
    <torque name="wrist_torque" site="wrist_ft"/>
  </sensor>
</mujoco>
