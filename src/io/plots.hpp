#pragma once

// PNG plots of a run, drawn by gnuplot from the run's log.csv: object position against desired, tension
// commanded against measured, internal moments, each arm's joint torques, each grasp's friction use.

#include <stdexcept>
#include <string>
#include <vector>

namespace coopmanip::io {

/// Thrown when plots cannot be drawn (no gnuplot, no log); what() says what to do.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes the plots into `run_dir` from `run_dir/log.csv`, each `width` x `height` pixels, titled after
/// `scenario`. Returns the paths written. Throws PlotError.
std::vector<std::string> writePlots(const std::string& run_dir, const std::string& scenario, int width,
                                    int height);

}  // namespace coopmanip::io
