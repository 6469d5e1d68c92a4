#pragma once

// The scene as the page draws it: every visible geom of the MuJoCo model (type, size, colour, body and pose
// in the body), the bodies' names and the model's cameras. Sent once per page; frames then carry body poses
// only.

#include <mujoco/mujoco.h>

#include <nlohmann/json.hpp>

namespace coopmanip::web {

/// Geoms of groups 0 to 2 (MuJoCo's viewer shows those by default); planes of size 0 are drawn 5 m wide.
nlohmann::json sceneDescription(const mjModel* m);

}  // namespace coopmanip::web
