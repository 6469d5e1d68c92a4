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

}  // namespace coopmanip::model::detail
