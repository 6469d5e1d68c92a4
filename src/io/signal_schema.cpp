#include "io/signal_schema.hpp"

#include <algorithm>
#include <stdexcept>

namespace coopmanip::io {

namespace {

std::vector<std::string> xyz(const std::string& prefix) {
  return {prefix + "_x", prefix + "_y", prefix + "_z"};
}

std::vector<std::string> numbered(const std::string& prefix, int count, const char* separator = "_") {
  std::vector<std::string> out;
  for (int k = 1; k <= count; ++k) out.push_back(prefix + separator + std::to_string(k));
  return out;
}

}  // namespace

std::string signalDescription(const std::string& name) {
  static const std::vector<std::pair<std::string, std::string>> table = {
      {"time", "sim time at the start of the control cycle"},
      {"mode", "the controller's mode (stabilising, cooperative, safe; independent: each arm on its own)"},
      {"object.position", "the object frame's origin (its centre of mass), world, measured"},
      {"object.orientation", "the object frame's orientation as a unit quaternion [w, x, y, z], world, measured"},
      {"object.desired_position", "the trajectory's object position this cycle, world"},
      {"object.desired_orientation", "the trajectory's object orientation (quaternion [w, x, y, z]), world"},
      {"grasp.position", "the grasp point (the arm's grasp site) from the simulated arm, world"},
      {"grasp.force", "the force the hand applies to the object at its grasp point, world, from the contacts"},
      {"grasp.moment", "the moment the hand applies to the object about its grasp point, world"},
      {"member.tension_commanded", "the virtual linkage member's tension asked this cycle (negative: compression)"},
      {"member.tension_measured", "the member's tension the measured grasp wrenches make (negative: compression)"},
      {"internal_moments.commanded", "the internal moments asked this cycle"},
      {"internal_moments.measured", "the internal moments the measured grasp wrenches make"},
      {"arm.torque", "the torque (force, for a slide) sent to each joint of the arm this cycle"},
      {"arm.position", "each joint's measured position"},
      {"grasp.friction_use", "the grasp's tangential force over mu times its normal force (1: sliding)"},
      {"grasp.grip_force", "the grip force commanded on the arm's gripper this cycle"},
      {"member.tension_sensed", "the member's tension the controller's wrist sensors make of the grasp"},
      {"internal_moments.sensed", "the internal moments the controller's wrist sensors make of the grasp"},
      {"grasp.stuck", "1 while the friction grasp holds by static friction (the stick engaged), else 0"},
      {"object.push_force", "the push on the object from outside the cell (scripted, the page's or Redis'), world, "
                            "at its COM: a disturbance the controller does not measure"},
      {"task.phase", "the pick and place's phase (approach, grasp, load, lift, carry, place, unload, release, "
                     "retreat, done)"},
      {"task.load_share", "the arms' share of the object's weight the controller asked (the supports the rest)"},
      {"support.force", "the force the supports put on the object, world, from the simulator's contacts"},
  };
  for (const auto& [n, d] : table)
    if (n == name) return d;
  return "";
}

SignalSchema::SignalSchema(std::vector<std::string> arm_names, const std::vector<int>& arm_joints,
                           std::vector<Member> members, int internal_moments, bool task)
    : arm_names_(std::move(arm_names)),
      arm_joints_(arm_joints),
      member_pairs_(std::move(members)),
      moments_(internal_moments),
      task_(task) {
  using Scope = Signal::Scope;
  const int n = static_cast<int>(arm_names_.size());
  const std::vector<std::string> xyz_labels = {"x", "y", "z"};
  add("time", "s", Scope::kRun, -1, {"t"});
  add("mode", "", Scope::kRun, -1, {"mode"}, {"mode"}, Signal::Format::kMode);
  add("object.position", "m", Scope::kRun, -1, xyz("obj"), xyz_labels);
  add("object.orientation", "", Scope::kRun, -1, {"obj_qw", "obj_qx", "obj_qy", "obj_qz"}, {"w", "x", "y", "z"});
  add("object.desired_position", "m", Scope::kRun, -1, xyz("des"), {"x desired", "y desired", "z desired"});
  add("object.desired_orientation", "", Scope::kRun, -1, {"des_qw", "des_qx", "des_qy", "des_qz"},
      {"w desired", "x desired", "y desired", "z desired"});
  for (int i = 0; i < n; ++i)
    add("grasp.position", "m", Scope::kGrasp, i, xyz("g" + std::to_string(i + 1)), armLabels(i, xyz_labels));
  for (int i = 0; i < n; ++i) {
    const std::string g = std::to_string(i + 1);
    add("grasp.force", "N", Scope::kGrasp, i, xyz("f" + g), armLabels(i, xyz_labels));
    add("grasp.moment", "N m", Scope::kGrasp, i, xyz("m" + g), armLabels(i, xyz_labels));
  }
  addMemberSignal("member.tension_commanded", "tension_cmd");
  addMemberSignal("member.tension_measured", "tension_meas");
  const std::vector<std::string> moment_labels = momentLabels();
  add("internal_moments.commanded", "N m", Scope::kRun, -1, numbered("moment_cmd", moments_), moment_labels);
  add("internal_moments.measured", "N m", Scope::kRun, -1, numbered("moment_meas", moments_), moment_labels);
  for (int i = 0; i < n; ++i)
    add("arm.torque", "N m or N", Scope::kArm, i, numbered("tau" + std::to_string(i + 1), arm_joints_[i]),
        numbered("joint", arm_joints_[i], " "));
  for (int i = 0; i < n; ++i)
    add("arm.position", "rad or m", Scope::kArm, i, numbered("q" + std::to_string(i + 1), arm_joints_[i]),
        numbered("joint", arm_joints_[i], " "));
  for (int i = 0; i < n; ++i)
    add("grasp.friction_use", "", Scope::kGrasp, i, {"friction_use_" + std::to_string(i + 1)}, {arm_names_[i]});
  for (int i = 0; i < n; ++i)
    add("grasp.grip_force", "N", Scope::kGrasp, i, {"grip_" + std::to_string(i + 1)}, {arm_names_[i]});
  // What the controller's wrist sensors make of the tensions (0 before the cooperative phase, or unsensed).
  addMemberSignal("member.tension_sensed", "tension_sensed");
  add("internal_moments.sensed", "N m", Scope::kRun, -1, numbered("moment_sensed", moments_), moment_labels);
  // The stick: 1 while a friction grasp holds by static friction (its weld engaged), else 0.
  for (int i = 0; i < n; ++i)
    add("grasp.stuck", "", Scope::kGrasp, i, {"stuck_" + std::to_string(i + 1)}, {arm_names_[i]},
        Signal::Format::kFlag);
  add("object.push_force", "N", Scope::kRun, -1, xyz("push_f"), xyz_labels);
  if (!task_) return;
  add("task.phase", "", Scope::kRun, -1, {"phase"}, {"phase"}, Signal::Format::kPhase);
  add("task.load_share", "", Scope::kRun, -1, {"load_share"}, {"load share"});
  add("support.force", "N", Scope::kRun, -1, xyz("support_f"), xyz_labels);
}

// Two arms keep the reference scene's names: one member, no number.
void SignalSchema::addMemberSignal(const std::string& name, const std::string& prefix) {
  const int m = static_cast<int>(member_pairs_.size());
  for (int k = 0; k < m; ++k) {
    const Member& p = member_pairs_[k];
    const bool named = p[0] < static_cast<int>(arm_names_.size()) && p[1] < static_cast<int>(arm_names_.size());
    add(name, "N", Signal::Scope::kMember, k, {m == 1 ? prefix : prefix + "_" + std::to_string(k + 1)},
        {named ? arm_names_[p[0]] + "-" + arm_names_[p[1]] : "member " + std::to_string(k + 1)});
  }
}

std::vector<std::string> SignalSchema::armLabels(int arm, const std::vector<std::string>& what) const {
  std::vector<std::string> out;
  for (const std::string& w : what) out.push_back(arm_names_[arm] + " " + w);
  return out;
}

// Two grasps: the twist and the four bending moments; N: each grasp's moment, x y z.
std::vector<std::string> SignalSchema::momentLabels() const {
  if (arm_names_.size() == 2 && moments_ == 5) return {"twist", "bending y1", "bending z1", "bending y2", "bending z2"};
  std::vector<std::string> out;
  for (int k = 0; k < moments_; ++k) {
    const std::size_t arm = static_cast<std::size_t>(k / 3);
    out.push_back((arm < arm_names_.size() ? arm_names_[arm] : "grasp " + std::to_string(arm + 1)) + " " +
                  "xyz"[k % 3]);
  }
  return out;
}

SignalSchema SignalSchema::of(const sim::LoopModel& model) {
  std::vector<std::string> names;
  std::vector<int> joints;
  for (std::size_t i = 0; i < model.world.arms.size(); ++i) {
    names.push_back(model.world.arms[i].prefix);
    joints.push_back(static_cast<int>(model.world.arms[i].qpos.size()));
  }
  const int n = static_cast<int>(names.size());
  return SignalSchema(names, joints, sim::loopMembers(model), grasp::internalMomentCount(n),
                      model.controller.task.type == control::TaskType::kPickAndPlace);
}

namespace {

// The number in `c` between `prefix` and `suffix` ("tau12_3": prefix "tau", suffix "_3" gives 12), or 0.
int numberBetween(const std::string& c, const std::string& prefix, const std::string& suffix) {
  if (c.size() <= prefix.size() + suffix.size() || c.compare(0, prefix.size(), prefix) != 0 ||
      c.compare(c.size() - suffix.size(), suffix.size(), suffix) != 0)
    return 0;
  const std::string digits = c.substr(prefix.size(), c.size() - prefix.size() - suffix.size());
  if (digits.size() > 3 || !std::all_of(digits.begin(), digits.end(), [](char d) { return d >= '0' && d <= '9'; }))
    return 0;
  return std::stoi(digits);
}

// What a header says of its cell: arms, each arm's joints, members, internal moments (the largest numbers
// its columns carry; a log of chosen signals has some of them only).
struct HeaderCounts {
  int arms = 0, members = 0, moments = 0;
  std::vector<int> joints;
};

HeaderCounts countHeader(const std::vector<std::string>& columns) {
  HeaderCounts n;
  n.joints.assign(64, 0);
  for (const std::string& c : columns) {
    for (const char* p : {"g", "f", "m"})
      for (const char* axis : {"_x", "_y", "_z"}) n.arms = std::max(n.arms, numberBetween(c, p, axis));
    for (const char* p : {"friction_use_", "grip_", "stuck_"}) n.arms = std::max(n.arms, numberBetween(c, p, ""));
    for (const char* p : {"tau", "q"}) {
      const auto underscore = c.rfind('_');
      if (underscore == std::string::npos) continue;
      const int arm = numberBetween(c.substr(0, underscore), p, "");
      const int joint = numberBetween(c, c.substr(0, underscore + 1), "");
      if (arm > 0 && arm < 64 && joint > 0) {
        n.arms = std::max(n.arms, arm);
        n.joints[arm - 1] = std::max(n.joints[arm - 1], joint);
      }
    }
    for (const char* p : {"tension_cmd", "tension_meas", "tension_sensed"}) {
      if (c == p) n.members = std::max(n.members, 1);
      n.members = std::max(n.members, numberBetween(c, std::string(p) + "_", ""));
    }
    for (const char* p : {"moment_cmd_", "moment_meas_", "moment_sensed_"})
      n.moments = std::max(n.moments, numberBetween(c, p, ""));
  }
  n.joints.resize(std::min(n.arms, 64));
  return n;
}

}  // namespace

SignalSchema SignalSchema::fromHeader(const std::vector<std::string>& columns, std::vector<std::string> arm_names,
                                      std::vector<Member> members) {
  if (columns.empty() || columns[0] != "t")
    throw std::invalid_argument("not a coopmanip run's log: its header does not start with t");
  HeaderCounts n = countHeader(columns);
  const int arms = std::max(n.arms, static_cast<int>(arm_names.size()));
  n.joints.resize(arms, 0);
  if (static_cast<int>(arm_names.size()) != arms) {
    arm_names.clear();
    for (int i = 1; i <= arms; ++i) arm_names.push_back("arm " + std::to_string(i));
  }
  if (static_cast<int>(members.size()) != n.members) {
    members.clear();
    for (int k = 0; k < n.members; ++k) members.push_back({arms, arms});  // unknown pairs: labelled by number
  }
  const bool task = std::find(columns.begin(), columns.end(), "phase") != columns.end();
  const SignalSchema whole(std::move(arm_names), n.joints, std::move(members), n.moments, task);
  std::vector<int> present;
  for (const std::string& c : columns) {
    const int k = whole.column(c);
    if (k < 0) throw std::invalid_argument("a column coopmanip does not write: " + c);
    present.push_back(k);
  }
  std::sort(present.begin(), present.end());
  return whole.selectColumns(present);
}

void SignalSchema::add(std::string name, std::string unit, Signal::Scope scope, int index,
                       std::vector<std::string> columns, std::vector<std::string> labels, Signal::Format format) {
  if (labels.size() != columns.size()) labels = columns;
  std::string description = signalDescription(name);
  Signal s{std::move(name), std::move(unit), scope, index, columns_.size(), std::move(columns), format,
           std::move(labels), std::move(description)};
  columns_.insert(columns_.end(), s.columns.begin(), s.columns.end());
  signals_.push_back(std::move(s));
}

const Signal* SignalSchema::find(const std::string& name, int index) const {
  for (const Signal& s : signals_)
    if (s.name == name && s.index == index) return &s;
  return nullptr;
}

int SignalSchema::column(const std::string& name) const {
  const auto it = std::find(columns_.begin(), columns_.end(), name);
  return it == columns_.end() ? -1 : static_cast<int>(it - columns_.begin());
}

SignalSchema SignalSchema::select(const std::vector<std::string>& names, std::vector<int>* source) const {
  for (const std::string& name : names)
    if (std::none_of(signals_.begin(), signals_.end(), [&](const Signal& s) { return s.name == name; }))
      throw std::invalid_argument("no signal named " + name);
  std::vector<int> columns;
  for (const Signal& s : signals_)
    if (std::find(names.begin(), names.end(), s.name) != names.end())
      for (std::size_t c = 0; c < s.columns.size(); ++c) columns.push_back(static_cast<int>(s.offset + c));
  if (source) *source = columns;
  return selectColumns(columns);
}

SignalSchema SignalSchema::selectColumns(const std::vector<int>& columns) const {
  SignalSchema out;
  out.arm_names_ = arm_names_;
  out.arm_joints_ = arm_joints_;
  out.member_pairs_ = member_pairs_;
  out.moments_ = moments_;
  out.task_ = task_;
  out.selection_ = true;
  for (const Signal& s : signals_) {
    std::vector<std::string> names, labels;
    for (std::size_t c = 0; c < s.columns.size(); ++c)
      if (std::binary_search(columns.begin(), columns.end(), static_cast<int>(s.offset + c))) {
        names.push_back(s.columns[c]);
        labels.push_back(s.labels[c]);
      }
    if (!names.empty()) out.add(s.name, s.unit, s.scope, s.index, std::move(names), std::move(labels), s.format);
  }
  return out;
}

// In the order of the constructor's add() calls.
void SignalSchema::fill(const sim::Sample& s, double* row) const {
  if (selection_) throw std::logic_error("SignalSchema::fill on a selection of signals");
  const int n = static_cast<int>(arm_names_.size());
  double* v = row;
  *v++ = s.t;
  *v++ = static_cast<double>(s.mode);
  for (int a = 0; a < 3; ++a) *v++ = s.object.p_WC[a];
  *v++ = s.object.q_WO.w();
  *v++ = s.object.q_WO.x();
  *v++ = s.object.q_WO.y();
  *v++ = s.object.q_WO.z();
  for (int a = 0; a < 3; ++a) *v++ = s.desired.p[a];
  *v++ = s.desired.q_WO.w();
  *v++ = s.desired.q_WO.x();
  *v++ = s.desired.q_WO.y();
  *v++ = s.desired.q_WO.z();
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) *v++ = s.grasp[i].p_WG[a];
  for (int i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) *v++ = s.grasp[i].f_W[a];
    for (int a = 0; a < 3; ++a) *v++ = s.grasp[i].m_W[a];
  }
  // A sample not yet filled for this cell (before its first cycle) reads as zeros.
  const auto at = [](const auto& vector, int k) { return k < vector.size() ? vector[k] : 0.0; };
  const int m = members();
  for (int k = 0; k < m; ++k) *v++ = at(s.tension_cmd, k);
  for (int k = 0; k < m; ++k) *v++ = at(s.tension_meas, k);
  for (int k = 0; k < moments_; ++k) *v++ = at(s.moments_cmd, k);
  for (int k = 0; k < moments_; ++k) *v++ = at(s.moments_meas, k);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < arm_joints_[i]; ++j) *v++ = at(s.torques[i], j);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < arm_joints_[i]; ++j) *v++ = at(s.arms[i].q, j);
  for (int i = 0; i < n; ++i) *v++ = s.grasp[i].friction_use;
  for (int i = 0; i < n; ++i) *v++ = s.grip[i];
  for (int k = 0; k < m; ++k) *v++ = at(s.tension_sensed, k);
  for (int k = 0; k < moments_; ++k) *v++ = at(s.moments_sensed, k);
  for (int i = 0; i < n; ++i) *v++ = s.grasp[i].sticking ? 1.0 : 0.0;
  for (int a = 0; a < 3; ++a) *v++ = s.push_force[a];
  if (!task_) return;
  *v++ = static_cast<double>(s.phase);
  *v++ = s.load_share;
  for (int a = 0; a < 3; ++a) *v++ = s.support_force[a];
}

}  // namespace coopmanip::io
