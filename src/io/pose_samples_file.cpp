#include "io/pose_samples_file.hpp"

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/input_error.hpp"

namespace coopmanip::io {

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) {
    const auto first = cell.find_first_not_of(" \t\r");
    const auto last = cell.find_last_not_of(" \t\r");
    cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
  }
  return cells;
}

}  // namespace

std::vector<control::PoseSample> readPoseSamples(const std::string& path, const std::string& field) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, field, "cannot read the file");
  constexpr std::array<const char*, 8> kColumns{"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
  std::string line;
  int line_no = 0;
  while (std::getline(in, line) && line.find_first_not_of(" \t\r") == std::string::npos) ++line_no;
  ++line_no;
  const std::vector<std::string> header = splitCsv(line);
  std::array<std::size_t, 8> column{};
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    std::size_t k = 0;
    while (k < header.size() && header[k] != kColumns[c]) ++k;
    if (k == header.size())
      throw InputError(path, line_no, field,
                       std::string("expected a header with the columns t, x, y, z, qw, qx, qy, qz; no column '") +
                           kColumns[c] + "'");
    column[c] = k;
  }
  std::vector<control::PoseSample> samples;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = splitCsv(line);
    std::array<double, 8> v{};
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      const std::string cell = column[c] < cells.size() ? cells[column[c]] : "";
      char* end = nullptr;
      v[c] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v[c]))
        throw InputError(path, line_no, field,
                         std::string("column ") + kColumns[c] + ": expected a number, got '" + cell + "'");
    }
    const Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
    if (q.norm() < 1e-9)
      throw InputError(path, line_no, field, "expected a quaternion qw, qx, qy, qz of nonzero length, got 0");
    if (!samples.empty() && !(v[0] > samples.back().t))
      throw InputError(path, line_no, field, "column t: times must increase (" + cells[column[0]] + " s)");
    samples.push_back({v[0], Eigen::Vector3d(v[1], v[2], v[3]), q.normalized()});
  }
  if (samples.size() < 2) throw InputError(path, line_no, field, "expected at least two samples after the header");
  return samples;
}

}  // namespace coopmanip::io
