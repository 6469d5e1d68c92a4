#include "io/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numbers>
#include <sstream>

#include "io/input_error.hpp"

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

Field fileField(std::string path, std::function<void(Scenario&, const std::string&)> apply) {
  std::string expected = "a path to an MJCF file (relative to the scenario file)";
  return {{path, expected}, [=](Scenario& s, const Origin& at, const YAML::Node& n, const std::string& f) {
            if (!n.IsScalar() || n.Scalar().empty())
              fail(at, n, f, "expected " + expected + ", got " + describe(n));
            fs::path p(n.Scalar());
            if (p.is_relative() && !at.base_dir.empty()) p = fs::path(at.base_dir) / p;
            if (!fs::is_regular_file(p)) fail(at, n, f, "no such file: " + p.string());
            apply(s, p.lexically_normal().string());
          }};
}

constexpr double kDeg = std::numbers::pi / 180.0;

Field armField(int arm) {
  const std::string name = "robot" + std::to_string(arm + 1);
  return vectorField("arms." + name + ".initial_q_deg", 6, -720, 720, "(deg, the six arm joints)",
                     [arm](Scenario& s, const Eigen::VectorXd& v) {
                       for (int j = 0; j < 6; ++j) s.loop.q0[arm][j] = v[j] * kDeg;
                     });
}

Field gripperField(int arm) {
  const std::string name = "robot" + std::to_string(arm + 1);
  return numberField("arms." + name + ".initial_gripper", -0.005, 0.068, "m",
                     [arm](Scenario& s, double v) { s.loop.q0[arm][6] = v; });
}

const std::vector<Field>& fields() {
  static const std::vector<Field> table = [] {
    std::vector<Field> f;
    f.push_back(fileField("scene", [](Scenario& s, const std::string& p) { s.loop.world.scene_file = p; }));
    f.push_back(fileField("arm_model", [](Scenario& s, const std::string& p) { s.loop.arm_file = p; }));
    for (int i = 0; i < sim::kArms; ++i) {
      f.push_back(armField(i));
      f.push_back(gripperField(i));
    }
    f.push_back(numberField("object.mass", 0.01, 100, "kg", [](Scenario& s, double v) {
      s.loop.world.object_mass = v;
      s.loop.object.mass = v;
    }));
    f.push_back(vectorField("object.inertia", 3, 1e-7, 100, "[ixx, iyy, izz] (kg m^2, about the COM)",
                            [](Scenario& s, const Eigen::VectorXd& v) {
                              s.loop.object.I_C = Eigen::Vector3d(v[0], v[1], v[2]).asDiagonal();
                            }));
    f.push_back(choiceField("grasp.type", {"friction", "weld"}, [](Scenario& s, const std::string& v) {
      sim::parseGraspType(v, s.loop.world.grasp);
    }));
    f.push_back(numberField("contact.friction", 0.01, 5, "sliding friction of pads and object",
                            [](Scenario& s, double v) { s.loop.world.friction = v; }));
    f.push_back(numberField("contact.impratio", 0.1, 100, "friction-to-normal impedance ratio of the solver",
                            [](Scenario& s, double v) { s.loop.world.impratio = v; }));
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
    f.push_back(numberField("controller.internal_tension", -1000, 1000, "N, negative is compression",
                            [](Scenario& s, double v) { s.setpoint.internal_tension = v; }));
    f.push_back(vectorField("controller.internal_moments", 5, -1000, 1000,
                            "(N m: twist, then bending y1, z1, y2, z2)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.setpoint.internal_moments = v; }));
    f.push_back(numberField("controller.velocity_filter", 0, 1, "s, time constant",
                            [](Scenario& s, double v) { s.loop.gains.velocity_filter = v; }));
    f.push_back(numberField("stabilise.damping", 0, 1000, "1/s",
                            [](Scenario& s, double v) { s.loop.gains.stabilise_damping = v; }));
    f.push_back(numberField("stabilise.speed", 0, 10, "m/s, gripper",
                            [](Scenario& s, double v) { s.loop.gains.stabilise_speed = v; }));
    f.push_back(integerField("stabilise.cycles", 0, 1000000, [](Scenario& s, long v) {
      s.loop.gains.stabilise_cycles = static_cast<int>(v);
    }));
    f.push_back(choiceField("trajectory.type", {"sine", "hold", "circle_xy", "circle_yz", "point_to_point"},
                            [](Scenario& s, const std::string& v) {
                              control::parseTrajectoryType(v, s.setpoint.trajectory.type);
                            }));
    f.push_back(vectorField("trajectory.center", 3, -5, 5, "[x, y, z] (m, world)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.setpoint.trajectory.center = v; }));
    f.push_back(numberField("trajectory.amplitude", 0, 2, "m",
                            [](Scenario& s, double v) { s.setpoint.trajectory.amplitude = v; }));
    f.push_back(numberField("trajectory.period", 0.1, 3600, "s",
                            [](Scenario& s, double v) { s.setpoint.trajectory.period = v; }));
    f.push_back(vectorField("trajectory.target", 3, -5, 5, "[x, y, z] (m, world; point_to_point)",
                            [](Scenario& s, const Eigen::VectorXd& v) { s.setpoint.trajectory.target = v; }));
    f.push_back(numberField("safety.torque_limit", 0.001, 1e6, "N m",
                            [](Scenario& s, double v) { s.loop.safety.torque_limit = v; }));
    f.push_back(numberField("safety.safe_damping", 0, 1000, "1/s",
                            [](Scenario& s, double v) { s.loop.gains.safe_damping = v; }));
    f.push_back(numberField("safety.drop_gripper_q", -0.005, 0.068, "m",
                            [](Scenario& s, double v) { s.loop.safety.drop_gripper_q = v; }));
    f.push_back(numberField("safety.max_slip", 0.0001, 1, "m, of a grasp point on the object",
                            [](Scenario& s, double v) { s.loop.safety.max_slip = v; }));
    return f;
  }();
  return table;
}

std::string allowedPaths() {
  std::string out;
  for (const Field& f : fields()) out += (out.empty() ? "" : ", ") + f.info.path;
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
  if (node.IsMap()) {
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(at, kv.first, prefix, "expected a key, got " + describe(kv.first));
      leaves(kv.second, prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar(), out, at);
    }
    return;
  }
  out.emplace_back(prefix, node);
}

}  // namespace

const std::vector<ScenarioField>& scenarioFields() {
  static const std::vector<ScenarioField> list = [] {
    std::vector<ScenarioField> v;
    for (const Field& f : fields()) v.push_back(f.info);
    return v;
  }();
  return list;
}

Scenario defaultScenario(const std::string& models_dir) {
  Scenario s;
  s.loop.world.scene_file = (fs::path(models_dir) / "two_puma_box.xml").string();
  s.loop.arm_file = (fs::path(models_dir) / "puma560_gripper.xml").string();
  const double q1[6] = {90, -22.5, 212, 90, 100, 180};
  const double q2[6] = {90, 202.5, -28, -90, 97, 180};
  model::ArmVector a(7), b(7);
  for (int j = 0; j < 6; ++j) {
    a[j] = q1[j] * kDeg;
    b[j] = q2[j] * kDeg;
  }
  a[6] = b[6] = 0.0;
  s.loop.q0 = {a, b};
  return s;
}

void applySetting(Scenario& scenario, const std::string& assignment, const std::string& source) {
  const Origin at{source, "", false};
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(source, 0, assignment, "expected key=value, e.g. controller.kp=40");
  const std::string path = assignment.substr(0, eq);
  const Field* field = findField(path);
  if (!field) throw InputError(source, 0, path, "unknown setting; allowed: " + allowedPaths());
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError(source, 0, path,
                     "expected " + field->info.expected + ", got '" + assignment.substr(eq + 1) + "'");
  }
  field->set(scenario, at, value, path);
}

Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides,
                      const std::string& models_dir) {
  Scenario s = defaultScenario(models_dir);
  s.source = path;
  s.name = fs::path(path).stem().string();
  const Origin at{path, fs::path(path).parent_path().string()};
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "", "cannot read the scenario file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
  if (root.IsDefined() && !root.IsNull()) {
    if (!root.IsMap()) fail(at, root, "", "expected a map of settings, got " + describe(root));
    std::vector<std::pair<std::string, YAML::Node>> values;
    leaves(root, "", values, at);
    for (const auto& [key, node] : values) {
      const Field* field = findField(key);
      if (!field) fail(at, node, key, "unknown setting; allowed: " + allowedPaths());
      field->set(s, at, node, key);
    }
  }
  for (const std::string& o : overrides) applySetting(s, o, "--set");
  return s;
}

}  // namespace coopmanip::io
