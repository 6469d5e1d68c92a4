#include "io/urdf_arm.hpp"

#include <urdf_parser/urdf_parser.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <unistd.h>

#include "io/input_error.hpp"

namespace coopmanip::io {

namespace fs = std::filesystem;

namespace {

std::string num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

std::string vec(double x, double y, double z) { return num(x) + " " + num(y) + " " + num(z); }

Eigen::Quaterniond quaternion(const urdf::Rotation& r) { return Eigen::Quaterniond(r.w, r.x, r.y, r.z); }

std::string quat(const Eigen::Quaterniond& q) { return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z()); }

std::string readFile(const std::string& path, const std::string& field) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, field, "cannot read the URDF");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

urdf::ModelInterfaceSharedPtr parse(const std::string& path, const std::string& field) {
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(readFile(path, field));
  if (!model || !model->getRoot()) throw InputError(path, 0, field, "not a URDF urdfdom can read (a <robot> of links and joints)");
  return model;
}

// The link's collision primitives as geoms (a mesh cannot be had from a URDF's package paths: left out).
void writeGeoms(const urdf::Link& link, std::ostringstream& out, const std::string& indent) {
  int k = 0;
  for (const urdf::CollisionSharedPtr& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    const urdf::Pose& o = c->origin;
    std::string shape;
    if (c->geometry->type == urdf::Geometry::BOX) {
      const auto& b = static_cast<const urdf::Box&>(*c->geometry);
      shape = "type=\"box\" size=\"" + vec(b.dim.x / 2, b.dim.y / 2, b.dim.z / 2) + "\"";
    } else if (c->geometry->type == urdf::Geometry::CYLINDER) {
      const auto& y = static_cast<const urdf::Cylinder&>(*c->geometry);
      shape = "type=\"cylinder\" size=\"" + num(y.radius) + " " + num(y.length / 2) + "\"";
    } else if (c->geometry->type == urdf::Geometry::SPHERE) {
      shape = "type=\"sphere\" size=\"" + num(static_cast<const urdf::Sphere&>(*c->geometry).radius) + "\"";
    } else {
      continue;
    }
    out << indent << "<geom name=\"" << link.name << "_collision_" << ++k << "\" " << shape << " pos=\""
        << vec(o.position.x, o.position.y, o.position.z) << "\" quat=\"" << quat(quaternion(o.rotation)) << "\"/>\n";
  }
}

struct Writer {
  Writer(const std::string& p, const std::string& f, const UrdfGraspFrame& g) : path(p), field(f), frame(g) {}
  const std::string& path;
  const std::string& field;
  const UrdfGraspFrame& frame;
  std::ostringstream body, motors;
  std::string velocities;
  bool frame_found = false;

  void link(const urdf::Link& l, const std::string& indent) {
    writeGeoms(l, body, indent);
    if (l.name == frame.body) {
      frame_found = true;
      body << indent << "<site name=\"" << frame.site << "\" pos=\""
           << vec(frame.position.x(), frame.position.y(), frame.position.z()) << "\" quat=\""
           << quat(frame.rotation.normalized()) << "\" size=\"0.01\" group=\"3\"/>\n";
    }
    for (const urdf::LinkSharedPtr& child : l.child_links) child_(*child, indent);
  }

  void child_(const urdf::Link& l, const std::string& indent) {
    const urdf::Joint& j = *l.parent_joint;
    const urdf::Pose& o = j.parent_to_joint_origin_transform;
    body << indent << "<body name=\"" << l.name << "\" pos=\"" << vec(o.position.x, o.position.y, o.position.z)
         << "\" quat=\"" << quat(quaternion(o.rotation)) << "\">\n";
    const std::string in = indent + "  ";
    const bool moves = j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS || j.type == urdf::Joint::PRISMATIC;
    if (j.type == urdf::Joint::FLOATING || j.type == urdf::Joint::PLANAR)
      throw InputError(path, 0, field, "joint '" + j.name + "' is " + (j.type == urdf::Joint::FLOATING ? "floating" : "planar") +
                                           ": an arm's joints are revolute, continuous, prismatic or fixed");
    if (l.inertial && l.inertial->mass > 0.0) {
      const urdf::Inertial& i = *l.inertial;
      Eigen::Matrix3d I;
      I << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
      const Eigen::Matrix3d R = quaternion(i.origin.rotation).normalized().toRotationMatrix();
      const Eigen::Matrix3d I_L = R * I * R.transpose();  // about the COM, the link's axes
      body << in << "<inertial pos=\"" << vec(i.origin.position.x, i.origin.position.y, i.origin.position.z)
           << "\" mass=\"" << num(i.mass) << "\" fullinertia=\"" << num(I_L(0, 0)) << " " << num(I_L(1, 1)) << " "
           << num(I_L(2, 2)) << " " << num(I_L(0, 1)) << " " << num(I_L(0, 2)) << " " << num(I_L(1, 2)) << "\"/>\n";
    } else if (moves) {
      throw InputError(path, 0, field, "link '" + l.name + "' has no <inertial> with a mass: joint '" + j.name +
                                           "' moves it, so it needs its mass and inertia");
    }
    if (moves) joint(j, in);
    link(l, in);
    body << indent << "</body>\n";
  }

  void joint(const urdf::Joint& j, const std::string& in) {
    const bool slide = j.type == urdf::Joint::PRISMATIC;
    body << in << "<joint name=\"" << j.name << "\" type=\"" << (slide ? "slide" : "hinge") << "\" axis=\""
         << vec(j.axis.x, j.axis.y, j.axis.z) << "\"";
    if (j.type != urdf::Joint::CONTINUOUS && j.limits && j.limits->upper > j.limits->lower)
      body << " range=\"" << num(j.limits->lower) << " " << num(j.limits->upper) << "\"";
    if (j.dynamics && j.dynamics->damping > 0.0) body << " damping=\"" << num(j.dynamics->damping) << "\"";
    body << "/>\n";
    if (j.limits && j.limits->effort > 0.0)
      motors << "    <motor name=\"" << j.name << "_motor\" joint=\"" << j.name << "\" forcerange=\""
             << num(-j.limits->effort) << " " << num(j.limits->effort) << "\"/>\n";
    velocities += (velocities.empty() ? "" : " ") + num(j.limits && j.limits->velocity > 0.0 ? j.limits->velocity : 1e10);
  }
};

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

fs::path cacheFolder() {
  std::error_code ec;
  for (const char* var : {"XDG_CACHE_HOME", "HOME"}) {
    const char* base = std::getenv(var);
    if (!base || !*base) continue;
    const fs::path dir = fs::path(base) / (std::string(var) == "HOME" ? ".cache/coopmanip/urdf" : "coopmanip/urdf");
    if (fs::create_directories(dir, ec), !ec && access(dir.c_str(), W_OK) == 0) return dir;
  }
  const fs::path dir = fs::temp_directory_path(ec) / "coopmanip-urdf";
  fs::create_directories(dir, ec);
  return dir;
}

}  // namespace

bool isUrdf(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".urdf";
}

bool urdfHasJoint(const std::string& urdf_path, const std::string& joint) {
  try {
    return static_cast<bool>(parse(urdf_path, "")->getJoint(joint));
  } catch (const InputError&) {
    return false;
  }
}

std::string urdfArmMjcf(const std::string& urdf_path, const UrdfGraspFrame& frame, const std::string& arm_field) {
  const std::string field = arm_field + ".model";
  const urdf::ModelInterfaceSharedPtr model = parse(urdf_path, field);
  Writer w(urdf_path, field, frame);
  w.link(*model->getRoot(), "    ");
  if (!w.frame_found)
    throw InputError(urdf_path, 0, arm_field + ".grasp_frame.body",
                     "no link named '" + frame.body + "' in the URDF to carry the grasp frame");
  std::ostringstream out;
  out << "<!-- " << model->getName() << ", written by coopmanip from " << fs::path(urdf_path).filename().string()
      << " (urdfdom); do not edit: the URDF is the source. -->\n"
      << "<mujoco model=\"" << model->getName() << "\">\n"
      << "  <compiler angle=\"radian\" eulerseq=\"XYZ\" autolimits=\"true\"/>\n"
      << "  <custom>\n    <numeric name=\"velocity_limits\" data=\"" << w.velocities << "\"/>\n  </custom>\n"
      << "  <worldbody>\n" << w.body.str() << "  </worldbody>\n"
      << "  <actuator>\n" << w.motors.str() << "  </actuator>\n</mujoco>\n";
  return out.str();
}

std::string urdfArmFile(const std::string& urdf_path, const UrdfGraspFrame& frame, const std::string& arm_field) {
  const std::string field = arm_field + ".model";
  const std::string xml = urdfArmMjcf(urdf_path, frame, arm_field);
  char name[32];
  std::snprintf(name, sizeof name, "-%016llx.xml", static_cast<unsigned long long>(fnv1a(xml)));
  const fs::path file = cacheFolder() / (fs::path(urdf_path).stem().string() + name);
  std::error_code ec;
  if (fs::exists(file, ec)) return file.string();
  const fs::path part = file.string() + "." + std::to_string(getpid()) + ".part";
  {
    std::ofstream out(part, std::ios::binary);
    out << xml;
    if (!out.flush()) throw InputError(urdf_path, 0, field, "cannot write its MJCF to " + part.string());
  }
  fs::rename(part, file, ec);  // atomic: a process loading the same arm sees the whole file or none
  if (ec) throw InputError(urdf_path, 0, field, "cannot write its MJCF to " + file.string() + ": " + ec.message());
  return file.string();
}

}  // namespace coopmanip::io
