// The world composed from a cell: the exported document opens in plain MuJoCo and is the run's world (bodies,
// joints, masses, contacts, welds); arm files with default classes, assets and sensors are merged with their
// names prefixed; bad arm files are one clear error.

#include "io/cell_scene.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/input_error.hpp"
#include "support/reference_scene.hpp"
#include "support/run_command.hpp"

namespace {

using namespace coopmanip;

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;

// Loads an MJCF file exactly as MuJoCo's own tools do.
ModelPtr plainLoad(const std::string& file) {
  char error[1000] = "";
  ModelPtr m(mj_loadXML(file.c_str(), nullptr, error, sizeof error));
  EXPECT_TRUE(m) << error;
  return m;
}

// The run's world as a standalone document, the welds with the poses the world fixed.
std::string exported(const io::Scenario& s, const sim::WorldModel& world) {
  io::SceneOptions options = io::sceneOptions(s);
  for (std::size_t i = 0; i < world.arms.size(); ++i) {
    io::WeldPose pose;
    sim::weldPose(world, static_cast<int>(i), pose.p_EO, pose.q_EO);
    options.welds.push_back(pose);
  }
  return test::writeTempFile("exported_" + std::string(sim::graspTypeName(world.grasp)) + ".xml",
                             io::composeScene(s.cell, s.name, options));
}

class ExportedCell : public ::testing::TestWithParam<const char*> {};

TEST_P(ExportedCell, OpensInPlainMujocoAsTheRunsWorld) {
  const io::Scenario s = test::referenceScenario({std::string("grasp.type=") + GetParam()});
  const sim::LoopModel loop(s.loop);
  const mjModel* run = loop.world.mj.get();
  const ModelPtr plain = plainLoad(exported(s, loop.world));
  ASSERT_TRUE(plain);
  const mjModel* m = plain.get();
  ASSERT_EQ(m->nbody, run->nbody);
  ASSERT_EQ(m->njnt, run->njnt);
  ASSERT_EQ(m->nv, run->nv);
  ASSERT_EQ(m->ngeom, run->ngeom);
  ASSERT_EQ(m->neq, run->neq);
  for (int b = 0; b < m->nbody; ++b) {
    EXPECT_STREQ(mj_id2name(m, mjOBJ_BODY, b), mj_id2name(run, mjOBJ_BODY, b));
    EXPECT_DOUBLE_EQ(m->body_mass[b], run->body_mass[b]) << mj_id2name(m, mjOBJ_BODY, b);
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m->body_inertia[3 * b + k], run->body_inertia[3 * b + k]);
  }
  for (int j = 0; j < m->njnt; ++j) {
    EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, j), mj_id2name(run, mjOBJ_JOINT, j));
    EXPECT_EQ(m->jnt_type[j], run->jnt_type[j]);
  }
  for (int g = 0; g < m->ngeom; ++g) {
    EXPECT_EQ(m->geom_contype[g], run->geom_contype[g]) << mj_id2name(m, mjOBJ_GEOM, g);
    EXPECT_EQ(m->geom_conaffinity[g], run->geom_conaffinity[g]) << mj_id2name(m, mjOBJ_GEOM, g);
    EXPECT_DOUBLE_EQ(m->geom_friction[3 * g], run->geom_friction[3 * g]);
  }
  for (int e = 0; e < m->neq; ++e) {
    EXPECT_EQ(m->eq_active[e], run->eq_active[e]);
    if (run->eq_active[e])
      for (int k = 3; k < 10; ++k)
        EXPECT_NEAR(m->eq_data[mjNEQDATA * e + k], run->eq_data[mjNEQDATA * e + k], 1e-12);
  }
  EXPECT_EQ(m->opt.timestep, run->opt.timestep);
  EXPECT_EQ(m->opt.impratio, run->opt.impratio);
  EXPECT_EQ(m->opt.cone, run->opt.cone);

  // Placed as the run places the arms: the same contacts, and (welds) no constraint violated.
  sim::WorldData data(loop.world);
  sim::reset(loop.world, data);
  mjData* d = mj_makeData(m);
  mju_copy(d->qpos, data.mj->qpos, m->nq);
  mj_forward(m, d);
  for (int r = 0; r < d->nefc; ++r)
    if (d->efc_type[r] == mjCNSTR_EQUALITY) EXPECT_LT(std::abs(d->efc_pos[r]), 1e-9);
  // The grippers squeeze and everything falls for 0.2 s: the same motion and the same contacts.
  for (const sim::ArmIndex& arm : loop.world.arms)
    d->qfrc_applied[arm.dof[arm.gripper]] = data.mj->qfrc_applied[arm.dof[arm.gripper]] = 15.0;
  for (int k = 0; k < 200; ++k) {
    mj_step(m, d);
    sim::step(loop.world, data);
  }
  ASSERT_EQ(d->ncon, data.mj->ncon);
  for (int c = 0; c < d->ncon; ++c) {
    EXPECT_EQ(d->contact[c].geom1, data.mj->contact[c].geom1);
    EXPECT_EQ(d->contact[c].geom2, data.mj->contact[c].geom2);
  }
  if (loop.world.grasp == sim::GraspType::kFriction) EXPECT_GT(d->ncon, 4) << "the pads touch the box";
  for (int k = 0; k < m->nq; ++k) EXPECT_NEAR(d->qpos[k], data.mj->qpos[k], 1e-9) << k;
  mj_deleteData(d);
}

INSTANTIATE_TEST_SUITE_P(BothGrasps, ExportedCell, ::testing::Values("friction", "weld"));

// A small arm file with what MJCF offers beyond bodies: default classes, an asset, a contact exclusion, a
// sensor and an actuator. Two arms of it in one cell.
const char* kClassyArm = R"(<mujoco model="classy">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>
  <default>
    <joint damping="2"/>
    <default class="pad"><geom type="box" size="0.02 0.02 0.005" friction="0.9"/></default>
  </default>
  <asset><material name="steel" rgba="0.6 0.6 0.6 1"/></asset>
  <worldbody>
    <body name="link" pos="0 0 0.3">
      <joint name="swing" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02" material="steel"/>
      <body name="end_effector" pos="0.3 0 0">
        <joint name="roll" axis="1 0 0"/>
        <geom class="pad" name="pad"/>
        <site name="grasp" pos="0.02 0 0"/>
        <site name="wrist"/>
      </body>
    </body>
  </worldbody>
  <contact><exclude body1="link" body2="end_effector"/></contact>
  <actuator><motor joint="roll" gear="1"/></actuator>
  <sensor><force site="wrist"/></sensor>
</mujoco>
)";

sim::Cell classyCell() {
  const std::string file = test::writeTempFile("classy_arm.xml", kClassyArm);
  sim::Cell cell;
  for (const char* name : {"left", "right"}) {
    sim::CellArm arm;
    arm.name = name;
    arm.model_file = file;
    arm.p_WB = Eigen::Vector3d(0.0, cell.arms.empty() ? -0.4 : 0.4, 0.0);
    arm.names.gripper_joint = "";
    arm.q0.setZero(2);
    cell.arms.push_back(arm);
  }
  cell.object.size = Eigen::Vector3d(0.1, 0.1, 0.1);
  cell.object.p_WO = Eigen::Vector3d(0.3, 0.0, 0.3);
  return cell;
}

TEST(CellScene, ClassesAssetsSensorsAndActuatorsArePrefixedPerArm) {
  const sim::Cell cell = classyCell();
  const std::string xml = io::composeScene(cell, "classy");
  const ModelPtr m = plainLoad(test::writeTempFile("classy_cell.xml", xml));
  ASSERT_TRUE(m);
  for (const char* name : {"left_swing", "right_roll"})
    EXPECT_GE(mj_name2id(m.get(), mjOBJ_JOINT, name), 0) << name;
  EXPECT_GE(mj_name2id(m.get(), mjOBJ_MATERIAL, "right_steel"), 0);
  EXPECT_EQ(m->nu, 2);
  EXPECT_EQ(m->nsensor, 2);
  EXPECT_EQ(m->nexclude, 2);
  // Each arm's defaults reach its own elements: the joint damping and the pad class's friction and size.
  const int swing = mj_name2id(m.get(), mjOBJ_JOINT, "right_swing");
  EXPECT_DOUBLE_EQ(m->dof_damping[m->jnt_dofadr[swing]], 2.0);
  const int pad = mj_name2id(m.get(), mjOBJ_GEOM, "left_pad");
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * pad], 0.9);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * pad + 2], 0.005);
  // The object, its free joint and a solid box's inertia by default.
  const int object = mj_name2id(m.get(), mjOBJ_BODY, "object");
  EXPECT_NEAR(m->body_inertia[3 * object], 0.5 * (0.01 + 0.01) / 12.0, 1e-15);
  // The world the loop builds from it knows the arms without grippers.
  sim::WorldConfig config;
  config.scene_xml = xml;
  config.arms = cell.arms;
  const sim::WorldModel world(config);
  EXPECT_EQ(world.arms[1].gripper, -1);
  EXPECT_EQ(world.arms[1].qpos.size(), 2u);
}

TEST(CellScene, ACylinderObjectAndItsInertia) {
  sim::CellObject o;
  o.shape = sim::ObjectShape::kCylinder;
  o.size = Eigen::Vector3d(0.2, 0.2, 0.6);
  o.mass = 2.0;
  const Eigen::Vector3d I = sim::objectInertia(o);
  EXPECT_NEAR(I.x(), 2.0 * (3 * 0.01 + 0.36) / 12.0, 1e-15);
  EXPECT_NEAR(I.z(), 2.0 * 0.01 / 2.0, 1e-15);
  sim::Cell cell = classyCell();
  cell.object = o;
  cell.object.p_WO = Eigen::Vector3d(0.3, 0.0, 0.4);
  const ModelPtr m = plainLoad(test::writeTempFile("cylinder_cell.xml", io::composeScene(cell, "cylinder")));
  ASSERT_TRUE(m);
  const int g = mj_name2id(m.get(), mjOBJ_GEOM, "object");
  EXPECT_EQ(m->geom_type[g], mjGEOM_CYLINDER);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * g], 0.1);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * g + 1], 0.3);
}

// Supports are fixed boxes of the world body on collision bit 2, which the object shares; the arms (bit 1)
// only with a support that collides with them. A cell without supports keeps MuJoCo's default bits.
TEST(CellScene, SupportsCollideWithTheObjectAndWithTheArmsOnlyWhenAsked) {
  sim::Cell cell = classyCell();
  const ModelPtr plain = plainLoad(test::writeTempFile("no_supports.xml", io::composeScene(cell, "plain")));
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->geom_contype[mj_name2id(plain.get(), mjOBJ_GEOM, "object")], 1);
  sim::CellSupport table;
  table.name = "table";
  table.p_W = Eigen::Vector3d(0.3, 0.0, 0.2);
  table.size = Eigen::Vector3d(0.4, 0.6, 0.4);
  table.q_W = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  table.friction = 0.8;
  sim::CellSupport wall = table;
  wall.name = "wall";
  wall.collides_with_arms = true;
  wall.friction = std::numeric_limits<double>::quiet_NaN();
  cell.environment = {table, wall};
  io::SceneOptions options;
  options.friction = 0.6;
  const ModelPtr m = plainLoad(test::writeTempFile("supports.xml", io::composeScene(cell, "supports", options)));
  ASSERT_TRUE(m);
  const int t = mj_name2id(m.get(), mjOBJ_GEOM, "table"), w = mj_name2id(m.get(), mjOBJ_GEOM, "wall");
  const int o = mj_name2id(m.get(), mjOBJ_GEOM, "object");
  ASSERT_GE(t, 0);
  EXPECT_EQ(m->geom_bodyid[t], 0);
  EXPECT_EQ(m->geom_type[t], mjGEOM_BOX);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * t + 1], 0.3);
  EXPECT_NEAR(m->geom_quat[4 * t + 3], std::sin(0.25), 1e-12);
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * t], 0.8);
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * w], 0.6) << "a support without its own friction: the cell's";
  const auto collide = [&](int a, int b) {
    return (m->geom_contype[a] & m->geom_conaffinity[b]) || (m->geom_contype[b] & m->geom_conaffinity[a]);
  };
  int arm_geom = -1;
  for (int g = 0; g < m->ngeom && arm_geom < 0; ++g)
    if (m->geom_bodyid[g] != 0 && g != o && m->geom_contype[g] != 0) arm_geom = g;
  ASSERT_GE(arm_geom, 0);
  EXPECT_TRUE(collide(o, t));
  EXPECT_TRUE(collide(o, arm_geom)) << "the object still meets the arms";
  EXPECT_FALSE(collide(t, arm_geom)) << "the arms pass through a support";
  EXPECT_TRUE(collide(w, arm_geom)) << "unless it collides with arms";
}

// An object with box parts: its mass spread by volume, its frame at the whole's COM. The twin: the same boxes
// in a plain MJCF body without an <inertial>, whose mass, COM and principal inertia MuJoCo computes from them.
TEST(CellScene, AnObjectsPartsShareItsMassAndMoveItsFrameToTheirCom) {
  sim::Cell cell = classyCell();
  sim::CellObject& o = cell.object;
  o.size = Eigen::Vector3d(0.8, 0.35, 0.05);
  o.mass = 1.0;
  o.p_WO = Eigen::Vector3d(0.0, 0.005, 0.6);
  o.parts = {{Eigen::Vector3d(-0.39, 0, 0.075), Eigen::Vector3d(0.02, 0.1, 0.1)},
             {Eigen::Vector3d(0.45, 0.02, 0.1), Eigen::Vector3d(0.1, 0.1, 0.05)}};  // not symmetric
  const sim::ObjectMassProperties props = sim::objectMassProperties(o);

  std::string twin = "<mujoco><worldbody><body name='o'><freejoint/>";
  const double density = o.mass / (o.size.prod() + 0.02 * 0.1 * 0.1 + 0.1 * 0.1 * 0.05);
  const auto box = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& size) {
    twin += "<geom type='box' density='" + std::to_string(density) + "' pos='" + std::to_string(p.x()) + " " +
            std::to_string(p.y()) + " " + std::to_string(p.z()) + "' size='" + std::to_string(size.x() / 2) +
            " " + std::to_string(size.y() / 2) + " " + std::to_string(size.z() / 2) + "'/>";
  };
  box(Eigen::Vector3d::Zero(), o.size);
  for (const sim::ObjectPart& part : o.parts) box(part.position, part.size);
  twin += "</body></worldbody></mujoco>";
  const ModelPtr t = plainLoad(test::writeTempFile("parts_twin.xml", twin));
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->body_mass[1], 1.0, 1e-5);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(t->body_ipos[3 + k], props.com[k], 1e-6) << k;
  Eigen::Vector3d principal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(props.I_C).eigenvalues();
  Eigen::Vector3d theirs(t->body_inertia[3], t->body_inertia[4], t->body_inertia[5]);
  std::sort(theirs.data(), theirs.data() + 3);
  EXPECT_LT((principal - theirs).norm(), 1e-6 * theirs.norm()) << principal.transpose() << " vs "
                                                              << theirs.transpose();

  // The composed world: the object's frame at the COM, the main box and the parts around it.
  const ModelPtr m = plainLoad(test::writeTempFile("parts_cell.xml", io::composeScene(cell, "parts")));
  ASSERT_TRUE(m);
  const int body = mj_name2id(m.get(), mjOBJ_BODY, "object");
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m->body_pos[3 * body + k], o.p_WO[k] + props.com[k], 1e-12) << k;
    EXPECT_NEAR(m->body_ipos[3 * body + k], 0.0, 1e-12) << k;
  }
  EXPECT_DOUBLE_EQ(m->body_mass[body], 1.0);
  EXPECT_EQ(m->body_geomnum[body], 3);
  const int part = mj_name2id(m.get(), mjOBJ_GEOM, "object_part2");
  ASSERT_GE(part, 0);
  EXPECT_NEAR(m->geom_pos[3 * part], 0.45 - props.com.x(), 1e-12);
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * part], m->geom_friction[3 * mj_name2id(m.get(), mjOBJ_GEOM, "object")]);
}

TEST(CellScene, BadArmFilesAreOneLineNamingTheArm) {
  const auto errorOf = [](const sim::Cell& cell) {
    try {
      io::composeScene(cell, "bad");
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  sim::Cell cell = classyCell();
  cell.arms[1].model_file = "/nonexistent/arm.xml";
  EXPECT_NE(errorOf(cell).find("arms.right.model: cannot read the file"), std::string::npos) << errorOf(cell);
  cell.arms[1].model_file = test::writeTempFile("broken_arm.xml", "<mujoco><worldbody>");
  EXPECT_NE(errorOf(cell).find("arms.right.model: not valid XML"), std::string::npos) << errorOf(cell);
  cell.arms[1].model_file = test::writeTempFile("nobody_arm.xml", "<robot name=\"urdf\"/>");
  EXPECT_NE(errorOf(cell).find("expected an MJCF file"), std::string::npos) << errorOf(cell);
  cell.arms[1].model_file = test::writeTempFile(
      "degrees_arm.xml", "<mujoco><compiler angle=\"degree\"/><worldbody><body/></worldbody></mujoco>");
  EXPECT_NE(errorOf(cell).find("differs from arm 'left'"), std::string::npos) << errorOf(cell);
  cell.arms[1].model_file =
      test::writeTempFile("including_arm.xml", "<mujoco><include file=\"x.xml\"/><worldbody/></mujoco>");
  EXPECT_NE(errorOf(cell).find("may not <include>"), std::string::npos) << errorOf(cell);
  for (const std::string& e : {errorOf(cell)}) EXPECT_EQ(e.find('\n'), std::string::npos);
}

}  // namespace
