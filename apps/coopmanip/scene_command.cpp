#include "scene_command.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "io/cell_poses.hpp"
#include "io/cell_scene.hpp"
#include "run_command.hpp"

namespace coopmanip::app {

namespace {

struct SceneOptions {
  std::string scenario;
  std::vector<std::string> settings;
  std::string export_file;
  bool ik = false;
};

void printCell(const io::Scenario& scenario, const sim::WorldModel& world) {
  const mjModel* m = world.mj.get();
  std::printf("%s: %zu arms, %s grasp; the world has %d bodies, %d joints (%d DOF), %d geoms\n",
              scenario.name.c_str(), world.arms.size(), std::string(sim::graspTypeName(world.grasp)).c_str(),
              m->nbody, m->njnt, m->nv, m->ngeom);
  for (std::size_t i = 0; i < world.arms.size(); ++i) {
    const sim::CellArm& arm = scenario.cell.arms[i];
    const sim::ArmIndex& index = world.arms[i];
    std::printf("  %-10s %zu joints%s, base (%g, %g, %g) m, model %s\n", arm.name.c_str(), index.qpos.size(),
                index.gripper >= 0 ? " (gripper last)" : "", arm.p_WB.x(), arm.p_WB.y(), arm.p_WB.z(),
                arm.model_file.c_str());
  }
  const sim::CellObject& o = scenario.cell.object;
  std::printf("  object     %s %g x %g x %g m, %g kg, at (%g, %g, %g) m\n",
              std::string(sim::objectShapeName(o.shape)).c_str(), o.size.x(), o.size.y(), o.size.z(), o.mass,
              o.p_WO.x(), o.p_WO.y(), o.p_WO.z());
}

int exportScene(const io::Scenario& scenario, const sim::WorldModel& world, const std::string& path) {
  // The run's world, standalone: the welds state the relative pose the world fixed for them.
  io::SceneOptions scene = io::sceneOptions(scenario);
  for (std::size_t i = 0; i < world.arms.size(); ++i) {
    io::WeldPose pose;
    sim::weldPose(world, static_cast<int>(i), pose.p_EO, pose.q_EO);
    scene.welds.push_back(pose);
  }
  if (world.grasp != sim::GraspType::kWeld) scene.welds.clear();  // MuJoCo's compile-time pose is not used
  sim::WorldData data(world);  // the cell at its initial pose (given or solved): the keyframe `initial`
  sim::reset(world, data);
  scene.initial_qpos.assign(data.mj->qpos, data.mj->qpos + world.mj->nq);
  scene.cameras = sim::cellCameras(world.mj.get());  // as the world framed them
  std::ofstream file(path);
  file << io::composeScene(scenario.cell, scenario.name, scene);
  if (!file.flush()) {
    std::cerr << "coopmanip scene: --export: cannot write " << path << "\n";
    return 2;
  }
  std::printf("wrote %s\n", path.c_str());
  return 0;
}

int showScene(const SceneOptions& options) {
  io::Scenario scenario;
  std::unique_ptr<sim::LoopModel> model;
  if (!loadScenarioAndModel("coopmanip scene", options.scenario, options.settings, -1.0, scenario, model))
    return 2;
  if (options.ik) {
    if (scenario.solved.empty())
      std::printf("# every arm's initial_q_deg is given: nothing to solve (declare object.grasps and leave them out)\n");
    else
      std::fputs(io::solvedPosesYaml(scenario).c_str(), stdout);
  } else {
    printCell(scenario, model->world);
  }
  return options.export_file.empty() ? 0 : exportScene(scenario, model->world, options.export_file);
}

}  // namespace

void addSceneCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<SceneOptions>();
  CLI::App* cmd = app.add_subcommand(
      "scene", "Show the cell a scenario describes; --export writes its world as one standalone MJCF file");
  cmd->add_option("scenario", options->scenario, "Scenario (YAML); default: scenarios/two_puma_box.yaml")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", options->settings, "Override a scenario value by its dotted path (key=value)")
      ->allow_extra_args(false);
  cmd->add_option("--export", options->export_file,
                  "Write the composed world here (MJCF that mujoco-compile, mujoco-simulate and "
                  "mujoco-testspeed open)");
  cmd->add_flag("--ik", options->ik,
                "Print the initial poses coopmanip solved onto object.grasps (the arms without initial_q_deg) "
                "as YAML ready to paste, with each arm's residual, joint-limit margin and manipulability");
  cmd->callback([options, &exit_code] { exit_code = showScene(*options); });
}

}  // namespace coopmanip::app
