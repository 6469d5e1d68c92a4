#pragma once

// The world's cameras framed on the cell: `front`, `top` and `three_quarter`, each looking at the object's
// centre from far enough that every geom of the cell at its initial pose is in view, and, where a direction
// without one exists, with no arm between the camera and the object. The live page offers them as presets and
// `coopmanip run --record --camera NAME` films through them (three_quarter by default).

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace coopmanip::sim {

/// A camera fixed in the world: MuJoCo's convention, looking along its -z with y up.
struct CameraView {
  std::string name;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat = Eigen::Quaterniond::Identity();
  double fovy = 45.0;  // deg, vertical
};

/// The cameras the cell is framed by, in the order the page offers them.
inline constexpr const char* kCellCameras[] = {"front", "three_quarter", "top"};

/// Frames the cell's cameras for the state in `d` (its kinematics computed): the bodies' geoms but the
/// ground's bound the cell; `object_body` is looked at. Each view tries azimuths every 15 deg around its
/// nominal direction (front: from +x, 12 deg up; three_quarter: from (+x, +y), 30 deg up; top: 70 deg up) and
/// keeps the one that hides least of the object (rays to its geoms' centres and inner box corners), each
/// step away from the nominal counted as 3 % of the object hidden.
std::vector<CameraView> frameCellCameras(const mjModel* m, const mjData* d, int object_body, int ground_geom);

/// Puts each view on the world camera of its name, if the model has one (fixed, on the world body).
void applyCameras(mjModel* m, const std::vector<CameraView>& views);

/// The cell's cameras as the model holds them (those of kCellCameras it has), for a scene's export.
std::vector<CameraView> cellCameras(const mjModel* m);

}  // namespace coopmanip::sim
