#include "coopmanip/sim/cell.hpp"

#include <array>
#include <cmath>

namespace coopmanip::sim {

std::string_view objectShapeName(ObjectShape shape) {
  return shape == ObjectShape::kCylinder ? "cylinder" : "box";
}

bool parseObjectShape(std::string_view name, ObjectShape& shape) {
  if (name == "box")
    shape = ObjectShape::kBox;
  else if (name == "cylinder")
    shape = ObjectShape::kCylinder;
  else
    return false;
  return true;
}

namespace {
constexpr std::array<std::string_view, 6> kFaceNames{"+x", "-x", "+y", "-y", "+z", "-z"};
}  // namespace

std::string_view objectFaceName(ObjectFace face) { return kFaceNames[static_cast<int>(face)]; }

bool parseObjectFace(std::string_view name, ObjectFace& face) {
  for (std::size_t k = 0; k < kFaceNames.size(); ++k)
    if (kFaceNames[k] == name) {
      face = static_cast<ObjectFace>(k);
      return true;
    }
  return false;
}

Eigen::Isometry3d faceGraspFrame(const CellObject& object, ObjectFace face, const Eigen::Vector3d& offset) {
  const int axis = static_cast<int>(face) / 2;
  const double sign = static_cast<int>(face) % 2 == 0 ? 1.0 : -1.0;
  Eigen::Vector3d n = Eigen::Vector3d::Zero();  // outward normal, object axes
  n[axis] = sign;
  const Eigen::Vector3d x = -n;
  const Eigen::Vector3d z = axis == 2 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(-Eigen::Vector3d::UnitZ());
  Eigen::Isometry3d X_OG = Eigen::Isometry3d::Identity();
  X_OG.linear().col(0) = x;
  X_OG.linear().col(1) = z.cross(x);
  X_OG.linear().col(2) = z;
  X_OG.translation() = 0.5 * object.size[axis] * n + offset;
  return X_OG;
}

bool onOrInside(const CellObject& object, const Eigen::Vector3d& p, double tolerance) {
  const Eigen::Vector3d half = 0.5 * object.size + Eigen::Vector3d::Constant(tolerance);
  const bool in_main = object.shape == ObjectShape::kBox
                           ? (p.cwiseAbs().array() <= half.array()).all()
                           : p.head<2>().norm() <= half.x() && std::abs(p.z()) <= half.z();
  if (in_main) return true;
  for (const ObjectPart& part : object.parts)
    if (((p - part.position).cwiseAbs().array() <= (0.5 * part.size).array() + tolerance).all()) return true;
  return false;
}

Eigen::Isometry3d objectPose(const CellObject& object) {
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  X_WO.linear() = object.q_WO.normalized().toRotationMatrix();
  X_WO.translation() = object.p_WO;
  return X_WO;
}

const ObjectGrasp* graspOf(const CellObject& object, const std::string& name) {
  for (const ObjectGrasp& g : object.grasps)
    if (g.arm == name) return &g;
  return nullptr;
}

Eigen::Vector3d objectInertia(const CellObject& object) {
  if (object.inertia) return *object.inertia;
  const double m = object.mass;
  const Eigen::Vector3d s2 = object.size.cwiseAbs2();
  if (object.shape == ObjectShape::kBox)  // solid box of full extents a, b, c: m (b^2 + c^2) / 12, ...
    return m / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
  // Solid cylinder of radius r and length l along z: m (3 r^2 + l^2) / 12 about x and y, m r^2 / 2 about z.
  const double r2 = s2.x() / 4.0, l2 = s2.z();
  return Eigen::Vector3d(m * (3.0 * r2 + l2) / 12.0, m * (3.0 * r2 + l2) / 12.0, m * r2 / 2.0);
}

ObjectMassProperties objectMassProperties(const CellObject& object) {
  ObjectMassProperties props;
  if (object.parts.empty() || object.inertia) {
    if (!object.parts.empty()) {  // the given inertia; the COM still from the parts
      CellObject shape_only = object;
      shape_only.inertia.reset();
      props.com = objectMassProperties(shape_only).com;
    }
    props.I_C = objectInertia(object).asDiagonal();
    return props;
  }
  // Mass by volume; each piece a solid of uniform density, moved to the common COM (parallel axes).
  const Eigen::Vector3d& s = object.size;
  const double main_volume =
      object.shape == ObjectShape::kBox ? s.prod() : std::acos(-1.0) * s.x() * s.x() / 4.0 * s.z();
  double volume = main_volume;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const ObjectPart& part : object.parts) {
    volume += part.size.prod();
    moment += part.size.prod() * part.position;
  }
  const double density = object.mass / volume;
  props.com = moment / volume;
  const auto shift = [&](double m, const Eigen::Vector3d& r) {  // m (|r|^2 I - r r^T)
    return m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  };
  CellObject main = object;
  main.mass = density * main_volume;
  props.I_C = Eigen::Matrix3d(objectInertia(main).asDiagonal()) + shift(main.mass, -props.com);
  for (const ObjectPart& part : object.parts) {
    const double m = density * part.size.prod();
    const Eigen::Vector3d q = part.size.cwiseAbs2();
    props.I_C += Eigen::Matrix3d(
        (m / 12.0 * Eigen::Vector3d(q.y() + q.z(), q.x() + q.z(), q.x() + q.y())).asDiagonal());
    props.I_C += shift(m, part.position - props.com);
  }
  return props;
}

bool insideSupport(const CellSupport& support, const Eigen::Vector3d& p_W, double margin) {
  const Eigen::Vector3d d = support.q_W.conjugate() * (p_W - support.p_W);
  return (d.cwiseAbs().array() <= (support.size / 2.0).array() + margin).all();
}

}  // namespace coopmanip::sim
