#include "io/grasp_report.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

namespace coopmanip::io {

namespace {

using grasp::kDynamic;

std::string num(double v, const char* format = "%.4f") {
  if (v == 0.0 || std::abs(v) < 5e-13) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  std::string s = buf;
  if (s.find('.') != std::string::npos && s.find('e') == std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  return s == "-0" ? "0" : s;
}

std::string vec(const Eigen::VectorXd& v) {
  std::string out = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + num(v(i));
  return out + ")";
}

std::string pad(const std::string& s, std::size_t width, bool right = true) {
  // Width in code points, so that UTF-8 labels line up.
  std::size_t points = 0;
  for (unsigned char c : s) points += (c & 0xC0) != 0x80;
  if (points >= width) return s;
  return right ? std::string(width - points, ' ') + s : s + std::string(width - points, ' ');
}

std::string subscript(int k) {
  static const char* digits[] = {"₀", "₁", "₂", "₃", "₄", "₅", "₆", "₇", "₈", "₉"};
  std::string out;
  for (char c : std::to_string(k)) out += digits[c - '0'];
  return out;
}

// "f1x f1y f1z f2x ..." labels for a stacked vector of n grasps.
std::vector<std::string> stackedLabels(const std::string& symbol, int n) {
  std::vector<std::string> out;
  for (int i = 1; i <= n; ++i)
    for (const char* axis : {"x", "y", "z"}) out.push_back(symbol + std::to_string(i) + axis);
  return out;
}

std::vector<std::string> indexedLabels(const std::string& symbol, int count) {
  std::vector<std::string> out;
  for (int i = 1; i <= count; ++i) out.push_back(symbol + std::to_string(i));
  return out;
}

void printMatrix(std::ostream& os, const std::string& title, const Eigen::MatrixXd& M,
                 const std::vector<std::string>& rows, const std::vector<std::string>& cols) {
  os << title << " (" << M.rows() << "×" << M.cols() << ")\n";
  std::vector<std::vector<std::string>> cells(M.rows(), std::vector<std::string>(M.cols()));
  std::size_t width = 4;
  for (const auto& c : cols) width = std::max(width, c.size());
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) {
      cells[i][j] = num(M(i, j));
      width = std::max(width, cells[i][j].size());
    }
  std::size_t label = 0;
  for (const auto& r : rows) label = std::max(label, r.size());
  os << "  " << std::string(label, ' ');
  for (const auto& c : cols) os << ' ' << pad(c, width);
  os << '\n';
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    os << "  " << pad(rows[i], label, false);
    for (Eigen::Index j = 0; j < M.cols(); ++j) os << ' ' << pad(cells[i][j], width);
    os << '\n';
  }
  os << '\n';
}

nlohmann::json rowsOf(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j) + 0.0);  // + 0.0: no "-0.0"
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::json arrayOf(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i) + 0.0);
  return a;
}

std::string joinInts(const std::vector<int>& v) {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + std::to_string(v[i]);
  return out;
}

}  // namespace

GraspAnalysis analyse(const GraspProblem& problem) {
  GraspAnalysis a{problem, grasp::GraspMatrix<kDynamic>(problem.layout), {}, {}, {}, {}, {}, std::nullopt};
  a.grasp.solve(problem.resultant, problem.tensions, problem.internal_moments, a.f_W, a.m_W);
  a.grasp.decompose(a.f_W, a.m_W, a.resultant_back, a.tensions_back, a.moments_back);
  if (!problem.arm_dof.empty()) a.mobility = grasp::mobility(problem.arm_dof);
  return a;
}

namespace {

// The grasps, their reference point, the members and (two grasps) the bending axes.
void reportLayout(std::ostringstream& os, const GraspAnalysis& a) {
  const auto& g = a.grasp;
  const auto& names = a.problem.names;
  const int n = g.graspCount(), members = g.memberCount();
  os << "Virtual linkage analysis of " << a.problem.source << "\n";
  os << n << " grasps; reference point O = " << vec(g.reference()) << " m"
     << (a.problem.layout.p_WO ? "" : " (centroid of the grasp points)") << "\n\n";

  os << "   #  " << pad("name", 10, false) << pad("position p_i (m)", 30, false) << "r_i = p_i - O (m)\n";
  for (int i = 0; i < n; ++i)
    os << pad(std::to_string(i + 1), 4) << "  " << pad(names[i], 10, false)
       << pad(vec(g.points().col(i)), 30, false) << vec(g.points().col(i) - g.reference()) << "\n";
  os << "\nVirtual members (t > 0 pulls the grasps apart: tension; t < 0 is compression):\n";
  for (int k = 0; k < members; ++k) {
    const int i = g.members()(0, k), j = g.members()(1, k);
    std::string pair = "(";  // built by appending: GCC 12 warns falsely (-Wrestrict) on "(" + std::string
    pair.append(std::to_string(i + 1)).append(",").append(std::to_string(j + 1)).append(")");
    std::string t = "t";
    t.append(std::to_string(k + 1));
    os << pad(t, 6) << "  " << pad(pair, 8, false)
       << pad(names[i] + "-" + names[j], 20, false) << "e" << subscript(i + 1) << subscript(j + 1) << " = "
       << pad(vec(g.memberDirections().col(k)), 28, false) << "|p_j - p_i| = "
       << num((g.points().col(j) - g.points().col(i)).norm()) << " m\n";
  }
  if (n == 2) {
    os << "\nBending axes (unit, perpendicular to e₁₂"
       << (a.problem.layout.z_W ? ", from the grasps' z_axis" : ", canonical: no z_axis given") << "):\n";
    for (int i = 0; i < 2; ++i)
      os << "  grasp " << i + 1 << ": z" << subscript(i + 1) << " = " << vec(g.bendingAxesZ().col(i)) << "   y"
         << subscript(i + 1) << " = z" << subscript(i + 1) << " × " << (i == 0 ? "e₁₂" : "(-e₁₂)") << " = "
         << vec(g.bendingAxesY().col(i)) << "\n";
  }
}

// G in symbols, with its blocks' sizes.
void reportSymbolic(std::ostringstream& os, const GraspAnalysis& a) {
  const auto& g = a.grasp;
  const int n = g.graspCount(), members = g.memberCount(), moments = g.internalMomentCount();
  // The symbolic form and the block dimensions.
  const std::string n3 = std::to_string(3 * n), n6 = std::to_string(6 * n), M = std::to_string(members),
                    K = std::to_string(moments);
  auto stack = [&](const std::string& symbol) {  // [f₁ f₂ f₃], or [f₁ … f₁₂] for many grasps
    if (n > 3) return "[" + symbol + "₁ … " + symbol + subscript(n) + "]";
    std::string out = "[";
    for (int i = 1; i <= n; ++i) out += (i > 1 ? " " : "") + symbol + subscript(i);
    return out + "]";
  };
  std::string ones_I, ones_0, hats;
  for (int i = 1; i <= n; ++i) {
    ones_I += " I₃ ";
    ones_0 += " 0  ";
    hats += " r̂" + subscript(i) + " ";
  }
  os << "\nGrasp description matrix G (" << n6 << "×" << n6 << "):\n\n"
     << "  ⎡F_r⎤   ⎡ W_f  W_m ⎤         f = " << stack("f") << ": forces the arms apply (" << n3 << ")\n"
     << "  ⎢M_r⎥ = ⎢ Ē    0   ⎥ ⎡f⎤     m = " << stack("m") << ": moments the arms apply (" << n3 << ")\n"
     << "  ⎢ t ⎥   ⎣ 0    Ĩ   ⎦ ⎣m⎦     F_r, M_r: resultant about O; t: member tensions (" << M
     << "); τ: internal moments (" << K << ")\n"
     << "  ⎣ τ ⎦\n\n"
     << "  W_f = [" << ones_I << ";" << hats << "]   6×" << n3 << "   (r̂ᵢ x = rᵢ × x)\n"
     << "  W_m = [" << ones_0 << ";" << ones_I << "]   6×" << n3 << "\n";
  if (n == 2)
    os << "  Ē   = [ -e₁₂ᵀ/2   e₁₂ᵀ/2 ]   1×6   (= (EᵀE)⁻¹Eᵀ with E = [-e₁₂; e₁₂], 6×1)\n"
       << "  Ĩ   = [ e₁₂ᵀ -e₁₂ᵀ ; y₁ᵀ 0 ; z₁ᵀ 0 ; 0 y₂ᵀ ; 0 z₂ᵀ ]   5×6   (twist, then bending at each grasp)\n";
  else
    os << "  Ē   = (EᵀE)⁻¹ Eᵀ   " << M << "×" << n3 << "   (E: " << n3 << "×" << M
       << ", the column of member (i,j) is -e_ij in block i and +e_ij in block j)\n"
       << "  Ĩ   = I" << subscript(3 * n) << "   " << K << "×" << n3 << "   (all grasp moments are internal)\n";
  os << "  zero blocks: " << M << "×" << n3 << " (right of Ē) and " << K << "×" << n3 << " (left of Ĩ)\n\n";
}

// G's blocks in numbers.
void reportMatrices(std::ostringstream& os, const GraspAnalysis& a) {
  const auto& g = a.grasp;
  const int n = g.graspCount(), members = g.memberCount(), moments = g.internalMomentCount();
  const auto f_cols = stackedLabels("f", n), m_cols = stackedLabels("m", n);
  const std::vector<std::string> w_rows = {"F_rx", "F_ry", "F_rz", "M_rx", "M_ry", "M_rz"};
  printMatrix(os, "W_f", g.Wf(), w_rows, f_cols);
  printMatrix(os, "W_m", g.Wm(), w_rows, m_cols);
  printMatrix(os, "E", g.E(), f_cols, indexedLabels("t", members));
  printMatrix(os, "Ē", g.Ebar(), indexedLabels("t", members), f_cols);
  printMatrix(os, "Ĩ", g.Itilde(), indexedLabels("τ", moments), m_cols);
  os << "(the assembled G is in --json)\n\n";
}

// The requested resultant and internal forces, the grasp wrenches that make them, and G back.
void reportWrenches(std::ostringstream& os, const GraspAnalysis& a) {
  const auto& g = a.grasp;
  const auto& names = a.problem.names;
  const int n = g.graspCount();
  os << "Requested: F_r = " << vec(a.problem.resultant.head<3>()) << " N, M_r = " << vec(a.problem.resultant.tail<3>())
     << " N·m, t = " << vec(a.problem.tensions) << " N, τ = "
     << (a.problem.internal_moments.isZero(0.0) ? std::string("0") : vec(a.problem.internal_moments)) << " N·m\n\n";
  os << "Grasp wrenches (what each arm applies to the object; world axes, about its grasp point):\n";
  os << "   #  " << pad("name", 10, false) << pad("f (N)", 34, false) << "m (N·m)\n";
  for (int i = 0; i < n; ++i)
    os << pad(std::to_string(i + 1), 4) << "  " << pad(names[i], 10, false)
       << pad(vec(a.f_W.segment<3>(3 * i)), 34, false) << vec(a.m_W.segment<3>(3 * i)) << "\n";
  os << "\nRecomputed from these wrenches through G: F_r = " << vec(a.resultant_back.head<3>())
     << " N, M_r = " << vec(a.resultant_back.tail<3>()) << " N·m, t = " << vec(a.tensions_back) << " N, τ = "
     << (a.moments_back.isZero(1e-12) ? std::string("0") : vec(a.moments_back)) << " N·m\n";
}

// The cell's DOF count, when the arms' joints are given.
void reportMobility(std::ostringstream& os, const GraspAnalysis& a) {
  const auto& g = a.grasp;
  const int members = g.memberCount(), moments = g.internalMomentCount();
  if (a.mobility) {
    const auto& mob = *a.mobility;
    os << "\nMobility (rigid grasps; arms of " << joinInts(a.problem.arm_dof) << " DOF):\n"
       << "  total DOF                 " << pad(std::to_string(mob.total), 3) << "\n"
       << "  object motion             " << pad(std::to_string(mob.object), 3) << "\n"
       << "  internal forces, moments  " << pad(std::to_string(mob.internal), 3) << "   (" << members
       << " tension" << (members == 1 ? "" : "s") << " + " << moments << " internal moments = 6N - 6)\n"
       << "  redundant                 " << pad(std::to_string(mob.redundant), 3) << "   (per arm: "
       << joinInts(mob.per_arm) << "; what each arm can still move with the object held still)\n";
  }
}

}  // namespace

std::string textReport(const GraspAnalysis& a) {
  std::ostringstream os;
  reportLayout(os, a);
  reportSymbolic(os, a);
  reportMatrices(os, a);
  reportWrenches(os, a);
  reportMobility(os, a);
  return os.str();
}

nlohmann::json jsonReport(const GraspAnalysis& a) {
  const auto& g = a.grasp;
  nlohmann::json j;
  j["n"] = g.graspCount();
  j["reference"] = arrayOf(g.reference());
  nlohmann::json members = nlohmann::json::array();
  for (int k = 0; k < g.memberCount(); ++k) members.push_back({g.members()(0, k) + 1, g.members()(1, k) + 1});
  j["members"] = members;
  j["W"] = rowsOf(g.W());
  j["E"] = rowsOf(g.E());
  j["Ebar"] = rowsOf(g.Ebar());
  j["Itilde"] = rowsOf(g.Itilde());
  j["G"] = rowsOf(g.G());
  nlohmann::json wrenches = nlohmann::json::array();
  for (int i = 0; i < g.graspCount(); ++i)
    wrenches.push_back({{"name", a.problem.names[i]},
                        {"position", arrayOf(g.points().col(i))},
                        {"force", arrayOf(a.f_W.segment<3>(3 * i))},
                        {"moment", arrayOf(a.m_W.segment<3>(3 * i))}});
  j["wrenches"] = wrenches;
  j["resultant"] = {{"force", arrayOf(a.resultant_back.head<3>())}, {"moment", arrayOf(a.resultant_back.tail<3>())}};
  j["internal"] = {{"tensions", arrayOf(a.tensions_back)}, {"moments", arrayOf(a.moments_back)}};
  if (a.mobility)
    j["mobility"] = {{"total", a.mobility->total},
                     {"object", a.mobility->object},
                     {"internal", a.mobility->internal},
                     {"redundant", a.mobility->redundant},
                     {"per_arm", a.mobility->per_arm}};
  return j;
}

}  // namespace coopmanip::io
