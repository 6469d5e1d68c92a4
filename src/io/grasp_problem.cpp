#include "io/grasp_problem.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <sstream>

#include "io/input_error.hpp"

namespace coopmanip::io {

namespace {

// Reads typed values out of YAML nodes, raising InputError with the node's line and the field's path.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& problem) const {
    const int line = node.IsDefined() && node.Mark().line >= 0 ? node.Mark().line + 1 : 0;
    throw InputError(source_, line, field, problem);
  }

  static std::string describe(const YAML::Node& node) {
    if (!node.IsDefined() || node.IsNull()) return "nothing";
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a list of " + std::to_string(node.size());
    return "a map";
  }

  void onlyKeys(const YAML::Node& map, const std::string& field, std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) fail(map, field, "expected a map, got " + describe(map));
    for (const auto& kv : map) {
      const std::string key = kv.first.Scalar();
      bool known = false;
      std::string list;
      for (const char* a : allowed) {
        known = known || key == a;
        list += (list.empty() ? "" : ", ") + std::string(a);
      }
      if (!known) fail(kv.first, field.empty() ? key : field + "." + key, "unknown key (expected one of: " + list + ")");
    }
  }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(node, field, "expected a number, got " + describe(node));
    double v;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, field, "expected a number, got " + describe(node));
    }
    if (!std::isfinite(v)) fail(node, field, "expected a finite number, got " + describe(node));
    return v;
  }

  long integer(const YAML::Node& node, const std::string& field, const std::string& expected) const {
    if (!node.IsScalar()) fail(node, field, "expected " + expected + ", got " + describe(node));
    try {
      return node.as<long>();
    } catch (const YAML::Exception&) {
      fail(node, field, "expected " + expected + ", got " + describe(node));
    }
  }

  Eigen::VectorXd numbers(const YAML::Node& node, const std::string& field, long expected,
                          const std::string& what) const {
    if (!node.IsSequence()) fail(node, field, "expected a list of " + what + ", got " + describe(node));
    if (expected >= 0 && static_cast<long>(node.size()) != expected)
      fail(node, field, "expected " + what + ", got " + std::to_string(node.size()));
    Eigen::VectorXd v(node.size());
    for (std::size_t i = 0; i < node.size(); ++i)
      v(static_cast<Eigen::Index>(i)) = number(node[i], field + "[" + std::to_string(i + 1) + "]");
    return v;
  }

  Eigen::Vector3d vector3(const YAML::Node& node, const std::string& field) const {
    return numbers(node, field, 3, "3 numbers [x, y, z]");
  }

 private:
  std::string source_;
};

// UTF-8 (well-formed, no overlong forms or surrogates) without control characters, and not empty.
bool isPlainText(const std::string& text) {
  if (text.empty()) return false;
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = p + text.size();
  while (p < end) {
    const unsigned char c = *p;
    int more = 0;
    std::uint32_t code = 0;
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) return false;
      ++p;
      continue;
    } else if ((c & 0xe0) == 0xc0) {
      more = 1, code = c & 0x1f;
    } else if ((c & 0xf0) == 0xe0) {
      more = 2, code = c & 0x0f;
    } else if ((c & 0xf8) == 0xf0) {
      more = 3, code = c & 0x07;
    } else {
      return false;
    }
    if (end - p <= more) return false;
    for (int k = 1; k <= more; ++k) {
      if ((p[k] & 0xc0) != 0x80) return false;
      code = (code << 6) | (p[k] & 0x3f);
    }
    static constexpr std::uint32_t kSmallest[] = {0, 0x80, 0x800, 0x10000};
    if (code < kSmallest[more] || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff) || code < 0xa0)
      return false;
    p += more + 1;
  }
  return true;
}

// grasps: each a name, a position, optionally a z axis and the arm's DOF (all or none of the last two).
void readGrasps(const Reader& in, const YAML::Node& root, GraspProblem& problem) {
  const YAML::Node grasps = root["grasps"];
  if (!grasps) in.fail(root, "grasps", "missing; expected a list of at least 2 grasps");
  if (!grasps.IsSequence() || grasps.size() < 2)
    in.fail(grasps, "grasps", "expected a list of at least 2 grasps, got " + Reader::describe(grasps));
  const int n = static_cast<int>(grasps.size());
  problem.layout.p_W.resize(3, n);
  Eigen::Matrix3Xd z(3, n);
  int with_z = 0;
  for (int i = 0; i < n; ++i) {
    const YAML::Node g = grasps[i];
    const std::string field = "grasps[" + std::to_string(i + 1) + "]";
    in.onlyKeys(g, field, {"name", "position", "z_axis", "arm_dof"});
    problem.names.push_back(g["name"] ? g["name"].Scalar() : "grasp" + std::to_string(i + 1));
    if (g["name"] && !g["name"].IsScalar()) in.fail(g["name"], field + ".name", "expected a string");
    // Names go into the text and JSON reports: UTF-8 text of a line's length, no control characters.
    if (!isPlainText(problem.names.back()) || problem.names.back().size() > 64)
      in.fail(g["name"], field + ".name", "expected a name of 1 to 64 characters of UTF-8 text");
    if (!g["position"]) in.fail(g, field + ".position", "missing; expected 3 numbers [x, y, z] (m)");
    problem.layout.p_W.col(i) = in.vector3(g["position"], field + ".position");
    if (g["z_axis"]) {
      z.col(i) = in.vector3(g["z_axis"], field + ".z_axis");
      if (z.col(i).norm() == 0.0) in.fail(g["z_axis"], field + ".z_axis", "expected a nonzero direction, got [0, 0, 0]");
      ++with_z;
    }
    if (g["arm_dof"]) {
      const long dof = in.integer(g["arm_dof"], field + ".arm_dof", "an integer from 6 to 1000");
      if (dof < 6 || dof > 1000)
        in.fail(g["arm_dof"], field + ".arm_dof",
                "expected an integer from 6 to 1000 (an arm that holds a rigid grasp has at least 6), got " +
                    std::to_string(dof));
      problem.arm_dof.push_back(static_cast<int>(dof));
    }
  }
  if (with_z != 0 && with_z != n)
    in.fail(grasps, "grasps", "z_axis given for " + std::to_string(with_z) + " of " + std::to_string(n) +
                                  " grasps; give it for all or none");
  if (with_z == n) problem.layout.z_W = z;
  if (!problem.arm_dof.empty() && static_cast<int>(problem.arm_dof.size()) != n)
    in.fail(grasps, "grasps", "arm_dof given for " + std::to_string(problem.arm_dof.size()) + " of " +
                                  std::to_string(n) + " grasps; give it for all or none");
}

// members: 1-based pairs [i, j], one per member (3N - 6, or 1 for two grasps); absent: the library's.
void readMembers(const Reader& in, const YAML::Node& root, int n, const std::string& member_rule,
                 GraspProblem& problem) {
  const int member_count = grasp::memberCount(n);
  if (const YAML::Node members = root["members"]) {
    if (!members.IsSequence() || static_cast<int>(members.size()) != member_count)
      in.fail(members, "members", "expected a list of " + member_rule + " pairs [i, j], got " +
                                      Reader::describe(members));
    Eigen::Matrix2Xi pairs(2, member_count);
    for (int k = 0; k < member_count; ++k) {
      const std::string field = "members[" + std::to_string(k + 1) + "]";
      const YAML::Node pair = members[k];
      if (!pair.IsSequence() || pair.size() != 2)
        in.fail(pair, field, "expected a pair [i, j] of grasp numbers, got " + Reader::describe(pair));
      for (int e = 0; e < 2; ++e) {
        const long g = in.integer(pair[e], field, "grasp numbers from 1 to " + std::to_string(n));
        if (g < 1 || g > n)
          in.fail(pair[e], field, "expected grasp numbers from 1 to " + std::to_string(n) + ", got " + std::to_string(g));
        pairs(e, k) = static_cast<int>(g - 1);
      }
    }
    problem.layout.members = pairs;
  }
}

// internal: the tensions (one for all, or one per member) and the internal moments.
void readInternal(const Reader& in, const YAML::Node& root, int n, const std::string& member_rule,
                  GraspProblem& problem) {
  const int member_count = grasp::memberCount(n);
  const int moment_count = grasp::internalMomentCount(n);
  problem.tensions = Eigen::VectorXd::Zero(member_count);
  problem.internal_moments = Eigen::VectorXd::Zero(moment_count);
  if (const YAML::Node internal = root["internal"]) {
    in.onlyKeys(internal, "internal", {"tensions", "moments"});
    if (const YAML::Node t = internal["tensions"]) {
      if (t.IsScalar())
        problem.tensions.setConstant(in.number(t, "internal.tensions"));
      else
        problem.tensions = in.numbers(t, "internal.tensions", member_count,
                                      std::to_string(member_count) + " numbers (one per member: " + member_rule +
                                          ") or one number for all");
    }
    if (const YAML::Node m = internal["moments"])
      problem.internal_moments =
          in.numbers(m, "internal.moments", moment_count,
                     std::to_string(moment_count) + " numbers (" + (n == 2 ? "5 for 2 grasps" : "3N for N >= 3") + ")");
  }
}

}  // namespace

GraspProblem parseGraspProblem(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source, e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
  const Reader in(source);
  if (!root.IsDefined() || root.IsNull()) in.fail(root, "", "the file is empty; expected a map with 'grasps'");
  in.onlyKeys(root, "", {"reference", "grasps", "members", "resultant", "internal"});

  GraspProblem problem;
  problem.source = source;
  readGrasps(in, root, problem);
  const int n = static_cast<int>(problem.names.size());
  if (root["reference"]) problem.layout.p_WO = in.vector3(root["reference"], "reference");
  const int member_count = grasp::memberCount(n);
  const std::string member_rule = n == 2 ? "1 for 2 grasps" : "3N - 6 = " + std::to_string(member_count) +
                                                                 " for " + std::to_string(n) + " grasps";
  readMembers(in, root, n, member_rule, problem);
  if (const YAML::Node r = root["resultant"]) {
    in.onlyKeys(r, "resultant", {"force", "moment"});
    if (r["force"]) problem.resultant.head<3>() = in.vector3(r["force"], "resultant.force");
    if (r["moment"]) problem.resultant.tail<3>() = in.vector3(r["moment"], "resultant.moment");
  }
  readInternal(in, root, n, member_rule, problem);
  return problem;
}

GraspProblem loadGraspProblem(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw InputError(path, 0, "", "cannot read the file");
  std::stringstream text;
  text << file.rdbuf();
  return parseGraspProblem(text.str(), path);
}

}  // namespace coopmanip::io
