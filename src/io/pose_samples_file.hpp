#pragma once

// A pose path from a CSV file: a header naming the columns t, x, y, z, qw, qx, qy, qz (any order; other
// columns ignored), then one pose of the object frame per line: time (s), position (m, world) and
// orientation (a quaternion, normalised on reading).

#include <string>
#include <vector>

#include "coopmanip/control/pose_path.hpp"

namespace coopmanip::io {

/// Reads `path`. Throws InputError naming `field` (and the file's line) for a file that cannot be read, a
/// missing column, a value that is not a finite number, a zero quaternion, fewer than two samples, or times
/// that do not increase.
std::vector<control::PoseSample> readPoseSamples(const std::string& path, const std::string& field);

}  // namespace coopmanip::io
