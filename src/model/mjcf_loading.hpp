#pragma once

// Loading MJCF text that is not a file on disk (a scene with its includes expanded, an arm without its
// geoms): shared by model/ and sim/, private to the library.

#include <optional>
#include <string>

#include "coopmanip/model/robot_model.hpp"

namespace coopmanip::model::detail {

/// The whole file, or nothing if it cannot be read.
std::optional<std::string> readText(const std::string& path);

/// Compiles MJCF text through MuJoCo's virtual file system under `name` (a path: relative assets resolve
/// against its folder). Returns null and fills `error` on failure.
MjModelPtr loadMjcfText(const std::string& name, const std::string& xml, std::string& error);

/// An arm's `xml` sized for what its models run: the kinematics, the inertia and the bias forces, never a
/// contact or a constraint. MuJoCo's defaults size every mjData for 1000 constraint rows: 3.3 MB of
/// constraint arrays per arm data, and in the data MuJoCo's compiler makes to finish each model a 40 MB
/// stack, all cleared (what loading a cell of two arms paid four times, and every study case with it).
/// 10 rows and a stack of 1000 + 100 nv^2 mjtNums for the largest arm. A file's own <size> comes later
/// and wins.
std::string withKinematicsSizes(const std::string& xml);

}  // namespace coopmanip::model::detail
