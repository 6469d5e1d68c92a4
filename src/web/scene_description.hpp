#pragma once

// The scene as the page draws it: every visible geom of the MuJoCo model (type, size, colour, body and pose
// in the body), the bodies' names, the model's cameras and the grasps' friction cones. Sent once per page; frames then carry body poses
// only.

#include <mujoco/mujoco.h>

#include <nlohmann/json.hpp>

#include "coopmanip/sim/closed_loop.hpp"

namespace coopmanip::web {

/// Geoms of groups 0 to 2 (MuJoCo's viewer shows those by default); planes of size 0 are drawn 5 m wide.
nlohmann::json sceneDescription(const mjModel* m);

/// sceneDescription() with, per grasp, what the page draws its pads' friction cones from (`grasps`: the
/// gripper's closing axis in its grasp frame, `closing_axis`, and the friction coefficient the controller
/// believes, `mu`; `pads` false for a grasp without pads, which has no cone).
nlohmann::json sceneDescription(const sim::LoopModel& model);

}  // namespace coopmanip::web
