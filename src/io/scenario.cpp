#include "io/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <memory>
#include <numbers>
#include <regex>
#include <sstream>
#include <system_error>

#include "coopmanip/control/cooperative_controller.hpp"
#include "coopmanip/grasp/grasp_matrix.hpp"
#include "coopmanip/model/robot_model.hpp"
#include "io/cell_poses.hpp"
#include "io/cell_scene.hpp"
#include "io/input_error.hpp"
#include "io/pose_samples_file.hpp"
#include "io/urdf_arm.hpp"

namespace coopmanip::io {

namespace fs = std::filesystem;

namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list of " + std::to_string(node.size());
  return "a map";
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Where a value came from, for errors: the file and the node's line, or "--set".
struct Origin {
  std::string source;
  std::string base_dir;  // for relative file paths
  bool lines = true;     // false: the value did not come from a file (no line to point at)
};

[[noreturn]] void fail(const Origin& at, const YAML::Node& node, const std::string& field,
                       const std::string& problem) {
  const int line = at.lines && node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
  throw InputError(at.source, line, field, problem);
}

double number(const Origin& at, const YAML::Node& node, const std::string& field, double lo, double hi,
              const std::string& expected) {
  double v = 0.0;
  bool ok = node.IsScalar();
  if (ok) {
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok || !std::isfinite(v) || v < lo || v > hi)
    fail(at, node, field, "expected " + expected + ", got " + describe(node));
  return v;
}

Eigen::VectorXd numbers(const Origin& at, const YAML::Node& node, const std::string& field, int n, double lo,
                        double hi, const std::string& expected) {
  if (!node.IsSequence() || static_cast<int>(node.size()) != n)
    fail(at, node, field, "expected " + expected + ", got " + describe(node));
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = number(at, node[i], field, lo, hi, expected);
  return v;
}

using Setter = std::function<void(Scenario&, const Origin&, const YAML::Node&, const std::string&)>;

struct Field {
  ScenarioField info;
  Setter set;
};

// One number for every item, or a list of one per item (`count` of them): `one` says what a number must be,
// `item` names what the list has one per ("member", "arm").
Eigen::VectorXd oneOrEach(const Origin& at, const YAML::Node& n, const std::string& f, int count, double lo,
                          double hi, const std::string& one, const std::string& item) {
  if (!n.IsSequence()) return Eigen::VectorXd::Constant(1, number(at, n, f, lo, hi, one));
  return numbers(at, n, f, count, lo, hi,
                 one + " or a list of " + std::to_string(count) + " of them, one per " + item);
}

Field numberField(std::string path, double lo, double hi, std::string unit,
                  std::function<void(Scenario&, double)> apply) {
  std::string expected =
      "a number from " + num(lo) + " to " + num(hi) + (unit.empty() ? "" : " (" + unit + ")");
  return {{path, expected}, [=](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
            apply(s, number(at, n, f, lo, hi, expected));
          }};
}

Field integerField(std::string path, long lo, long hi, std::function<void(Scenario&, long)> apply) {
  std::string expected = "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  return {{path, expected}, [=](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
            const double v = number(at, n, f, static_cast<double>(lo), static_cast<double>(hi), expected);
            if (v != std::floor(v)) fail(at, n, f, "expected " + expected + ", got " + describe(n));
            apply(s, static_cast<long>(v));
          }};
}

Field vectorField(std::string path, int size, double lo, double hi, std::string what,
                  std::function<void(Scenario&, const Eigen::VectorXd&)> apply) {
  std::string expected =
      std::to_string(size) + " numbers " + what + ", each from " + num(lo) + " to " + num(hi);
  return {{path, expected}, [=](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
            apply(s, numbers(at, n, f, size, lo, hi, expected));
          }};
}

Field choiceField(std::string path, std::vector<std::string> choices,
                  std::function<void(Scenario&, const std::string&)> apply) {
  std::string expected = "one of: ";
  for (std::size_t i = 0; i < choices.size(); ++i) expected += (i ? ", " : "") + choices[i];
  return {{path, expected}, [=](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
            if (n.IsScalar())
              for (const std::string& c : choices)
                if (n.Scalar() == c) return apply(s, c);
            fail(at, n, f, "expected " + expected + ", got " + describe(n));
          }};
}

constexpr double kDeg = std::numbers::pi / 180.0;

// Members of the scenario's cell: 1 for two arms, 3N - 6 for N.
int memberCount(const Scenario& s) {
  return grasp::memberCount(std::max<int>(2, static_cast<int>(s.cell.arms.size())));
}

// Internal moments of the scenario's cell: 5 for two arms, 3N for N (as the grasp library names them).
int internalMomentCount(const Scenario& s) {
  return grasp::internalMomentCount(std::max<int>(2, static_cast<int>(s.cell.arms.size())));
}

// A field of one arm ("arms.<name>.<key>"): the arm's entry in the file, or --set by the arm's name.
struct ArmField {
  ScenarioField info;  // path "arms.<arm>.<key>"
  std::string key;
  std::function<void(sim::CellArm&, ArmSettings&, const Origin&, const YAML::Node&, const std::string&)> set;
};

Eigen::Quaterniond fromRpyDeg(const Eigen::VectorXd& rpy) {  // URDF-style: fixed-axis roll, pitch, yaw
  return Eigen::AngleAxisd(rpy[2] * kDeg, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(rpy[1] * kDeg, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy[0] * kDeg, Eigen::Vector3d::UnitX());
}

Eigen::Quaterniond unitQuaternion(const Origin& at, const YAML::Node& n, const std::string& f,
                                  const std::string& expected) {
  const Eigen::VectorXd v = numbers(at, n, f, 4, -1, 1, expected);
  if (std::abs(v.norm() - 1.0) > 1e-6)
    fail(at, n, f, "expected " + expected + " of length 1, got " + describe(n));
  return Eigen::Quaterniond(v[0], v[1], v[2], v[3]).normalized();
}

std::string nameValue(const Origin& at, const YAML::Node& n, const std::string& f, bool none_allowed) {
  const std::string expected =
      none_allowed ? "a name in the arm's model, or none" : "a name in the arm's model";
  if (!n.IsScalar() || n.Scalar().empty()) fail(at, n, f, "expected " + expected + ", got " + describe(n));
  return none_allowed && n.Scalar() == "none" ? "" : n.Scalar();
}

const std::vector<ArmField>& armFields() {
  static const std::vector<ArmField> table = [] {
    std::vector<ArmField> f;
    const auto add = [&](const std::string& key, const std::string& expected, auto set) {
      f.push_back({{"arms.<arm>." + key, expected}, key, set});
    };
    add("grasp_frame.body",
        "a URDF arm's link that carries the grasp frame (its end effector)",
        [](sim::CellArm&, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          x.grasp_frame_body = nameValue(at, n, field, false);
        });
    add("grasp_frame.position", "3 numbers [x, y, z] (m, in the grasp frame's link), each from -2 to 2",
        [](sim::CellArm&, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          x.grasp_frame_position = numbers(at, n, field, 3, -2, 2, "3 numbers [x, y, z] (m), each from -2 to 2");
        });
    add("grasp_frame.rpy_deg", "3 numbers [roll, pitch, yaw] (deg, fixed axes, in the grasp frame's link)",
        [](sim::CellArm&, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          x.grasp_frame_rpy_deg = numbers(at, n, field, 3, -360, 360, "3 numbers [roll, pitch, yaw] (deg)");
        });
    add("model", "a path to the arm's MJCF or URDF file (relative to the scenario file)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          if (!n.IsScalar() || n.Scalar().empty())
            fail(at, n, field, "expected a path to an MJCF or URDF file, got " + describe(n));
          fs::path p(n.Scalar());
          if (p.is_relative() && !at.base_dir.empty()) p = fs::path(at.base_dir) / p;
          std::error_code ec;  // a name the file system refuses (too long, ...) is no file either
          if (!fs::is_regular_file(p, ec)) {
            const std::string shown = p.string().size() > 200 ? p.string().substr(0, 200) + "..." : p.string();
            fail(at, n, field, "no such file: " + shown);
          }
          arm.model_file = p.lexically_normal().string();
        });
    add("base.position", "3 numbers [x, y, z] (m, world), each from -10 to 10",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.p_WB = numbers(at, n, field, 3, -10, 10, "3 numbers [x, y, z] (m, world), each from -10 to 10");
        });
    add("base.rpy_deg",
        "3 numbers [roll, pitch, yaw] (deg, fixed axes x, y, z as in URDF), each from -360 to 360",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.q_WB = fromRpyDeg(numbers(at, n, field, 3, -360, 360, "3 numbers [roll, pitch, yaw] (deg)"));
        });
    add("base.quaternion", "4 numbers [w, x, y, z] of length 1 (world)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.q_WB = unitQuaternion(at, n, field, "4 numbers [w, x, y, z]");
        });
    add("initial_q_deg", "one number per arm joint (deg; m for slide joints), each from -720 to 720",
        [](sim::CellArm&, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          if (!n.IsSequence() || n.size() < 1 || n.size() > static_cast<std::size_t>(model::kMaxArmDof))
            fail(at, n, field, "expected a list of one number per arm joint (deg), got " + describe(n));
          x.initial_q_deg = numbers(at, n, field, static_cast<int>(n.size()), -720, 720,
                                    "one number per arm joint (deg), each from -720 to 720");
        });
    add("torque_limit",
        "a number from 0.001 to 1e6 (N m; N for slides) for every joint, or a list of one per joint, the "
        "gripper's last (default: the arm model's actuator limits; safety.torque_limit caps them all)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          const std::string one = "a number from 0.001 to 1e6 (N m; N for slides)";
          if (!n.IsSequence()) {
            arm.torque_limits.setConstant(1, number(at, n, field, 0.001, 1e6, one));
            return;
          }
          if (n.size() < 1 || n.size() > static_cast<std::size_t>(model::kMaxArmDof))
            fail(at, n, field, "expected " + one + " or a list of one per joint, got " + describe(n));
          arm.torque_limits = numbers(at, n, field, static_cast<int>(n.size()), 0.001, 1e6,
                                      one + " or a list of one per joint");
        });
    add("posture_deg",
        "one number per arm joint (deg; m for slide joints), each from -720 to 720: a redundant arm's posture "
        "target (default: its initial pose)",
        [](sim::CellArm&, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          if (!n.IsSequence() || n.size() < 1 || n.size() > static_cast<std::size_t>(model::kMaxArmDof))
            fail(at, n, field, "expected a list of one number per arm joint (deg), got " + describe(n));
          x.posture_deg = numbers(at, n, field, static_cast<int>(n.size()), -720, 720,
                                  "one number per arm joint (deg), each from -720 to 720");
        });
    add("gripper_force", "a number from 0 to 200 (N: this arm's grip force; default gripper.force)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.gripper_force = number(at, n, field, 0, 200, "a number from 0 to 200 (N)");
        });
    add("drop_gripper_q",
        "a number from -1 to 1 within its gripper's range (m or rad: closed past it, this arm has dropped the "
        "object; default safety.drop_gripper_q)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.drop_gripper_q = number(at, n, field, -1, 1, "a number from -1 to 1 (m or rad)");
        });
    add("settle_speed",
        "a number from 0 to 10 (m/s: below it this arm's gripper, or its hand for an arm without one, counts "
        "as settled; default stabilise.speed)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.settle_speed = number(at, n, field, 0, 10, "a number from 0 to 10 (m/s)");
        });
    add("initial_gripper", "a number from -1 to 1 (m or rad: the gripper joint's initial position)",
        [](sim::CellArm&, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          x.initial_gripper = number(at, n, field, -1, 1, "a number from -1 to 1 (m or rad)");
        });
    add("end_effector", "the name of the end-effector body in the arm's model (default end_effector)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.names.end_effector_body = nameValue(at, n, field, false);
        });
    add("grasp_site", "the name of the grasp-frame site on the end effector (default grasp)",
        [](sim::CellArm& arm, ArmSettings&, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.names.grasp_site = nameValue(at, n, field, false);
        });
    add("gripper_joint", "the name of the gripper joint, or none (default gripper; a URDF's: gripper if it has one)",
        [](sim::CellArm& arm, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.names.gripper_joint = nameValue(at, n, field, true);
          x.gripper_named = true;
        });
    add("wrist_site",
        "the name of the wrist force/torque sensor's site, or none (default wrist_ft; none: no wrist "
        "sensing)",
        [](sim::CellArm& arm, ArmSettings& x, const Origin& at, const YAML::Node& n, const std::string& field) {
          arm.names.wrist_site = nameValue(at, n, field, true);
          x.wrist_named = true;
        });
    return f;
  }();
  return table;
}

std::string armNames(const Scenario& s) {
  std::string out;
  for (const sim::CellArm& arm : s.cell.arms) out += (out.empty() ? "" : ", ") + arm.name;
  return out.empty() ? "none" : out;
}

// object.grasps: {<arm>: {face: +x, offset: [...]} | {position: [...], rpy_deg: [...] | quaternion: [...]}}.
constexpr const char* kReservedNames[] = {"object", "ground", "front", "three_quarter", "top", "sun", "world"};

// One support of `environment`: {name, position, size, rpy_deg, friction, collides_with_arms}.
sim::CellSupport readSupport(const Scenario& s, const Origin& at, const YAML::Node& box, const std::string& here) {
  static const std::regex identifier("[A-Za-z][A-Za-z0-9_]{0,31}");
  const std::string form = "{name, position: [x, y, z], size: [x, y, z], rpy_deg, friction, collides_with_arms}";
  if (!box.IsMap() || !box["name"] || !box["position"] || !box["size"])
    fail(at, box, here, "expected a box " + form + " (name, position and size needed), got " + describe(box));
  for (const auto& kv : box) {
    const std::string key = kv.first.Scalar();
    if (key != "name" && key != "position" && key != "size" && key != "rpy_deg" && key != "friction" &&
        key != "collides_with_arms")
      fail(at, kv.first, here + "." + key, "unknown setting of a support; a support has: name, position, size, "
                                           "rpy_deg, friction, collides_with_arms");
  }
  sim::CellSupport support;
  const YAML::Node name = box["name"];
  if (!name.IsScalar() || !std::regex_match(name.Scalar(), identifier))
    fail(at, name, here + ".name",
         "expected a name of letters, digits and _ starting with a letter (at most 32), got " + describe(name));
  support.name = name.Scalar();
  for (const char* reserved : kReservedNames)
    if (support.name == reserved) fail(at, name, here + ".name", "'" + support.name + "' names a part of the world");
  for (const sim::CellArm& arm : s.cell.arms)
    if (support.name == arm.name) fail(at, name, here + ".name", "'" + support.name + "' is an arm's name");
  support.p_W = numbers(at, box["position"], here + ".position", 3, -10, 10,
                        "3 numbers [x, y, z] (m, world: the box's centre), each from -10 to 10");
  support.size = numbers(at, box["size"], here + ".size", 3, 0.001, 10,
                         "3 numbers [x, y, z] (m, full extents), each from 0.001 to 10");
  if (box["rpy_deg"])
    support.q_W = fromRpyDeg(numbers(at, box["rpy_deg"], here + ".rpy_deg", 3, -360, 360,
                                     "[roll, pitch, yaw] (deg, fixed axes), each from -360 to 360"));
  if (box["friction"])
    support.friction = number(at, box["friction"], here + ".friction", 0.01, 5,
                              "a number from 0.01 to 5 (sliding friction with the object)");
  if (const YAML::Node c = box["collides_with_arms"]) {
    if (!c.IsScalar() || (c.Scalar() != "true" && c.Scalar() != "false"))
      fail(at, c, here + ".collides_with_arms", "expected true or false, got " + describe(c));
    support.collides_with_arms = c.Scalar() == "true";
  }
  return support;
}

void readEnvironment(Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
  if (!n.IsSequence() || n.size() > static_cast<std::size_t>(sim::kMaxSupports))
    fail(at, n, f, "expected a list of at most " + std::to_string(sim::kMaxSupports) +
                       " boxes {name, position: [x, y, z], size: [x, y, z]}, got " + describe(n));
  s.cell.environment.clear();
  for (std::size_t k = 0; k < n.size(); ++k) {
    const std::string here = f + "[" + std::to_string(k + 1) + "]";
    sim::CellSupport support = readSupport(s, at, n[k], here);
    for (const sim::CellSupport& other : s.cell.environment)
      if (other.name == support.name) fail(at, n[k]["name"], here + ".name", "two supports are named '" + support.name + "'");
    s.cell.environment.push_back(std::move(support));
  }
}

void readGrasps(Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
  const std::string expected =
      "a map from arm name to {face: +x|-x|+y|-y|+z|-z, offset: [x, y, z]} or {position: [x, y, z], rpy_deg: "
      "[r, p, y]}";
  if (!n.IsMap()) fail(at, n, f, "expected " + expected + ", got " + describe(n));
  s.grasps.clear();
  for (const auto& kv : n) {
    const std::string name = kv.first.IsScalar() ? kv.first.Scalar() : "";
    const std::string here = f + "." + name;
    if (std::none_of(s.cell.arms.begin(), s.cell.arms.end(), [&](const sim::CellArm& a) { return a.name == name; }))
      fail(at, kv.first, here, "no arm named '" + name + "' (the arms: " + armNames(s) + ")");
    if (std::any_of(s.grasps.begin(), s.grasps.end(), [&](const GraspDeclaration& g) { return g.arm == name; }))
      fail(at, kv.first, here, "the arm '" + name + "' is named twice");
    const YAML::Node& g = kv.second;
    if (!g.IsMap()) fail(at, g, here, "expected {face: ...} or {position: ..., rpy_deg: ...}, got " + describe(g));
    for (const auto& key : g)
      if (!key.first.IsScalar() || (key.first.Scalar() != "face" && key.first.Scalar() != "offset" &&
                                    key.first.Scalar() != "position" && key.first.Scalar() != "rpy_deg" &&
                                    key.first.Scalar() != "quaternion"))
        fail(at, key.first, here,
             "unknown key " + describe(key.first) + "; a grasp has face and offset, or position and rpy_deg (or quaternion)");
    GraspDeclaration d;
    d.arm = name;
    d.line = at.lines && g.Mark().line >= 0 ? g.Mark().line + 1 : 0;
    if (g["face"]) {
      if (g["position"] || g["rpy_deg"] || g["quaternion"])
        fail(at, g, here, "give face (and offset) or position (and rpy_deg), not both");
      sim::ObjectFace face;
      if (!g["face"].IsScalar() || !sim::parseObjectFace(g["face"].Scalar(), face))
        fail(at, g["face"], here + ".face", "expected one of: +x, -x, +y, -y, +z, -z, got " + describe(g["face"]));
      d.face = face;
      if (g["offset"])
        d.offset = numbers(at, g["offset"], here + ".offset", 3, -10, 10, "3 numbers [x, y, z] (m, object axes)");
    } else {
      if (!g["position"]) fail(at, g, here, "expected {face: ...} or {position: [x, y, z], rpy_deg: [r, p, y]}");
      if (g["offset"]) fail(at, g["offset"], here + ".offset", "an offset moves a face's grasp; give the position itself");
      if (g["rpy_deg"] && g["quaternion"]) fail(at, g, here, "give rpy_deg or quaternion, not both");
      d.X_OG.translation() =
          numbers(at, g["position"], here + ".position", 3, -10, 10, "3 numbers [x, y, z] (m, object axes)");
      if (g["rpy_deg"])
        d.X_OG.linear() = fromRpyDeg(numbers(at, g["rpy_deg"], here + ".rpy_deg", 3, -360, 360,
                                             "3 numbers [roll, pitch, yaw] (deg, object axes)"))
                              .toRotationMatrix();
      if (g["quaternion"])
        d.X_OG.linear() = unitQuaternion(at, g["quaternion"], here + ".quaternion", "4 numbers [w, x, y, z]")
                              .toRotationMatrix();
    }
    s.grasps.push_back(d);
  }
}

// trajectory.waypoints: each {t, position, rpy_deg | quaternion}; an orientation not given is the previous
// waypoint's (the first's: none).
void readWaypoints(Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
  const std::string expected = "a list of 1 to 10000 waypoints {t, position, rpy_deg}";
  if (!n.IsSequence() || n.size() < 1 || n.size() > 10000)
    fail(at, n, f, "expected " + expected + ", got " + describe(n));
  std::vector<control::PoseSample> waypoints;
  for (std::size_t k = 0; k < n.size(); ++k) {
    const YAML::Node& w = n[k];
    const std::string here = f + "[" + std::to_string(k + 1) + "]";
    if (!w.IsMap() || !w["t"] || !w["position"])
      fail(at, w, here, "expected {t: s, position: [x, y, z], rpy_deg: [r, p, y]}, got " + describe(w));
    for (const auto& kv : w)
      if (!kv.first.IsScalar() || (kv.first.Scalar() != "t" && kv.first.Scalar() != "position" &&
                                   kv.first.Scalar() != "rpy_deg" && kv.first.Scalar() != "quaternion"))
        fail(at, kv.first, here, "unknown key " + describe(kv.first) + "; a waypoint has t, position, rpy_deg or quaternion");
    if (w["rpy_deg"] && w["quaternion"]) fail(at, w, here, "give rpy_deg or quaternion, not both");
    control::PoseSample pose;
    pose.t = number(at, w["t"], here + ".t", 0, 86400, "a time from 0 to 86400 (s)");
    pose.p_WO = numbers(at, w["position"], here + ".position", 3, -10, 10, "3 numbers [x, y, z] (m, world)");
    pose.q_WO = waypoints.empty() ? Eigen::Quaterniond::Identity() : waypoints.back().q_WO;
    if (w["rpy_deg"])
      pose.q_WO = fromRpyDeg(numbers(at, w["rpy_deg"], here + ".rpy_deg", 3, -360, 360, "3 numbers [roll, pitch, yaw] (deg)"));
    if (w["quaternion"]) {
      const Eigen::VectorXd q = numbers(at, w["quaternion"], here + ".quaternion", 4, -1e6, 1e6, "4 numbers [w, x, y, z]");
      if (q.norm() < 1e-9) fail(at, w["quaternion"], here + ".quaternion", "expected a quaternion of nonzero length, got 0");
      pose.q_WO = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
    }
    if (!waypoints.empty() && !(pose.t > waypoints.back().t))
      fail(at, w["t"], here + ".t",
           "expected a time after the previous waypoint's (" + num(waypoints.back().t) + " s), got " + describe(w["t"]));
    waypoints.push_back(pose);
  }
  s.setpoint.trajectory.path = std::make_shared<const control::PosePath>(control::PosePath::throughWaypoints(waypoints));
  s.setpoint.trajectory.type = control::TrajectoryType::kWaypoints;
}

void readPathFile(Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
  if (!n.IsScalar() || n.Scalar().empty()) fail(at, n, f, "expected a path to a CSV file, got " + describe(n));
  fs::path p(n.Scalar());
  if (p.is_relative() && !at.base_dir.empty()) p = fs::path(at.base_dir) / p;
  std::vector<control::PoseSample> samples = readPoseSamples(p.string(), f);
  try {
    s.setpoint.trajectory.path =
        std::make_shared<const control::PosePath>(control::PosePath::throughSamples(std::move(samples)));
  } catch (const std::invalid_argument& e) {
    throw InputError(p.string(), 0, f, e.what());
  }
  s.setpoint.trajectory.type = control::TrajectoryType::kFile;
}

// task.place.position / rpy_deg: the object frame's pose where it is set down (world).
Eigen::Isometry3d& placePose(Scenario& s) {
  if (!s.task.place_WO) s.task.place_WO = Eigen::Isometry3d::Identity();
  return *s.task.place_WO;
}

// task.carry: each {position, rpy_deg | quaternion} of the object frame (world); an orientation not given is
// the previous pose's (the first's: the place's, else none).
void readCarryPoses(Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
  if (!n.IsSequence() || n.size() < 1 || n.size() > 1000)
    fail(at, n, f, "expected a list of 1 to 1000 poses {position, rpy_deg}, got " + describe(n));
  s.task.carry.clear();
  for (std::size_t k = 0; k < n.size(); ++k) {
    const YAML::Node& w = n[k];
    const std::string here = f + "[" + std::to_string(k + 1) + "]";
    if (!w.IsMap() || !w["position"]) fail(at, w, here, "expected {position: [x, y, z], rpy_deg: [r, p, y]}, got " + describe(w));
    for (const auto& kv : w)
      if (!kv.first.IsScalar() || (kv.first.Scalar() != "position" && kv.first.Scalar() != "rpy_deg"))
        fail(at, kv.first, here, "unknown key " + describe(kv.first) + "; a carry pose has position and rpy_deg");
    control::PoseSample pose;
    pose.p_WO = numbers(at, w["position"], here + ".position", 3, -10, 10, "3 numbers [x, y, z] (m, world)");
    pose.q_WO = s.task.carry.empty() ? Eigen::Quaterniond::Identity() : s.task.carry.back().q_WO;
    if (w["rpy_deg"])
      pose.q_WO = fromRpyDeg(numbers(at, w["rpy_deg"], here + ".rpy_deg", 3, -360, 360, "3 numbers [roll, pitch, yaw] (deg)"));
    s.task.carry.push_back(pose);
  }
}

// The task: its type, where the object goes and how, and each phase's timeout (task.timeout.<phase>).
void addTaskFields(std::vector<Field>& f) {
  f.push_back(choiceField("task.type", {"carry", "pick_and_place"}, [](Scenario& s, const std::string& v) {
    control::parseTaskType(v, s.loop.task.type);
  }));
  f.push_back(vectorField("task.place.position", 3, -10, 10, "[x, y, z] (m, world): the object frame where it is set down",
                          [](Scenario& s, const Eigen::VectorXd& v) { placePose(s).translation() = v; }));
  f.push_back(vectorField("task.place.rpy_deg", 3, -360, 360, "[roll, pitch, yaw] (deg, fixed axes): its orientation there",
                          [](Scenario& s, const Eigen::VectorXd& v) {
                            placePose(s).linear() = fromRpyDeg(v).toRotationMatrix();
                          }));
  f.push_back({{"task.carry",
                "a list of poses {position: [x, y, z], rpy_deg: [r, p, y]} of the object frame (world) the carry "
                "passes through between the lift and the pose above the place"},
               readCarryPoses});
  struct Number {
    const char* path;
    double lo, hi;
    const char* unit;
    double control::PickPlaceTask::*member;
  };
  static const Number numbers[] = {
      {"task.approach_distance", 0, 0.5, "m: the pre-grasp, back along each grasp's approach axis", &control::PickPlaceTask::approach_distance},
      {"task.lift_height", 0.005, 1, "m: the lift, and the height above the place the descent starts from", &control::PickPlaceTask::lift_height},
      {"task.load_time", 0.01, 60, "s: the weight's transfer to the arms (load) and back (unload)", &control::PickPlaceTask::load_time},
      {"task.place_load_fraction", 0.01, 0.9, "of the carried load: its fall that says touch-down", &control::PickPlaceTask::place_load_fraction},
      {"task.hand_speed", 0.005, 2, "m/s, the hands' mean speed on their own", &control::PickPlaceTask::hand_speed},
      {"task.object_speed", 0.005, 2, "m/s, the object's mean speed in lift and carry", &control::PickPlaceTask::object_speed},
      {"task.place_speed", 0.001, 0.5, "m/s, the guarded descent's", &control::PickPlaceTask::place_speed},
      {"task.open_force", 0, 1000, "N: the grippers' opening force", &control::PickPlaceTask::open_force},
  };
  for (const Number& x : numbers)
    f.push_back(numberField(x.path, x.lo, x.hi, x.unit, [m = x.member](Scenario& s, double v) { s.loop.task.*m = v; }));
  for (control::TaskPhase p : control::kTaskPhases) {
    if (p == control::TaskPhase::kDone) continue;
    const std::string path = "task.timeout." + std::string(control::taskPhaseName(p));
    f.push_back(numberField(path, 0.01, 86400, "s: the phase not done by then latches phase_timeout",
                            [k = static_cast<int>(p)](Scenario& s, double v) { s.loop.task.timeouts[k] = v; }));
  }
}

const std::vector<Field>& fields() {
  static const std::vector<Field> table = [] {
    std::vector<Field> f;
    f.push_back(choiceField("object.shape", {"box", "cylinder"}, [](Scenario& s, const std::string& v) {
      sim::parseObjectShape(v, s.cell.object.shape);
    }));
    f.push_back(vectorField("object.size", 3, 0.001, 10,
                            "[x, y, z] (m, full extents; a cylinder: [diameter, diameter, length])",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.cell.object.size = v; }));
    f.push_back(
        numberField("object.mass", 0.01, 100, "kg", [](Scenario& s, double v) { s.cell.object.mass = v; }));
    f.push_back(vectorField("object.inertia", 3, 1e-7, 100,
                            "[ixx, iyy, izz] (kg m^2, about the COM; default: a solid of its shape and mass)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.cell.object.inertia = v; }));
    f.push_back(
        {{"object.parts",
          "a list of boxes {position: [x, y, z], size: [x, y, z]} (m, object axes from its main shape's centre; "
          "size each from 0.001 to 10), part of the object"},
         [](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
           const std::string expected = "a list of boxes {position: [x, y, z], size: [x, y, z]} (m)";
           if (!n.IsSequence() || n.size() > 32) fail(at, n, f, "expected " + expected + ", got " + describe(n));
           s.cell.object.parts.clear();
           for (std::size_t k = 0; k < n.size(); ++k) {
             const YAML::Node& box = n[k];
             const std::string here = f + "[" + std::to_string(k + 1) + "]";
             if (!box.IsMap() || box.size() != 2 || !box["position"] || !box["size"])
               fail(at, box, here, "expected {position: [x, y, z], size: [x, y, z]}, got " + describe(box));
             sim::ObjectPart part;
             part.position = numbers(at, box["position"], here + ".position", 3, -10, 10,
                                     "3 numbers [x, y, z] (m), each from -10 to 10");
             part.size = numbers(at, box["size"], here + ".size", 3, 0.001, 10,
                                 "3 numbers [x, y, z] (m, full extents), each from 0.001 to 10");
             s.cell.object.parts.push_back(part);
           }
         }});
    f.push_back({{"environment",
                  "a list of fixed boxes {name, position: [x, y, z] (m, world: the centre), size: [x, y, z] (m), "
                  "rpy_deg, friction, collides_with_arms} the object may rest on (the arms pass through them "
                  "unless collides_with_arms: true)"},
                 readEnvironment});
    f.push_back({{"object.grasps",
                  "a map from arm name to its grasp frame on the object: {face: +x|-x|+y|-y|+z|-z, offset: [x, y, "
                  "z]} or {position: [x, y, z] (m, object axes), rpy_deg: [r, p, y]}"},
                 readGrasps});
    f.push_back(vectorField("object.position", 3, -10, 10, "[x, y, z] (m, world; its centre at the start)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.cell.object.p_WO = v; }));
    f.push_back(
        vectorField("object.rpy_deg", 3, -360, 360, "[roll, pitch, yaw] (deg, fixed axes)",
                    [](Scenario& s, const Eigen::VectorXd& v) { s.cell.object.q_WO = fromRpyDeg(v); }));
    f.push_back(choiceField("grasp.type", {"friction", "weld"}, [](Scenario& s, const std::string& v) {
      sim::parseGraspType(v, s.loop.world.grasp);
    }));
    f.push_back(numberField("contact.friction", 0.01, 5, "sliding friction of pads and object",
                            [](Scenario& s, double v) { s.loop.world.friction = v; }));
    f.push_back(numberField("contact.impratio", 0.1, 100, "friction-to-normal impedance ratio of the solver",
                            [](Scenario& s, double v) { s.loop.world.impratio = v; }));
    f.push_back(choiceField("contact.stick", {"true", "false"}, [](Scenario& s, const std::string& v) {
      s.loop.world.stick.enabled = v == "true";
    }));
    // Model errors: the simulation departs from the scenario, the controller keeps the scenario's values.
    f.push_back(numberField("errors.object_mass", 0.1, 10, "factor on the simulated object's mass",
                            [](Scenario& s, double v) { s.loop.world.errors.object_mass = v; }));
    f.push_back(vectorField("errors.object_com", 3, -0.5, 0.5, "[x, y, z] (m, object axes: the simulated COM's offset)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.loop.world.errors.object_com = v; }));
    f.push_back(numberField("errors.friction", 0.05, 10, "factor on the simulated sliding friction",
                            [](Scenario& s, double v) { s.loop.world.errors.friction = v; }));
    f.push_back(
        {{"errors.arm_mass",
          "a factor from 0.1 to 10 on every simulated arm's link masses, or a list of one per arm"},
         [](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
           const Eigen::VectorXd v = oneOrEach(at, n, f, static_cast<int>(s.cell.arms.size()), 0.1, 10,
                                               "a factor from 0.1 to 10", "arm");
           s.loop.world.errors.arm_mass.assign(v.data(), v.data() + v.size());
         }});
    f.push_back(numberField("errors.object_x", -1, 1, "m: the simulated object starts this far along world x from object.position",
                            [](Scenario& s, double v) { s.loop.world.errors.object_shift.x() = v; }));
    f.push_back(numberField("errors.object_y", -1, 1, "m: ...and this far along world y",
                            [](Scenario& s, double v) { s.loop.world.errors.object_shift.y() = v; }));
    f.push_back(numberField("errors.object_yaw_deg", -180, 180, "deg: ...turned this much about the vertical",
                            [](Scenario& s, double v) { s.loop.world.errors.object_yaw = v * kDeg; }));
    f.push_back(numberField("errors.joint_friction", 0, 100, "N m of Coulomb friction on every simulated arm joint",
                            [](Scenario& s, double v) { s.loop.world.errors.joint_friction = v; }));
    f.push_back(vectorField("disturbance.push.force", 3, -1000, 1000, "[x, y, z] (N, world, at the object's COM)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.loop.world.push.force = v; }));
    f.push_back(numberField("disturbance.push.at", 0, 86400, "s of sim time",
                            [](Scenario& s, double v) { s.loop.world.push.at = v; }));
    f.push_back(numberField("disturbance.push.duration", 0, 86400, "s",
                            [](Scenario& s, double v) { s.loop.world.push.duration = v; }));
    f.push_back(numberField("gripper.force", 0, 200, "N",
                            [](Scenario& s, double v) { s.loop.gains.gripper_force = v; }));
    f.push_back(numberField("sim.timestep", 1e-5, 0.01, "s",
                            [](Scenario& s, double v) { s.loop.world.timestep = v; }));
    f.push_back(
        numberField("sim.duration", 0.001, 86400, "s", [](Scenario& s, double v) { s.duration = v; }));
    f.push_back(
        numberField("control.rate", 1, 100000, "Hz", [](Scenario& s, double v) { s.loop.control_rate = v; }));
    f.push_back(
        numberField("controller.kp", 0, 1e9, "1/s^2", [](Scenario& s, double v) { s.loop.gains.kp = v; }));
    f.push_back(
        numberField("controller.kv", 0, 1e6, "1/s", [](Scenario& s, double v) { s.loop.gains.kv = v; }));
    f.push_back(numberField("controller.ki", 0, 1e6, "1/s^3, the pose loop's integral (0: off)",
                            [](Scenario& s, double v) { s.loop.gains.ki = v; }));
    f.push_back(numberField("controller.integral_limit", 0, 1000,
                            "m/s^2: the most the pose loop's integral adds to the commanded acceleration",
                            [](Scenario& s, double v) { s.loop.gains.integral_limit = v; }));
    f.push_back(
        {{"controller.internal_tension",
          "a number from -1000 to 1000 (N, negative is compression) for every member, or a list of one such "
          "number per member (1 for two arms, 3N - 6 for N arms; in summary.json's members order)"},
         [](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
           s.setpoint.internal_tensions = oneOrEach(at, n, f, memberCount(s), -1000, 1000,
                                                    "a number from -1000 to 1000 (N, negative is compression)",
                                                    "member");
         }});
    f.push_back(
        {{"controller.internal_moments",
          "5 numbers for two arms (N m: twist, then bending y1, z1, y2, z2), 3N for N arms (each grasp's "
          "moment, world), each from -1000 to 1000"},
         [](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
           const int count = internalMomentCount(s);
           const std::string expected = std::to_string(count) +
                                        " numbers (N m; 5 for two arms, 3N for N arms), each from -1000 "
                                        "to 1000";
           s.setpoint.internal_moments = numbers(at, n, f, count, -1000, 1000, expected);
         }});
    f.push_back(
        {{"controller.members",
          "a list of the virtual linkage's members, each a pair [i, j] of arm numbers (1-based, in the arms' "
          "order), one per tension (1 for two arms, 3N - 6 for N; default: the grasp library's)"},
         [](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
           const std::string expected = "a list of pairs [i, j] of arm numbers from 1 to 8";
           if (!n.IsSequence() || n.size() < 1 || n.size() > 18)
             fail(at, n, f, "expected " + expected + ", got " + describe(n));
           s.loop.members.clear();
           for (const YAML::Node& pair : n) {
             const Eigen::VectorXd v = numbers(at, pair, f, 2, 1, 8, expected);
             if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]))
               fail(at, pair, f, "expected " + expected + ", got " + describe(pair));
             const int a = static_cast<int>(v[0]) - 1, b = static_cast<int>(v[1]) - 1;
             s.loop.members.push_back({std::min(a, b), std::max(a, b)});  // a member has no direction
           }
         }});
    f.push_back(choiceField("controller.internal_forces", {"fixed", "optimal"},
                            [](Scenario& s, const std::string& v) {
                              control::parseInternalForceMode(v, s.loop.gains.internal_forces);
                            }));
    f.push_back(choiceField("controller.scheme",
                            {"augmented_object", "decentralized", "leader_follower", "object_impedance"},
                            [](Scenario& s, const std::string& v) { control::parseScheme(v, s.loop.gains.scheme); }));
    f.push_back(choiceField("controller.load_distribution", {"virtual_linkage", "pseudo_inverse"},
                            [](Scenario& s, const std::string& v) {
                              control::LoadDistribution d = control::LoadDistribution::kVirtualLinkage;
                              control::parseLoadDistribution(v, d);
                              s.load_distribution = d;
                            }));
    const auto impedanceFields = [&f](const std::string& prefix, control::Impedance control::ControllerGains::*k) {
      f.push_back(numberField(prefix + ".stiffness", 0, 1e6, "N/m",
                              [k](Scenario& s, double v) { (s.loop.gains.*k).stiffness = v; }));
      f.push_back(numberField(prefix + ".damping", 0, 1e5, "N s/m",
                              [k](Scenario& s, double v) { (s.loop.gains.*k).damping = v; }));
      f.push_back(numberField(prefix + ".rotational_stiffness", 0, 1e5, "N m/rad",
                              [k](Scenario& s, double v) { (s.loop.gains.*k).rotational_stiffness = v; }));
      f.push_back(numberField(prefix + ".rotational_damping", 0, 1e4, "N m s/rad",
                              [k](Scenario& s, double v) { (s.loop.gains.*k).rotational_damping = v; }));
    };
    impedanceFields("controller.follower", &control::ControllerGains::follower);
    impedanceFields("controller.object_impedance", &control::ControllerGains::object_impedance);
    f.push_back(numberField("controller.squeeze_stiffness", 0, 1e6,
                            "N/m: object_impedance, each grasp's spring toward the grasps' centroid",
                            [](Scenario& s, double v) { s.loop.gains.squeeze_stiffness = v; }));
    f.push_back(numberField("controller.squeeze_damping", 0, 1e5, "N s/m: object_impedance, along that spring",
                            [](Scenario& s, double v) { s.loop.gains.squeeze_damping = v; }));
    f.push_back(numberField("controller.friction_margin", 0.05, 1,
                            "the largest friction use the optimal internal forces allow",
                            [](Scenario& s, double v) { s.loop.gains.optimiser.margin = v; }));
    f.push_back(numberField("controller.grip_force_min", 0, 200, "N, the least grip the optimiser commands",
                            [](Scenario& s, double v) { s.loop.gains.optimiser.grip_min = v; }));
    f.push_back(numberField("controller.grip_release_rate", 0.1, 1e5,
                            "N/s: a raised grip force falls no faster than this",
                            [](Scenario& s, double v) { s.loop.gains.grip_release_rate = v; }));
    f.push_back(
        choiceField("controller.internal_feedback", {"true", "false"},
                    [](Scenario& s, const std::string& v) { s.loop.gains.internal_feedback = v == "true"; }));
    f.push_back(numberField("controller.feedback_kp", 0, 10,
                            "N per N: the proportional gain on the sensed internal force error",
                            [](Scenario& s, double v) { s.loop.gains.feedback_kp = v; }));
    f.push_back(numberField("controller.feedback_ki", 0, 1e4,
                            "1/s: the integral gain on the sensed internal force error",
                            [](Scenario& s, double v) { s.loop.gains.feedback_ki = v; }));
    f.push_back(numberField("controller.feedback_force_limit", 0, 1000,
                            "N: the most the feedback changes a tension",
                            [](Scenario& s, double v) { s.loop.gains.feedback_force_limit = v; }));
    f.push_back(numberField("controller.feedback_moment_limit", 0, 100,
                            "N m: the most the feedback changes an internal moment",
                            [](Scenario& s, double v) { s.loop.gains.feedback_moment_limit = v; }));
    f.push_back(choiceField(
        "controller.disturbance_observer", {"true", "false"},
        [](Scenario& s, const std::string& v) { s.loop.gains.disturbance_observer = v == "true"; }));
    f.push_back(numberField("controller.observer_gain", 0.1, 1e4,
                            "1/s: the joint disturbance observer's bandwidth",
                            [](Scenario& s, double v) { s.loop.gains.observer_gain = v; }));
    f.push_back(numberField("controller.observer_limit", 0, 1000,
                            "N m: the most the disturbance observer takes off any joint",
                            [](Scenario& s, double v) { s.loop.gains.observer_limit = v; }));
    f.push_back({{"sensors.ft_noise",
                  "a number from 0 to 100 (N and N m), or [force, torque] (N, N m): white noise on the wrist "
                  "force/torque "
                  "readings"},
                 [](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
                   const Eigen::VectorXd v =
                       oneOrEach(at, n, f, 2, 0, 100, "a number from 0 to 100", "reading (force, torque)");
                   s.loop.sensor_noise.force = v[0];
                   s.loop.sensor_noise.torque = v.size() > 1 ? v[1] : v[0];
                 }});
    f.push_back(integerField("sensors.seed", 0, 2147483647, [](Scenario& s, long v) {
      s.loop.sensor_noise.seed = static_cast<std::uint64_t>(v);
    }));
    f.push_back(numberField("controller.posture_kp", 0, 1e4, "1/s^2, redundant arms' posture task",
                            [](Scenario& s, double v) { s.loop.gains.posture_kp = v; }));
    f.push_back(numberField("controller.posture_kv", 0, 1e3, "1/s, redundant arms' posture task",
                            [](Scenario& s, double v) { s.loop.gains.posture_kv = v; }));
    f.push_back(numberField("controller.limit_zone_deg", 0, 90, "deg: the posture task pushes back this close to a joint limit",
                            [](Scenario& s, double v) { s.loop.gains.limit_zone = v * kDeg; }));
    f.push_back(numberField("controller.limit_kp", 0, 1e5, "1/s^2 per rad inside the zone",
                            [](Scenario& s, double v) { s.loop.gains.limit_kp = v; }));
    f.push_back(numberField("controller.velocity_filter", 0, 1, "s, time constant",
                            [](Scenario& s, double v) { s.loop.gains.velocity_filter = v; }));
    f.push_back(numberField("stabilise.damping", 0, 1000, "1/s",
                            [](Scenario& s, double v) { s.loop.gains.stabilise_damping = v; }));
    f.push_back(numberField("stabilise.speed", 0, 10, "m/s, a gripper's (an arm without one: its hand's)",
                            [](Scenario& s, double v) { s.loop.gains.stabilise_speed = v; }));
    f.push_back(integerField("stabilise.cycles", 0, 1000000, [](Scenario& s, long v) {
      s.loop.gains.stabilise_cycles = static_cast<int>(v);
    }));
    f.push_back(choiceField("trajectory.type",
                            {"sine", "hold", "circle_xy", "circle_yz", "point_to_point", "waypoints", "file"},
                            [](Scenario& s, const std::string& v) {
                              control::parseTrajectoryType(v, s.setpoint.trajectory.type);
                            }));
    f.push_back(vectorField("trajectory.center", 3, -5, 5, "[x, y, z] (m, world)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.setpoint.trajectory.center = v; }));
    f.push_back(numberField("trajectory.amplitude", 0, 2, "m",
                            [](Scenario& s, double v) { s.setpoint.trajectory.amplitude = v; }));
    f.push_back(numberField("trajectory.period", 0.1, 3600, "s",
                            [](Scenario& s, double v) { s.setpoint.trajectory.period = v; }));
    f.push_back(
        numberField("trajectory.ramp", 0, 60,
                    "s: the cooperative phase holds the trajectory's first point and blends into it over "
                    "this long (0: at once)",
                    [](Scenario& s, double v) { s.loop.gains.start_ramp = v; }));
    f.push_back(vectorField("trajectory.target", 3, -5, 5, "[x, y, z] (m, world; point_to_point)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.setpoint.trajectory.target = v; }));
    f.push_back(vectorField(
        "trajectory.rpy_deg", 3, -360, 360,
        "[roll, pitch, yaw] (deg, fixed axes): the object's orientation, held (every type but waypoints and file)",
        [](Scenario& s, const Eigen::VectorXd& v) { s.setpoint.trajectory.orientation = fromRpyDeg(v); }));
    f.push_back({{"trajectory.waypoints",
                  "a list of poses {t: s, position: [x, y, z], rpy_deg: [r, p, y]} (or quaternion: [w, x, y, z]) "
                  "of the object frame in the world, times increasing; minimum jerk between them (sets "
                  "trajectory.type to waypoints)"},
                 readWaypoints});
    f.push_back({{"trajectory.file",
                  "a CSV file (relative to the scenario file) with the columns t, x, y, z, qw, qx, qy, qz, "
                  "evenly spaced in time; a C^2 spline through them (sets trajectory.type to file)"},
                 readPathFile});
    f.push_back(choiceField("run.check", {"off", "warn", "strict"}, [](Scenario& s, const std::string& v) {
      s.check = v == "off" ? TaskCheck::kOff : v == "strict" ? TaskCheck::kStrict : TaskCheck::kWarn;
    }));
    f.push_back(numberField("run.log_rate", 0, 1e6,
                            "Hz, a divisor of control.rate: the log keeps every k-th cycle (0: every cycle)",
                            [](Scenario& s, double v) { s.log.rate = v; }));
    f.push_back({{"run.log_signals",
                  "a list of the log's signals: signal names (object.position) or column names (obj_x), globs "
                  "allowed (obj_*, tension_*); time always; default: every signal"},
                 [](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
                   const std::string expected = "a list of signal or column names (globs allowed: [obj_*, tension_*])";
                   if (!n.IsSequence() || n.size() == 0) fail(at, n, f, "expected " + expected + ", got " + describe(n));
                   s.log.signals.clear();
                   for (const YAML::Node& name : n) {
                     if (!name.IsScalar() || name.Scalar().empty())
                       fail(at, name, f, "expected " + expected + ", got " + describe(name));
                     s.log.signals.push_back(name.Scalar());
                   }
                 }});
    f.push_back(choiceField("run.log_format", {"csv", "hdf5"}, [](Scenario& s, const std::string& v) {
      parseLogFormat(v, s.log.format);
    }));
    addTaskFields(f);
    f.push_back(numberField("safety.torque_limit", 0.001, 1e6, "N m",
                            [](Scenario& s, double v) { s.loop.safety.torque_limit = v; }));
    f.push_back(numberField("safety.safe_damping", 0, 1000, "1/s",
                            [](Scenario& s, double v) { s.loop.gains.safe_damping = v; }));
    f.push_back(numberField("safety.drop_gripper_q", -1, 1,
                            "m or rad of the gripper joint, within every gripper's range: closed past it, a "
                            "gripper has dropped the object",
                            [](Scenario& s, double v) { s.loop.safety.drop_gripper_q = v; }));
    f.push_back(numberField("safety.drop_gripper_fraction", 0, 1,
                            "of each gripper's own range, from open: closed past it, it has dropped the object "
                            "(instead of drop_gripper_q)",
                            [](Scenario& s, double v) { s.loop.safety.drop_gripper_fraction = v; }));
    f.push_back(numberField("safety.max_slip", 0.0001, 1, "m, of a grasp point on the object",
                            [](Scenario& s, double v) { s.loop.safety.max_slip = v; }));
    f.push_back(numberField("safety.max_separation", 0.0001, 1,
                            "m: a grasp point moved this far along its squeeze on the object is off its face",
                            [](Scenario& s, double v) { s.loop.safety.max_separation = v; }));
    f.push_back(numberField("safety.stabilise_timeout", 0.01, 3600, "s: the grasp must settle by then",
                            [](Scenario& s, double v) { s.loop.safety.stabilise_timeout = v; }));
    return f;
  }();
  return table;
}

std::string allowedPaths() {
  std::string out;
  for (const Field& f : fields()) out += (out.empty() ? "" : ", ") + f.info.path;
  for (const ArmField& f : armFields()) out += ", " + f.info.path;
  return out;
}

const Field* findField(const std::string& path) {
  for (const Field& f : fields())
    if (f.info.path == path) return &f;
  return nullptr;
}

// Every leaf of a YAML map (a scalar or a list), with its dotted path.
void leaves(const YAML::Node& node, const std::string& prefix,
            std::vector<std::pair<std::string, YAML::Node>>& out, const Origin& at) {
  if (node.IsMap() && prefix != "object.grasps") {  // a map is a level of paths, but for a field that takes one
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(at, kv.first, prefix, "expected a key, got " + describe(kv.first));
      leaves(kv.second, prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar(), out, at);
    }
    return;
  }
  out.emplace_back(prefix, node);
}

// Sets "arms.<name>.<key>" (path) to node. False if path is not an arm's.
bool setArmField(Scenario& s, const Origin& at, const std::string& path, const YAML::Node& node) {
  if (path.rfind("arms.", 0) != 0) return false;
  const auto dot = path.find('.', 5);
  const std::string name = path.substr(5, dot == std::string::npos ? std::string::npos : dot - 5);
  const std::string key = dot == std::string::npos ? "" : path.substr(dot + 1);
  const auto arm = std::find_if(s.cell.arms.begin(), s.cell.arms.end(),
                                [&](const sim::CellArm& a) { return a.name == name; });
  if (arm == s.cell.arms.end())
    fail(at, node, "arms." + name, "no arm named '" + name + "' (the arms: " + armNames(s) + ")");
  if (key == "name") fail(at, node, path, "an arm's name is set in its entry of the arms list only");
  for (const ArmField& f : armFields())
    if (f.key == key) {
      f.set(*arm, s.arm_settings[arm - s.cell.arms.begin()], at, node, path);
      return true;
    }
  std::string keys;
  for (const ArmField& f : armFields()) keys += (keys.empty() ? "" : ", ") + f.key;
  fail(at, node, path, "unknown setting of an arm; an arm has: name, " + keys);
}

// The arms list: each entry's name first (so its other keys can be set by name), in order.
void readArms(Scenario& s, const Origin& at, const YAML::Node& arms) {
  if (!arms.IsDefined())
    fail(at, arms, "arms",
         "expected a list of 2 to " + std::to_string(sim::kMaxArms) +
             " arms (each a map with name, model, base, initial_q_deg)");
  if (!arms.IsSequence() || arms.size() < 2 || arms.size() > static_cast<std::size_t>(sim::kMaxArms))
    fail(at, arms, "arms",
         "expected a list of 2 to " + std::to_string(sim::kMaxArms) + " arms, got " + describe(arms));
  static const std::regex identifier("[A-Za-z][A-Za-z0-9_]{0,31}");
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const YAML::Node entry = arms[i];
    const std::string field = "arms[" + std::to_string(i + 1) + "]";
    if (!entry.IsMap())
      fail(at, entry, field, "expected a map (name, model, base, initial_q_deg), got " + describe(entry));
    const YAML::Node name = entry["name"];
    if (!name.IsDefined()) fail(at, entry, field + ".name", "every arm needs a name");
    if (!name.IsScalar() || !std::regex_match(name.Scalar(), identifier))
      fail(at, name, field + ".name",
           "expected a name of letters, digits and _ starting with a letter (at most 32), got " +
               describe(name));
    for (const char* reserved : kReservedNames)
      if (name.Scalar() == reserved)
        fail(at, name, field + ".name", "'" + name.Scalar() + "' names a part of the world");
    for (const sim::CellArm& other : s.cell.arms)
      if (other.name == name.Scalar())
        fail(at, name, field + ".name", "two arms are named '" + name.Scalar() + "'");
    if (!entry["model"].IsDefined())
      fail(at, entry, "arms." + name.Scalar() + ".model", "every arm needs its model");
    sim::CellArm arm;
    arm.name = name.Scalar();
    s.cell.arms.push_back(arm);
    s.arm_settings.emplace_back();
  }
  for (std::size_t i = 0; i < arms.size(); ++i) {
    std::vector<std::pair<std::string, YAML::Node>> values;
    leaves(arms[i], "arms." + s.cell.arms[i].name, values, at);
    for (const auto& [key, node] : values)
      if (key != "arms." + s.cell.arms[i].name + ".name") setArmField(s, at, key, node);
  }
}

// The listed members against the cell: one per tension, arms it has, each pair once, and a linkage the grasp
// library can solve with.
void checkMembers(const Scenario& s) {
  const int n = static_cast<int>(s.cell.arms.size());
  const auto fail = [&](const std::string& why) { throw InputError(s.source, 0, "controller.members", why); };
  if (static_cast<int>(s.loop.members.size()) != memberCount(s))
    fail("expected " + std::to_string(memberCount(s)) + " members for " + std::to_string(n) + " arms, got " +
         std::to_string(s.loop.members.size()));
  std::vector<std::array<int, 2>> seen;
  for (const auto& [a, b] : s.loop.members) {
    const std::string pair = "[" + std::to_string(a + 1) + ", " + std::to_string(b + 1) + "]";
    if (a >= n || b >= n) fail(pair + ": the cell has " + std::to_string(n) + " arms");
    if (a == b) fail(pair + ": a member joins two different arms");
    if (std::find(seen.begin(), seen.end(), std::array<int, 2>{a, b}) != seen.end())
      fail(pair + ": listed twice");
    seen.push_back({a, b});
  }
  try {
    const grasp::GraspMatrix<grasp::kDynamic> linkage(
        control::initialLayout<grasp::kDynamic>(n, s.loop.members));
  } catch (const grasp::GraspError& e) {
    fail(std::string("these members do not make a linkage the grasp library can solve: ") + e.what());
  }
}

// An arm given by its URDF: its MJCF written (io/urdf_arm.hpp) with the grasp frame the scenario names, and
// the names of the model's parts that follow from it.
void fromUrdf(const std::string& source, sim::CellArm& arm, const ArmSettings& x) {
  const std::string field = "arms." + arm.name;
  if (x.grasp_frame_body.empty())
    throw InputError(source, 0, field + ".grasp_frame.body",
                     "a URDF has no grasp frame: name the link it is on (grasp_frame: {body, position, rpy_deg})");
  UrdfGraspFrame frame;
  frame.body = x.grasp_frame_body;
  frame.position = x.grasp_frame_position;
  frame.rotation = fromRpyDeg(x.grasp_frame_rpy_deg);
  frame.site = arm.names.grasp_site;
  if (!x.gripper_named && !urdfHasJoint(arm.model_file, arm.names.gripper_joint)) arm.names.gripper_joint.clear();
  if (!x.wrist_named) arm.names.wrist_site.clear();  // a URDF carries no force/torque sensor
  arm.names.end_effector_body = frame.body;
  arm.model_file = urdfArmFile(arm.model_file, frame, field);
}

// Arm i against its model (names, joint count, sizes), its q0 in the model's joint order (unless it is to be
// solved: returns true), its posture; an arm from a URDF first written as MJCF.
bool checkArm(Scenario& s, std::size_t i) {
  const std::string& source = s.source;
  sim::CellArm& arm = s.cell.arms[i];
  const ArmSettings& x = s.arm_settings[i];
  const std::string field = "arms." + arm.name;
  if (isUrdf(arm.model_file)) fromUrdf(source, arm, s.arm_settings[i]);
  std::unique_ptr<model::RobotModel> robot;
  try {
    robot = std::make_unique<model::RobotModel>(arm.model_file, Eigen::Isometry3d::Identity(),
                                                Eigen::Vector3d(0, 0, -9.8), arm.names);
  } catch (const model::ModelError& e) {
    throw InputError(source, 0, field, e.what());
  }
  const mjModel* m = robot->mj();
  if (arm.torque_limits.size() > 1 && arm.torque_limits.size() != robot->dof())
    throw InputError(source, 0, field + ".torque_limit",
                     "expected one number or " + std::to_string(robot->dof()) + " (one per joint of " +
                         fs::path(arm.model_file).filename().string() + ", the gripper's last), got " +
                         std::to_string(arm.torque_limits.size()));
  const int arm_joints = robot->armDof();
  const bool solve = x.initial_q_deg.size() == 0 && sim::graspOf(s.cell.object, arm.name);
  if (x.initial_q_deg.size() != arm_joints && !solve)
    throw InputError(
        source, 0, field + ".initial_q_deg",
        "expected " + std::to_string(arm_joints) + " numbers (deg, one per arm joint of " +
            fs::path(arm.model_file).filename().string() + "), got " +
            (x.initial_q_deg.size() == 0 ? std::string("none (or declare its grasp in object.grasps)")
                                         : std::to_string(x.initial_q_deg.size())));
  arm.q0.resize(robot->dof());
  for (int j = 0, k = 0; j < robot->dof() && !solve; ++j) {
    if (robot->isFinger(j)) {
      arm.q0[j] = x.initial_gripper;
      continue;
    }
    const bool hinge = m->jnt_type[m->dof_jntid[j]] == mjJNT_HINGE;
    arm.q0[j] = hinge ? x.initial_q_deg[k++] * kDeg : x.initial_q_deg[k++];
  }
  if (x.posture_deg.size() != 0) {
    if (x.posture_deg.size() != arm_joints)
      throw InputError(source, 0, field + ".posture_deg",
                       "expected " + std::to_string(arm_joints) + " numbers (deg, one per arm joint of " +
                           fs::path(arm.model_file).filename().string() + "), got " +
                           std::to_string(x.posture_deg.size()));
    if (s.loop.postures.size() < s.cell.arms.size()) s.loop.postures.resize(s.cell.arms.size());
    model::ArmVector& posture = s.loop.postures[i];
    posture.resize(arm_joints);
    for (int j = 0; j < arm_joints; ++j)
      posture[j] = m->jnt_type[m->dof_jntid[j]] == mjJNT_HINGE ? x.posture_deg[j] * kDeg : x.posture_deg[j];
  }
  for (std::size_t k = 0; k < i; ++k)
    if ((s.cell.arms[k].p_WB - arm.p_WB).norm() < 0.05)
      throw InputError(
          source, 0, field + ".base.position",
          "the bases of '" + s.cell.arms[k].name + "' and '" + arm.name + "' are less than 5 cm apart");
  return solve;
}

// The object's shape, the setpoint's sizes against the cell, the members, the trajectory's path.
void checkSetpoint(const Scenario& s) {
  const std::string& source = s.source;
  const sim::CellObject& o = s.cell.object;
  if (o.shape == sim::ObjectShape::kCylinder && o.size.x() != o.size.y())
    throw InputError(source, 0, "object.size", "a cylinder's size is [diameter, diameter, length]");
  if (s.setpoint.internal_moments.size() != 0 && s.setpoint.internal_moments.size() != internalMomentCount(s))  // set before the arms were known
    throw InputError(source, 0, "controller.internal_moments",
                     "expected " + std::to_string(internalMomentCount(s)) + " numbers for " +
                         std::to_string(s.cell.arms.size()) + " arms, got " +
                         std::to_string(s.setpoint.internal_moments.size()));
  const auto tensions = s.setpoint.internal_tensions.size();
  if (tensions != 1 && tensions != memberCount(s))  // a list given before the arms were known
    throw InputError(source, 0, "controller.internal_tension",
                     "expected one number or " + std::to_string(memberCount(s)) + " (one per member) for " +
                         std::to_string(s.cell.arms.size()) + " arms, got " + std::to_string(tensions));
  if (!s.loop.members.empty()) checkMembers(s);
  const control::TrajectoryConfig& path = s.setpoint.trajectory;
  if (path.type == control::TrajectoryType::kWaypoints &&
      (!path.path || path.path->kind() != control::PosePath::Kind::kWaypoints))
    throw InputError(source, 0, "trajectory.waypoints", "trajectory.type waypoints needs a list of waypoints");
  if (path.type == control::TrajectoryType::kFile &&
      (!path.path || path.path->kind() != control::PosePath::Kind::kSamples))
    throw InputError(source, 0, "trajectory.file", "trajectory.type file needs a CSV file of poses");
}

// Turns what the scenario says into the loop's configuration: every arm checked against its model (names,
// joint count), its q0 in the model's joint order or solved onto its grasp, the world composed.
// No support may stand on an arm's base: within 5 cm of its box, the base is inside the table.
void checkEnvironment(const Scenario& s) {
  for (std::size_t k = 0; k < s.cell.environment.size(); ++k)
    for (const sim::CellArm& arm : s.cell.arms)
      if (sim::insideSupport(s.cell.environment[k], arm.p_WB, 0.05))
        throw InputError(s.source, 0, "environment[" + std::to_string(k + 1) + "]",
                         "the support '" + s.cell.environment[k].name + "' overlaps arm " + arm.name +
                             "'s base at [" + num(arm.p_WB.x()) + ", " + num(arm.p_WB.y()) + ", " +
                             num(arm.p_WB.z()) + "]: expected every base 5 cm clear of every support");
}

// A pick and place's plan in the controller's frame (the object's COM): each arm's grasp, the place, the
// carry poses; the setpoint's trajectory becomes the object path it plans (what the feasibility check and
// the solved poses follow).
void planTask(Scenario& s) {
  control::PickPlaceTask& task = s.loop.task;
  if (task.type != control::TaskType::kPickAndPlace) return;
  const sim::CellObject& object = s.cell.object;
  task.X_CG.clear();
  const Eigen::Vector3d com = sim::objectMassProperties(object).com;
  for (const sim::CellArm& arm : s.cell.arms) {
    const sim::ObjectGrasp* grasp = sim::graspOf(object, arm.name);
    if (!grasp)
      throw InputError(s.source, 0, "object.grasps." + arm.name,
                       "task.type pick_and_place needs every arm's grasp declared; '" + arm.name + "' has none");
    task.X_CG.push_back(Eigen::Translation3d(-com) * grasp->X_OG);
  }
  if (!s.task.place_WO)
    throw InputError(s.source, 0, "task.place.position",
                     "task.type pick_and_place needs the place: expected task.place.position [x, y, z] (m, world)");
  task.place_p_WC = *s.task.place_WO * com;
  task.place_q_WO = Eigen::Quaterniond(s.task.place_WO->linear());
  task.carry = s.task.carry;
  for (control::PoseSample& c : task.carry) c.p_WO += c.q_WO * com;
  s.setpoint.trajectory = control::plannedObjectPath(task, sim::objectPose(object) * Eigen::Translation3d(com));
}

// A scheme's settings: a pick and place and the minimum-norm distribution only where they apply (refused
// elsewhere); the internal force modes where the scheme has internal forces: the optimal ones are the augmented
// object's, the sensed loop (internal force PI, slip reflex) also the object impedance's; the others run
// without them (they control no internal force to feed back), whatever the scenario says.
void checkScheme(Scenario& s) {
  control::ControllerGains& g = s.loop.gains;
  g.load_distribution = s.load_distribution.value_or(g.scheme == control::Scheme::kObjectImpedance
                                                         ? control::LoadDistribution::kPseudoInverse
                                                         : control::LoadDistribution::kVirtualLinkage);
  if (g.scheme == control::Scheme::kAugmentedObject) return;
  const std::string name(control::schemeName(g.scheme));
  if (s.loop.task.type == control::TaskType::kPickAndPlace)
    throw InputError(s.source, 0, "controller.scheme",
                     name + " carries; a pick and place's load transfer is the augmented object's: "
                            "expected augmented_object (or task.type carry)");
  if (!control::distributesWrench(g.scheme) && g.load_distribution != control::LoadDistribution::kVirtualLinkage)
    throw InputError(s.source, 0, "controller.load_distribution",
                     name + " distributes no object wrench: expected virtual_linkage (pseudo_inverse applies to "
                            "augmented_object and object_impedance)");
  g.internal_forces = control::InternalForceMode::kFixed;
  if (g.scheme != control::Scheme::kObjectImpedance) g.internal_feedback = false;
}

void finish(Scenario& s) {
  checkScheme(s);
  checkEnvironment(s);
  declareGrasps(s);
  planTask(s);
  std::vector<int> to_solve;  // arms with a declared grasp and no initial pose
  for (std::size_t i = 0; i < s.cell.arms.size(); ++i)
    if (checkArm(s, i)) to_solve.push_back(static_cast<int>(i));
  checkSetpoint(s);
  if (s.setpoint.internal_moments.size() == 0) s.setpoint.internal_moments.setZero(internalMomentCount(s));
  s.solved.clear();
  for (int i : to_solve) solveArmPose(s, i);
  resolveCollisions(s, sceneOptions(s));
  checkPlaceReach(s);
  s.loop.world.arms = s.cell.arms;
  s.loop.world.scene_name = s.name + ".xml";
  s.loop.world.scene_xml = composeScene(s.cell, s.name, sceneOptions(s));
  s.loop.object.mass = s.cell.object.mass;
  s.loop.object.I_C = sim::objectMassProperties(s.cell.object).I_C;
}

}  // namespace

SceneOptions sceneOptions(const Scenario& s) {
  SceneOptions o;
  o.grasp = s.loop.world.grasp;
  o.friction = s.loop.world.friction;
  o.timestep = s.loop.world.timestep;
  o.impratio = s.loop.world.impratio;
  return o;
}

const std::vector<ScenarioField>& scenarioFields() {
  static const std::vector<ScenarioField> list = [] {
    std::vector<ScenarioField> v;
    for (const ArmField& f : armFields()) v.push_back(f.info);
    for (const Field& f : fields()) v.push_back(f.info);
    return v;
  }();
  return list;
}

void applySetting(Scenario& scenario, const std::string& assignment, const std::string& source) {
  const Origin at{source, "", false};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(source, 0, assignment, "expected key=value, e.g. controller.kp=40");
  const std::string path = assignment.substr(0, eq);
  const Field* field = findField(path);
  if (!field && path.rfind("arms.", 0) != 0)
    throw InputError(source, 0, path, "unknown setting; allowed: " + allowedPaths());
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError(source, 0, path,
                     "expected " + (field ? field->info.expected : std::string("a YAML value")) + ", got '" +
                         assignment.substr(eq + 1) + "'");
  }
  if (field)
    field->set(scenario, at, value, path);
  else
    setArmField(scenario, at, path, value);
}

Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario s;
  s.source = path;
  s.log.source = path;
  s.name = fs::path(path).stem().string();
  const Origin at{path, fs::path(path).parent_path().string()};
  {
    std::ifstream file(path, std::ios::binary);
    s.text.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "", "cannot read the scenario file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
  if (!root.IsMap())
    fail(at, root, "", "expected a map of settings (arms, object, ...), got " + describe(root));
  readArms(s, at, root["arms"]);
  std::vector<std::pair<std::string, YAML::Node>> values;
  for (const auto& kv : root) {
    if (kv.first.IsScalar() && kv.first.Scalar() == "arms") continue;
    YAML::Node one;
    one[kv.first] = kv.second;
    leaves(one, "", values, at);
  }
  for (const auto& [key, node] : values) {
    const Field* field = findField(key);
    if (!field) fail(at, node, key, "unknown setting; allowed: arms, " + allowedPaths());
    field->set(s, at, node, key);
  }
  for (const std::string& o : overrides) applySetting(s, o, "--set");
  s.overrides = overrides;
  finish(s);
  return s;
}

LogContext logContext(const Scenario& s) {
  LogContext c;
  c.scenario_name = s.name;
  c.scenario_text = s.text;
  for (const std::string& o : s.overrides) c.overrides += o + "\n";
  c.scene_xml = s.loop.world.scene_xml;
  return c;
}

}  // namespace coopmanip::io
