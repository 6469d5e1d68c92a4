#pragma once

// The signals of a run, described once from its cell: each a name, a unit, what it belongs to (the run, an
// arm, a grasp, a member of the virtual linkage) and its columns. log.csv's header and rows come from it;
// consumers find a signal by name, never by position.
//
// Column names (log.csv): t, mode, obj_x ... obj_qz, des_x ... des_z, des_qw ... des_qz; per grasp i = 1 ... N: g{i}_x ...
// g{i}_z, f{i}_x ... f{i}_z, m{i}_x ... m{i}_z (world, about the grasp point); tension_cmd, tension_meas for
// two arms, tension_cmd_{k}, tension_meas_{k} for member k = 1 ... 3N - 6 otherwise; moment_cmd_{k},
// moment_meas_{k} for k = 1 ... 5 (two arms) or 3N; per arm i and joint j of that arm: tau{i}_{j}, q{i}_{j};
// friction_use_{i}, grip_{i}; tension_sensed(_{k}), moment_sensed_{k}; stuck_{i}. Each signal says how its
// values are written (numbers, or the mode's name) and what to call each column in a plot.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"

namespace coopmanip::io {

struct Signal {
  enum class Scope { kRun, kArm, kGrasp, kMember };
  // kMode: control::modeName of the value; kPhase: control::taskPhaseName; kFlag: 0 or 1.
  enum class Format { kNumber, kMode, kFlag, kPhase };

  std::string name;  // "object.position", "arm.torque", "member.tension_measured", ...
  std::string unit;  // "m", "N", "N m", "rad or m", ""
  Scope scope = Scope::kRun;
  int index = -1;                    // the arm, grasp or member (0-based); -1 for the run's own
  std::size_t offset = 0;            // its first column in a row
  std::vector<std::string> columns;  // log.csv's names of its columns
  Format format = Format::kNumber;
  std::vector<std::string> labels;  // per column, what a plot calls it ("x", "joint 3", "twist", "left-right")
  std::string description;          // one sentence: what it is, in which frame (signalDescription)
};

/// What the signal of that name is ("the object frame's position, world"); empty for a name coopmanip does
/// not write.
std::string signalDescription(const std::string& name);

class SignalSchema {
 public:
  using Member = std::array<int, 2>;  // the member's two grasps, 0-based, first < second

  /// The schema of a cell: its arms' names and joint counts, its members (in column order) and its number of
  /// internal moments; a pick and place's cell (`task`) adds its phase, the arms' load share and the
  /// supports' force on the object after them.
  SignalSchema(std::vector<std::string> arm_names, const std::vector<int>& arm_joints,
               std::vector<Member> members, int internal_moments, bool task = false);
  /// The schema of the loop's cell (its members are the loop's: sim::LoopData::sensing's).
  static SignalSchema of(const sim::LoopModel& model);
  /// A log's header read back into the schema that wrote it: the arms, their joints, the members and the
  /// internal moments counted from the column names. `arm_names` and `members` (from summary.json) name
  /// them; missing, "arm 1", ... and members numbered in order. A log of an older version lacks some
  /// signals: the schema has those the header has. Throws std::invalid_argument when it is no run's log.
  static SignalSchema fromHeader(const std::vector<std::string>& columns, std::vector<std::string> arm_names = {},
                                 std::vector<Member> members = {});

  const std::vector<Signal>& signals() const { return signals_; }
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t width() const { return columns_.size(); }
  const std::vector<std::string>& armNames() const { return arm_names_; }
  int members() const { return static_cast<int>(member_pairs_.size()); }
  const std::vector<Member>& memberPairs() const { return member_pairs_; }

  /// The signal of that name (and arm, grasp or member index), or null.
  const Signal* find(const std::string& name, int index = -1) const;
  /// The column of that log name, or -1.
  int column(const std::string& name) const;

  /// Writes one cycle's values into row[0 .. width()), in column order. Allocates nothing. Only for a cell's
  /// whole schema (not a selection: throws std::logic_error).
  void fill(const sim::Sample& sample, double* row) const;

  /// The signals of these names (every index of each), in this schema's order, with their columns numbered
  /// anew from 0; `source`, if given, gets each selected column's column in this schema. Throws
  /// std::invalid_argument for a name the schema does not have.
  SignalSchema select(const std::vector<std::string>& names, std::vector<int>* source = nullptr) const;
  /// These columns (ascending) of this schema: each signal with those of its columns chosen, numbered anew.
  SignalSchema selectColumns(const std::vector<int>& columns) const;

 private:
  void add(std::string name, std::string unit, Signal::Scope scope, int index, std::vector<std::string> columns,
           std::vector<std::string> labels = {}, Signal::Format format = Signal::Format::kNumber);

  SignalSchema() = default;
  void addMemberSignal(const std::string& name, const std::string& prefix);
  std::vector<std::string> armLabels(int arm, const std::vector<std::string>& what) const;
  std::vector<std::string> momentLabels() const;

  std::vector<std::string> arm_names_;
  std::vector<int> arm_joints_;
  std::vector<Member> member_pairs_;
  int moments_ = 0;
  bool task_ = false;
  bool selection_ = false;
  std::vector<Signal> signals_;
  std::vector<std::string> columns_;
};

}  // namespace coopmanip::io
