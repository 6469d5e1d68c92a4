// The grasps' sums after a step: each gripper's contacts with the object, each weld's constraint rows, each
// grasp frame; computed once per step and read by the stick, the grasp wrenches and the wrist sensors.

#include "sim/world_internal.hpp"

namespace coopmanip::sim {

namespace {

using detail::vec3;

int armOfBody(const WorldModel& model, int body) {
  const mjModel* m = model.mj.get();
  for (std::size_t i = 0; i < model.arms.size(); ++i)
    if (detail::inSubtree(m, body, model.arms[i].mount_body)) return static_cast<int>(i);
  return -1;
}

// Sums every arm's contacts with the object (sums[i] for arm i, grasp points p_WG[i]).
void sumContacts(const WorldModel& model, const mjData* d, const std::array<Eigen::Vector3d, GraspSums::kArms>& p_WG,
                 std::array<ContactSum, GraspSums::kArms>& sums) {
  const mjModel* m = model.mj.get();
  std::array<double, kMaxArms> face_normal{};
  for (std::size_t i = 0; i < model.arms.size(); ++i) sums[i] = ContactSum{};
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
    double sign;  // MuJoCo's contact force acts on geom2, along the normal from geom1 to geom2
    int arm, hand_body;
    if (b2 == model.object_body) {
      sign = 1.0;
      hand_body = b1;
    } else if (b1 == model.object_body) {
      sign = -1.0;
      hand_body = b2;
    } else {
      continue;
    }
    arm = armOfBody(model, hand_body);
    if (arm < 0) continue;
    mjtNum local[6];
    mj_contactForce(m, d, c, local);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);  // rows: n, t1, t2
    const Eigen::Vector3d f_W = sign * (frame.transpose() * Eigen::Vector3d(local[0], local[1], local[2]));
    const Eigen::Vector3d n_W(con.frame[0], con.frame[1], con.frame[2]);
    const Eigen::Vector3d r = vec3(con.pos) - p_WG[arm];
    ContactSum& sum = sums[arm];
    sum.f_W += f_W;
    sum.m_W += r.cross(f_W);
    sum.tangential += f_W - f_W.dot(n_W) * n_W;
    const double normal = std::max(local[0], 0.0);
    sum.capacity += con.friction[0] * normal;
    sum.normal += normal;
    sum.torsion_capacity += con.friction[0] * normal * (r - r.dot(n_W) * n_W).norm();
    sum.reach = std::max(sum.reach, r.norm());
    if (hand_body == model.arms[arm].ee_body) {
      sum.face_push += sign * normal * n_W;
      sum.face_mu += con.friction[0] * normal;
      face_normal[arm] += normal;
    }
    ++sum.contacts;
  }
  for (std::size_t i = 0; i < model.arms.size(); ++i)
    sums[i].face_mu = face_normal[i] > 0.0 ? sums[i].face_mu / face_normal[i] : 0.0;
}

// Every arm's weld rows in d, in one pass over the constraint rows (a weld's rows come in order: 3
// translational, 3 rotational).
void weldRows(const WorldModel& model, const mjData* d, std::array<WeldRows, GraspSums::kArms>& rows) {
  const mjModel* m = model.mj.get();
  const int n = static_cast<int>(model.arms.size());
  std::array<int, GraspSums::kArms> k_row{};
  for (int i = 0; i < n; ++i) rows[i] = WeldRows{};
  const bool sparse = mj_isSparse(m);
  for (int r = 0; r < d->nefc; ++r) {
    if (d->efc_type[r] != mjCNSTR_EQUALITY) continue;
    int i = 0;
    while (i < n && model.arms[i].weld != d->efc_id[r]) ++i;
    if (i == n) continue;
    WeldRows& w = rows[i];
    const bool rot = k_row[i]++ >= 3;
    if (rot) w.raw_rotational[k_row[i] - 4] = d->efc_force[r];
    const auto add = [&](int col, double J) {
      w.all[col] += J * d->efc_force[r];
      if (rot && col >= 3) w.rotational_moment[col - 3] += J * d->efc_force[r];
    };
    if (sparse) {
      for (int k = 0; k < d->efc_J_rownnz[r]; ++k) {
        const int col = d->efc_J_colind[d->efc_J_rowadr[r] + k] - model.object_dof;
        if (col >= 0 && col < 6) add(col, d->efc_J[d->efc_J_rowadr[r] + k]);
      }
    } else {
      for (int k = 0; k < 6; ++k) add(k, d->efc_J[r * m->nv + model.object_dof + k]);
    }
  }
}

}  // namespace

const GraspSums& graspSums(const WorldModel& model, const WorldData& data) {
  if (data.sums_of == data.steps) return data.sums;
  const mjData* d = data.mj.get();
  GraspSums& sums = data.sums;
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    sums.p_WG[i] = vec3(d->site_xpos + 3 * model.arms[i].grasp_site);
    const mjtNum* R = d->site_xmat + 9 * model.arms[i].grasp_site;
    sums.z_W[i] = Eigen::Vector3d(R[2], R[5], R[8]);
  }
  if (model.grasp == GraspType::kFriction) sumContacts(model, d, sums.p_WG, sums.contacts);
  if (model.grasp == GraspType::kWeld || data.stick_model) weldRows(model, d, sums.welds);
  data.sums_of = data.steps;
  return sums;
}

// What a weld applies to the object, as a force (world) and a moment about p_WG (world).
void detail::weldWrench(const WorldModel& model, const mjData* d, const WeldRows& rows, const Eigen::Vector3d& p_WG,
                        Eigen::Vector3d& f_W, Eigen::Vector3d& m_W) {
  const Eigen::Vector3d p_WO = vec3(d->xpos + 3 * model.object_body);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WO(d->xmat + 9 * model.object_body);
  f_W = Eigen::Vector3d(rows.all[0], rows.all[1], rows.all[2]);
  const Eigen::Vector3d m_O = R_WO * Eigen::Vector3d(rows.all[3], rows.all[4], rows.all[5]);  // about the origin
  m_W = m_O + (p_WO - p_WG).cross(f_W);
}

void graspWrenches(const WorldModel& model, const WorldData& data, std::vector<GraspWrench>& wrenches) {
  const mjData* d = data.mj.get();
  const GraspSums& sums = graspSums(model, data);
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    GraspWrench& w = wrenches[i];
    w = GraspWrench{};
    w.p_WG = sums.p_WG[i];
    w.z_W = sums.z_W[i];
  }
  if (model.grasp == GraspType::kFriction) {
    for (std::size_t i = 0; i < model.arms.size(); ++i) {
      GraspWrench& w = wrenches[i];
      const ContactSum& c = sums.contacts[i];
      w.f_W = c.f_W;
      w.m_W = c.m_W;
      w.contacts = c.contacts;
      // Friction use, aggregated per grasp: |sum of tangential forces| / sum of mu * normal force. Per
      // contact point it means little: box-box contacts split their load among 2 to 8 points arbitrarily.
      w.friction_use = c.capacity > 1e-9 ? c.tangential.norm() / c.capacity : 0.0;
      // A sticking grasp's weld is its static friction: part of what the gripper applies. Its rows are those
      // of the step's forward pass, whether or not the weld engaged or released after it.
      if (data.stick_model) {
        Eigen::Vector3d f_weld, m_weld;
        detail::weldWrench(model, d, sums.welds[i], sums.p_WG[i], f_weld, m_weld);
        if (f_weld.squaredNorm() + m_weld.squaredNorm() > 0.0) {
          w.f_W += f_weld;
          w.m_W += m_weld;
          w.friction_use = detail::stickLoad(c, f_weld, m_weld, w.z_W, model.arms[i].pad_half_side).use;
        }
        w.sticking = data.sticking[i];
      }
    }
    return;
  }
  for (std::size_t i = 0; i < model.arms.size(); ++i) {
    GraspWrench& w = wrenches[i];
    detail::weldWrench(model, d, sums.welds[i], w.p_WG, w.f_W, w.m_W);
    w.contacts = 0;
  }
}

Eigen::Vector3d supportForce(const WorldModel& model, const WorldData& data) {
  const mjModel* m = model.mj.get();
  const mjData* d = data.mj.get();
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int b1 = m->geom_bodyid[con.geom1], b2 = m->geom_bodyid[con.geom2];
    double sign;  // MuJoCo's contact force acts on geom2, along the normal from geom1 to geom2
    if (b2 == model.object_body && b1 == 0 && con.geom1 != model.ground_geom)
      sign = 1.0;
    else if (b1 == model.object_body && b2 == 0 && con.geom2 != model.ground_geom)
      sign = -1.0;
    else
      continue;
    mjtNum local[6];
    mj_contactForce(m, d, c, local);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);
    total += sign * (frame.transpose() * Eigen::Vector3d(local[0], local[1], local[2]));
  }
  return total;
}

}  // namespace coopmanip::sim
