#pragma once

// The reference scene for benchmarks: one second into the cooperative phase, with a snapshot to return to
// every kRestoreEvery cycles (untimed), so every batch measures the same stretch of the run.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "coopmanip/sim/closed_loop.hpp"
#include "io/scenario.hpp"

namespace coopmanip::bench {

inline double worst(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

constexpr int kRestoreEvery = 1000;

struct Scene {
  explicit Scene(bool weld, const std::vector<std::string>& extra = {}) {
    const std::string src = COOPMANIP_SOURCE_DIR;
    std::vector<std::string> overrides = extra;
    if (weld) overrides.push_back("grasp.type=weld");
    scenario = io::loadScenario(src + "/scenarios/two_puma_box.yaml", overrides);
    model = std::make_unique<sim::LoopModel>(scenario.loop);
    data = std::make_unique<sim::LoopData>(*model);
    data->setpoint = scenario.setpoint;
    sim::reset(*model, *data);
    while (data->world.mj->time < 1.2) sim::cycle(*model, *data);
    snapshot = mj_makeData(model->world.mj.get());
    mj_copyData(snapshot, model->world.mj.get(), data->world.mj.get());
    stick = StickState(data->world);
    // The torques the closed loop sends over the next kRestoreEvery cycles: BM_BareStep replays them, so both
    // benchmarks simulate the same motion with the same contacts.
    for (int k = 0; k < kRestoreEvery; ++k) {
      sim::cycle(*model, *data);
      torques.emplace_back(data->sample.torques);
    }
    restore();
  }
  ~Scene() { mj_deleteData(snapshot); }
  void restore() {
    mj_copyData(data->world.mj.get(), model->world.mj.get(), snapshot);
    stick.restore(data->world);
  }
  // Counts cycles; after kRestoreEvery, goes back to the snapshot, untimed. Returns this cycle's index.
  int next(benchmark::State& state) {
    if (cycle_ == kRestoreEvery) {
      state.PauseTiming();
      restore();
      cycle_ = 0;
      state.ResumeTiming();
    }
    return cycle_++;
  }

  // Which grasps stick and where (the friction grasp's run-owned model copy), restored with the data.
  struct StickState {
    StickState() = default;
    explicit StickState(const sim::WorldData& w) : sticking(w.sticking), p_OG_last(w.p_OG_last) {
      if (!w.stick_model) return;
      const mjModel* m = w.stick_model.get();
      eq_active.assign(m->eq_active, m->eq_active + m->neq);
      eq_data.assign(m->eq_data, m->eq_data + mjNEQDATA * m->neq);
    }
    void restore(sim::WorldData& w) const {
      w.sticking = sticking;
      w.p_OG_last = p_OG_last;
      if (!w.stick_model) return;
      std::copy(eq_active.begin(), eq_active.end(), w.stick_model->eq_active);
      std::copy(eq_data.begin(), eq_data.end(), w.stick_model->eq_data);
    }
    std::array<bool, sim::kMaxArms> sticking{};
    std::array<Eigen::Vector3d, sim::kMaxArms> p_OG_last;
    std::vector<mjtByte> eq_active;
    std::vector<mjtNum> eq_data;
  };

  io::Scenario scenario;
  StickState stick;
  std::unique_ptr<sim::LoopModel> model;
  std::unique_ptr<sim::LoopData> data;
  mjData* snapshot = nullptr;
  int cycle_ = 0;
  std::vector<control::PerArm<model::ArmVector, sim::kN>> torques;  // per cycle, per arm
};

}  // namespace coopmanip::bench
