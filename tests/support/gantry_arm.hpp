#pragma once

// The synthetic gantry arm of tests/support/gantry_cell.hpp as MJCF text: a 6-DOF arm (three slides, then a
// yaw-pitch-roll wrist), no gripper, its end effector 0.45 m out and 0.4 m up from its base at rest.

namespace coopmanip::test {

inline constexpr const char* kGantryArm = R"(<mujoco model="gantry">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <default>
    <joint damping="2" armature="0.05"/>
    <geom contype="0" conaffinity="0" rgba="0.6 0.6 0.65 1"/>
  </default>
  <worldbody>
    <geom type="cylinder" fromto="0 0 0 0 0 0.4" size="0.03"/>
    <body name="carriage_x">
      <joint name="x" type="slide" axis="1 0 0" range="-0.4 0.4"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
      <body name="carriage_y">
        <joint name="y" type="slide" axis="0 1 0" range="-0.4 0.4"/>
        <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
        <body name="carriage_z" pos="0 0 0.4">
          <joint name="z" type="slide" axis="0 0 1" range="-0.3 0.3"/>
          <inertial pos="0.2 0 0" mass="0.8" diaginertia="0.005 0.02 0.02"/>
          <geom type="capsule" fromto="0 0 0 0.45 0 0" size="0.02"/>
          <body name="wrist_yaw" pos="0.45 0 0">
            <joint name="yaw" axis="0 0 1"/>
            <inertial pos="0 0 0" mass="0.2" diaginertia="0.0002 0.0002 0.0002"/>
            <body name="wrist_pitch">
              <joint name="pitch" axis="0 1 0"/>
              <inertial pos="0 0 0" mass="0.2" diaginertia="0.0002 0.0002 0.0002"/>
              <body name="end_effector">
                <joint name="roll" axis="1 0 0"/>
                <inertial pos="0 0 0" mass="0.2" diaginertia="0.0002 0.0002 0.0002"/>
                <geom type="box" size="0.02 0.02 0.02" contype="1" conaffinity="1"/>
                <site name="grasp"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
)";

}  // namespace coopmanip::test
