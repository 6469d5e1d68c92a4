#pragma once

// The PUMA 560 with its prismatic gripper as a URDF, written from the reference setup's published tables
// (docs/models.md, ../shared/design/seed-facts.md): joint origins (xyz, rpy), axes, link masses, COMs and
// inertias (the lower arm's izz 0.0785 as in models/puma560_gripper.xml, the table's violating A + B >= C),
// effort limits; the gripper's range as the MJCF's. No armature: a URDF has none.

#include <string>

namespace coopmanip::test {

inline std::string pumaUrdf(bool with_inertials = true) {
  const auto link = [&](const char* name, double m, const char* com, double ixx, double iyy, double izz) {
    std::string l = std::string("  <link name=\"") + name + "\">\n";
    if (with_inertials)
      l += std::string("    <inertial><origin xyz=\"") + com + "\" rpy=\"0 0 0\"/><mass value=\"" + std::to_string(m) +
           "\"/><inertia ixx=\"" + std::to_string(ixx) + "\" iyy=\"" + std::to_string(iyy) + "\" izz=\"" +
           std::to_string(izz) + "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>\n";
    return l + "  </link>\n";
  };
  const auto joint = [](const char* name, const char* type, const char* parent, const char* child, const char* xyz,
                        const char* rpy, const char* axis, double effort, const char* range = nullptr) {
    std::string j = std::string("  <joint name=\"") + name + "\" type=\"" + type + "\">\n    <parent link=\"" + parent +
                    "\"/><child link=\"" + child + "\"/>\n    <origin xyz=\"" + xyz + "\" rpy=\"" + rpy +
                    "\"/><axis xyz=\"" + axis + "\"/>\n    <limit effort=\"" + std::to_string(effort) +
                    "\" velocity=\"3.0\"" + (range ? std::string(" ") + range : std::string()) + "/>\n  </joint>\n";
    return j;
  };
  std::string u = "<?xml version=\"1.0\"?>\n<robot name=\"puma560_gripper\">\n  <link name=\"ground\"/>\n";
  u += link("base", 34.4, "0 0 0", 0.18, 0.18, 0.35);
  u += link("upper_arm", 17.4, "0.068 0.006 -0.016", 0.130, 0.524, 0.539);
  u += link("lower_arm", 6.04, "0 -0.143 0.014", 0.066, 0.0125, 0.0785);
  u += link("wrist_hand", 0.82, "0 0 -0.019", 0.0018, 0.0018, 0.0013);
  u += link("wrist_finger", 0.34, "0 0 0", 0.0003, 0.0003, 0.0004);
  u += link("end_effector", 0.09, "0 0 0.032", 1.5e-4, 1.5e-4, 4e-5);
  u += link("gripper_finger", 0.04, "0 0 0", 1.5e-5, 1.5e-5, 4e-6);
  u += joint("shoulder_yaw", "continuous", "ground", "base", "0 0 0.66", "0 0 0", "0 0 1", 97.6);
  u += joint("shoulder_pitch", "continuous", "base", "upper_arm", "0 0.2435 0", "-1.5707963267948966 0 0", "0 0 1", 186.4);
  u += joint("elbow", "continuous", "upper_arm", "lower_arm", "0.4318 0 -0.0934", "0 0 0", "0 0 1", 89.4);
  u += joint("wrist_roll1", "continuous", "lower_arm", "wrist_hand", "-0.0203 -0.4331 0", "1.5707963267948966 0 0", "0 0 1", 24.2);
  u += joint("wrist_pitch", "continuous", "wrist_hand", "wrist_finger", "0 0 0", "0 1.5707963267948966 -3.141592653589793", "0 0 1", 20.1);
  u += joint("wrist_roll2", "continuous", "wrist_finger", "end_effector", "-0.07 0 0", "1.5707963267948966 0 0", "1 0 0", 21.3);
  u += joint("gripper", "prismatic", "end_effector", "gripper_finger", "0 0 0", "0 0 0", "0 0 1", 21.3,
             "lower=\"-0.005\" upper=\"0.068\"");
  return u + "</robot>\n";
}

}  // namespace coopmanip::test
