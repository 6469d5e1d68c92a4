#pragma once

// Wrist force/torque sensing (theory.md, "Sensed internal forces"). A sensor between an arm's last link and
// its hand measures the wrench the arm applies to the hand. The hand's own weight and motion take part of it;
// what is left is what the hand applies to the object. For the hand's bodies b (mass m_b, COM c_b, inertia
// I_b, world) moving with the object (acceleration a_b of its COM, angular acceleration alpha, angular
// velocity w), Newton-Euler for the hand gives, about the sensor point s:
//   f = f_s + sum_b m_b (g - a_b)
//   m_s = n_s + sum_b [ (c_b - s) x m_b (g - a_b) - I_b alpha - w x I_b w ]
// and the grasp wrench about the grasp point p is [f; m_s + (s - p) x f].

#include <Eigen/Core>

#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::control {

/// One wrist sensor's reading: what the arm applies to the hand, in the sensor site's axes, about its origin
/// (MuJoCo's force and torque sensors at the site).
struct WristReading {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // N
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // N m
};

/// The object's motion the hand shares: at the object point p_W (world), its acceleration [a; alpha] and its
/// angular velocity w (world).
struct HandMotion {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  model::Vector6 acceleration = model::Vector6::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
};

/// The wrench the hand of arm `robot` (its model updated to the measured joints) applies to the object, [f;
/// m] in world axes about the world point p_WG, from its wrist reading, gravity g_W (world) and the motion it
/// shares. The arm must have a wrist site (robot.wristSite() >= 0). Allocates nothing.
model::Vector6 sensedGraspWrench(const model::RobotModel& robot, const model::RobotData& data,
                                 const WristReading& reading, const Eigen::Vector3d& g_W,
                                 const HandMotion& motion, const Eigen::Vector3d& p_WG);

}  // namespace coopmanip::control
