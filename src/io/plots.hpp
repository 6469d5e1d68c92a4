#pragma once

// PNG plots of a run, drawn by gnuplot from the run's log (log.csv, or log.h5 written out as CSV first): object position against desired, tension
// commanded against measured, internal moments, each arm's joint torques, each grasp's friction use.

#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/run_log.hpp"

namespace coopmanip::io {

/// Thrown when plots cannot be drawn (no gnuplot, no log); what() says what to do.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// gnuplot commands that mark, on every plot after them, each change of the log's mode and phase columns
/// (named) and each safety event of a run's summary.json (its `safety_events`; anything else is ignored).
std::string eventMarks(const LogTable& table, const nlohmann::json& summary);

/// Writes the plots into `run_dir` from its log (the signals it has), each `width` x `height` pixels, titled after
/// `scenario`. Returns the paths written. Throws PlotError.
std::vector<std::string> writePlots(const std::string& run_dir, const std::string& scenario, int width,
                                    int height);

}  // namespace coopmanip::io

namespace coopmanip::io {

/// Writes a study's plots into `study_dir/plots/` from its results.csv: per figure, one PNG with a panel per
/// numeric parameter (the figure of every case that ran against that parameter's value). Figures that are the
/// same in every case, and parameters that are not numbers, are left out. Returns the paths written. Throws
/// PlotError.
std::vector<std::string> writeStudyPlots(const std::string& study_dir, int width, int height);

}  // namespace coopmanip::io
