#include "model/recursive_dynamics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

namespace coopmanip::model::detail {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

Matrix3d matOfQuat(const mjtNum* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

// MuJoCo stores 3x3 matrices row-major.
using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
void storeMat(const Matrix3d& R, mjtNum* out) { Eigen::Map<RowMajor3>{out} = R; }
void store3(const Vector3d& v, mjtNum* out) { Eigen::Map<Vector3d>{out} = v; }
Eigen::Map<const Vector3d> at3(const mjtNum* p) { return Eigen::Map<const Vector3d>(p); }

// A body's spatial inertia about the common point c (the root's subtree COM), world axes: what maps a
// com-based motion [w; v] to its momentum [Io w + h x v; m v - h x w], with h = m (com - c).
// No initialisers: the passes fill what they use, and zeroing 2 x 32 of these cost a third of a pass.
struct Inertia {
  Matrix3d Io;
  Vector3d h;
  double m;
  [[gnu::always_inline]] void add(const Inertia& o) {
    Io += o.Io;
    h += o.h;
    m += o.m;
  }
  [[gnu::always_inline]] void apply(const Vector3d& w, const Vector3d& v, Vector3d& f_ang,
                                    Vector3d& f_lin) const {
    f_ang = Io * w + h.cross(v);
    f_lin = m * v - h.cross(w);
  }
};

}  // namespace

std::optional<Tree> treeOf(const mjModel* m) {
  if (m->nbody > kMaxTreeBodies || m->nbody < 2 || m->nq != m->nv) return std::nullopt;
  Tree t;
  t.bodies.resize(m->nbody);
  for (int b = 1; b < m->nbody; ++b) {
    TreeBody& body = t.bodies[b];
    if (m->body_jntnum[b] > 1 || m->body_mocapid[b] >= 0) return std::nullopt;
    if (m->body_rootid[b] != m->body_rootid[1]) return std::nullopt;  // one tree under the world
    body.parent = m->body_parentid[b];
    body.R0 = matOfQuat(m->body_quat + 4 * b);
    body.p0 = at3(m->body_pos + 3 * b);
    body.ipos = at3(m->body_ipos + 3 * b);
    body.Ri = matOfQuat(m->body_iquat + 4 * b);
    body.inertia = at3(m->body_inertia + 3 * b);
    body.mass = m->body_mass[b];
    if (m->body_jntnum[b] == 1) {
      const int j = m->body_jntadr[b];
      if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) return std::nullopt;
      body.jnt = j;
      body.dof = m->jnt_dofadr[j];
      if (m->jnt_qposadr[j] != body.dof) return std::nullopt;
      body.slide = m->jnt_type[j] == mjJNT_SLIDE;
      body.qpos0 = m->qpos0[m->jnt_qposadr[j]];
      body.axis = at3(m->jnt_axis + 3 * j);
      body.anchor = at3(m->jnt_pos + 3 * j);
      Matrix3d K;
      K << 0, -body.axis.z(), body.axis.y(), body.axis.z(), 0, -body.axis.x(), -body.axis.y(), body.axis.x(),
          0;
      body.R0K = body.R0 * K;
      body.R0K2 = body.R0 * K * K;
      body.anchor_parent = body.p0 + body.R0 * body.anchor;
      body.axis_parent = body.R0 * body.axis;
    }
    body.principal_is_body = body.Ri.isApprox(Matrix3d::Identity(), 0.0);
  }
  t.root = m->body_rootid[1];
  t.sites.resize(m->nsite);
  for (int s = 0; s < m->nsite; ++s) {
    t.sites[s].body = m->site_bodyid[s];
    t.sites[s].pos = at3(m->site_pos + 3 * s);
    t.sites[s].R = matOfQuat(m->site_quat + 4 * s);
  }
  return t;
}

// What the stages pass on, per body (indexed by body; s_ang, s_lin by dof): its frame, its COM, its motion
// subspace about the tree's COM and its inertia about it.
struct TreeWork {
  std::array<Matrix3d, kMaxTreeBodies> R;
  std::array<Vector3d, kMaxTreeBodies> p, ci, s_ang, s_lin;
  std::array<Inertia, kMaxTreeBodies> I;
};

// Forward kinematics, as mj_kinematics: the world, then each body from its parent; and the sites.
inline void kinematicsStage(const mjModel* m, const Tree& tree, mjData* d, TreeWork& t) {
  const int nb = m->nbody;
  auto& R = t.R;
  auto& p = t.p;
  auto& ci = t.ci;
  R[0].setIdentity();
  p[0].setZero();
  ci[0].setZero();
  store3(p[0], d->xpos);  // the world, as mj_kinematics leaves it
  storeMat(R[0], d->xmat);
  store3(p[0], d->xipos);
  storeMat(R[0], d->ximat);

  // Forward kinematics, as mj_kinematics: the parent's frame, the body's offset, then its joint (a hinge
  // turns about its anchor, a slide moves along its axis).
  for (int b = 1; b < nb; ++b) {
    const TreeBody& body = tree.bodies[b];
    const int a = body.parent;
    if (body.dof < 0) {
      R[b].noalias() = R[a] * body.R0;
      p[b] = p[a] + R[a] * body.p0;
    } else {
      const double q = d->qpos[body.dof] - body.qpos0;
      const Vector3d anchor = p[a] + R[a] * body.anchor_parent;
      const Vector3d axis = R[a] * body.axis_parent;
      store3(anchor, d->xanchor + 3 * body.jnt);
      store3(axis, d->xaxis + 3 * body.jnt);
      if (body.slide) {
        R[b].noalias() = R[a] * body.R0;
        p[b] = p[a] + R[a] * body.p0 + axis * q;
      } else {
        const double s = std::sin(q), c = std::cos(q);
        const Matrix3d turned = body.R0 + s * body.R0K + (1.0 - c) * body.R0K2;
        R[b].noalias() = R[a] * turned;
        p[b] = anchor - R[b] * body.anchor;
      }
    }
    store3(p[b], d->xpos + 3 * b);
    storeMat(R[b], d->xmat + 9 * b);
    ci[b] = p[b] + R[b] * body.ipos;
    store3(ci[b], d->xipos + 3 * b);
    if (body.principal_is_body)
      storeMat(R[b], d->ximat + 9 * b);
    else
      storeMat(R[b] * body.Ri, d->ximat + 9 * b);
  }
  for (int s = 0; s < m->nsite; ++s) {
    const TreeSite& site = tree.sites[s];
    store3(p[site.body] + R[site.body] * site.pos, d->site_xpos + 3 * s);
    storeMat(R[site.body] * site.R, d->site_xmat + 9 * s);
  }
}

// Subtree centres of mass, as mj_comPos; returns the tree's.
inline Vector3d comStage(const mjModel* m, const Tree& tree, mjData* d, const TreeWork& t) {
  const int nb = m->nbody;
  const auto& ci = t.ci;
  // Subtree centres of mass, as mj_comPos: mass-weighted COMs summed up the tree.
  std::array<Vector3d, kMaxTreeBodies> sub;
  sub[0].setZero();
  for (int b = 1; b < nb; ++b) sub[b] = tree.bodies[b].mass * ci[b];
  for (int b = nb - 1; b > 0; --b) sub[tree.bodies[b].parent] += sub[b];
  for (int b = 0; b < nb; ++b) {
    const double mass = m->body_subtreemass[b];
    const Vector3d c = mass < mjMINVAL ? (b ? ci[b] : Vector3d::Zero()) : Vector3d(sub[b] / mass);
    sub[b] = c;
    store3(c, d->subtree_com + 3 * b);
  }
  return sub[tree.root];
}

// Motion subspaces about c (cdof) and the bodies' inertias about c, world axes.
inline void motionStage(const mjModel* m, const Tree& tree, mjData* d, const Vector3d& c, TreeWork& t) {
  const int nb = m->nbody;
  const auto& R = t.R;
  const auto& ci = t.ci;
  auto& s_ang = t.s_ang;
  auto& s_lin = t.s_lin;
  auto& I = t.I;
  for (int b = 1; b < nb; ++b) {
    const TreeBody& body = tree.bodies[b];
    if (body.dof >= 0) {
      const int k = body.dof;
      const Vector3d axis = at3(d->xaxis + 3 * body.jnt);
      if (body.slide) {
        s_ang[k].setZero();
        s_lin[k] = axis;
      } else {
        s_ang[k] = axis;
        s_lin[k] = axis.cross(c - at3(d->xanchor + 3 * body.jnt));
      }
      store3(s_ang[k], d->cdof + 6 * k);
      store3(s_lin[k], d->cdof + 6 * k + 3);
    }
    // The principal axes in world axes; read in place when they are the body's (a copy here is read back
    // across its own stores: a store-forwarding stall per body).
    Matrix3d rotated;
    if (!body.principal_is_body) rotated.noalias() = R[b] * body.Ri;
    const Matrix3d& Rb = body.principal_is_body ? R[b] : rotated;
    const Vector3d r = ci[b] - c;
    I[b].m = body.mass;
    I[b].h = body.mass * r;
    // Rb diag(inertia) Rb^T + m (|r|^2 - r r^T), symmetric: six entries, each a sum over the principal axes.
    const Vector3d& J = body.inertia;
    const double m_b = body.mass, rr = r.squaredNorm();
    Matrix3d& Io = I[b].Io;
    for (int x = 0; x < 3; ++x)
      for (int y = x; y < 3; ++y) {
        const double v = J[0] * Rb(x, 0) * Rb(y, 0) + J[1] * Rb(x, 1) * Rb(y, 1) +
                         J[2] * Rb(x, 2) * Rb(y, 2) + m_b * ((x == y ? rr : 0.0) - r[x] * r[y]);
        Io(x, y) = Io(y, x) = v;
      }
  }
}

// Velocities (mj_comVel) and the bias forces (mj_rne at qacc = 0).
inline void biasStage(const mjModel* m, const Tree& tree, mjData* d, const TreeWork& t, double* bias) {
  const int nb = m->nbody;
  const auto& s_ang = t.s_ang;
  const auto& s_lin = t.s_lin;
  const auto& I = t.I;
  // Velocities (mj_comVel) and the bias forces (mj_rne at qacc = 0): accelerations down the tree from the
  // world's -g, each body's momentum rate, summed back up and projected on each dof.
  std::array<Vector3d, kMaxTreeBodies> w, v, a_ang, a_lin, f_ang, f_lin;
  std::fill(d->cvel, d->cvel + 6, 0.0);
  w[0].setZero();
  v[0].setZero();
  a_ang[0].setZero();
  a_lin[0] = -at3(m->opt.gravity);
  for (int b = 1; b < nb; ++b) {
    const TreeBody& body = tree.bodies[b];
    const int a = body.parent;
    w[b] = w[a];
    v[b] = v[a];
    a_ang[b] = a_ang[a];
    a_lin[b] = a_lin[a];
    if (body.dof >= 0) {
      const int k = body.dof;
      const double qd = d->qvel[k];
      // cdof_dot = cvel x cdof (the parent's velocity: a dof's own motion crosses itself to zero)
      const Vector3d dot_ang = w[a].cross(s_ang[k]);
      const Vector3d dot_lin = w[a].cross(s_lin[k]) + v[a].cross(s_ang[k]);
      store3(dot_ang, d->cdof_dot + 6 * k);
      store3(dot_lin, d->cdof_dot + 6 * k + 3);
      w[b] += s_ang[k] * qd;
      v[b] += s_lin[k] * qd;
      a_ang[b] += dot_ang * qd;
      a_lin[b] += dot_lin * qd;
    }
    store3(w[b], d->cvel + 6 * b);
    store3(v[b], d->cvel + 6 * b + 3);
    // f = I a + v x* (I v)
    Vector3d m_ang, m_lin;
    I[b].apply(w[b], v[b], m_ang, m_lin);
    I[b].apply(a_ang[b], a_lin[b], f_ang[b], f_lin[b]);
    f_ang[b] += w[b].cross(m_ang) + v[b].cross(m_lin);
    f_lin[b] += w[b].cross(m_lin);
  }
  for (int b = nb - 1; b > 1; --b) {
    const int a = tree.bodies[b].parent;
    if (a == 0) continue;
    f_ang[a] += f_ang[b];
    f_lin[a] += f_lin[b];
  }
  for (int b = 1; b < nb; ++b) {
    const int k = tree.bodies[b].dof;
    if (k >= 0) bias[k] = s_ang[k].dot(f_ang[b]) + s_lin[k].dot(f_lin[b]);
  }
}

// Composite rigid bodies (mj_crb) and the mass matrix.
inline void massStage(const mjModel* m, const Tree& tree, mjData* d, TreeWork& t, double* M) {
  const int nb = m->nbody, nv = m->nv;
  const auto& s_ang = t.s_ang;
  const auto& s_lin = t.s_lin;
  auto& I = t.I;
  // Composite rigid bodies (mj_crb), in place: the bodies' own inertias have served the bias forces above,
  // and each now gathers its subtree's (children come after their parents). A separate copy was read back
  // right after the inertias' element-wise stores, a stall per body (perf). Then the mass matrix: M(i, j) =
  // S_j . (Ic_i S_i) for j = i and each dof up the tree from i.
  for (int b = nb - 1; b > 1; --b)
    if (tree.bodies[b].parent > 0) I[tree.bodies[b].parent].add(I[b]);
  for (int i = 0; i < nv * nv; ++i) M[i] = 0.0;
  for (int b = 1; b < nb; ++b) {
    const int i = tree.bodies[b].dof;
    if (i < 0) continue;
    Vector3d f_ang, f_lin;
    I[b].apply(s_ang[i], s_lin[i], f_ang, f_lin);
    int adr = m->dof_Madr[i];
    for (int j = i; j >= 0; j = m->dof_parentid[j]) {
      double v = s_ang[j].dot(f_ang) + s_lin[j].dot(f_lin);
      if (j == i) v += m->dof_armature[i];  // the rotor's inertia, on the diagonal as mj_crb adds it
      M[i * nv + j] = M[j * nv + i] = v;
      d->qM[adr++] = v;
    }
  }
}

void treeStages(const mjModel* m, const Tree& tree, mjData* d, double* M, double* bias) {
  TreeWork t;
  kinematicsStage(m, tree, d, t);
  const Vector3d c = comStage(m, tree, d, t);
  motionStage(m, tree, d, c, t);
  biasStage(m, tree, d, t, bias);
  massStage(m, tree, d, t, M);
}

}  // namespace coopmanip::model::detail
