// Study files: the cases they expand to, their draws, and the one-line errors for what they get wrong; one
// case run through the library against the same scenario run directly.

#include "io/study.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>

#include "coopmanip/run/run.hpp"
#include "io/input_error.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"
#include "io/study_run.hpp"
#include "support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using coopmanip::io::InputError;
using coopmanip::io::loadStudy;
using coopmanip::io::Study;
using coopmanip::io::StudyParameter;

const std::string kScenario = std::string(COOPMANIP_SOURCE_DIR) + "/scenarios/two_puma_box.yaml";

std::string studyFile(const std::string& name, const std::string& body) {
  return coopmanip::test::writeTempFile(name + ".yaml", "scenario: " + kScenario + "\n" + body);
}

// The message loadStudy throws for this study, or "" when it loads.
std::string errorOf(const std::string& name, const std::string& body) {
  try {
    loadStudy(studyFile(name, body));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(StudyFile, AGridIsTheCrossProductWithTheLastListFastest) {
  const Study s = loadStudy(studyFile("grid",
                                      "duration: 0.5\nparameters:\n  controller.kp: [10, 20, 40]\n"
                                      "  controller.kv: [5, 8]\n"));
  EXPECT_EQ(s.name, "grid");
  EXPECT_DOUBLE_EQ(s.duration, 0.5);
  ASSERT_EQ(s.cases.size(), 6u);
  const std::vector<std::vector<std::string>> expected{{"10", "5"}, {"10", "8"}, {"20", "5"},
                                                       {"20", "8"}, {"40", "5"}, {"40", "8"}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(s.cases[i].index, static_cast<long>(i));
    EXPECT_EQ(s.cases[i].values, expected[i]) << "case " << i;
  }
  EXPECT_EQ(s.overrides(s.cases[3]), (std::vector<std::string>{"controller.kp=20", "controller.kv=8"}));
}

TEST(StudyFile, SettingsComeFirstAndVectorValuesStayWhole) {
  const Study s =
      loadStudy(studyFile("vectors",
                          "duration: 1\nset:\n  controller.internal_forces: optimal\nparameters:\n"
                          "  errors.arm_mass: [[0.85, 1], [1, 1]]\n"));
  ASSERT_EQ(s.cases.size(), 2u);
  EXPECT_EQ(s.overrides(s.cases[0]),
            (std::vector<std::string>{"controller.internal_forces=optimal", "errors.arm_mass=[0.85, 1]"}));
}

// A list of named variants: each case takes one variant's settings together, under the variant's name.
TEST(StudyFile, VariantsAreNamedSetsOfSettingsInTheGrid) {
  const Study s = loadStudy(studyFile("variants",
                                      "duration: 1\nparameters:\n  variant:\n    variants:\n"
                                      "      stiff: {controller.kp: 60, controller.kv: 15}\n      plain: {}\n"
                                      "  errors.friction: [1, 0.8]\n"));
  ASSERT_EQ(s.cases.size(), 4u);
  EXPECT_EQ(s.cases[1].values, (std::vector<std::string>{"stiff", "0.8"}));
  EXPECT_EQ(s.overrides(s.cases[1]),
            (std::vector<std::string>{"controller.kp=60", "controller.kv=15", "errors.friction=0.8"}));
  EXPECT_EQ(s.overrides(s.cases[2]), (std::vector<std::string>{"errors.friction=1"}));
  // A variant's settings are checked together, and a bad one is named by the variant and the setting.
  const std::string bad = errorOf("bad_variant",
                                  "duration: 1\nparameters:\n  variant:\n    variants:\n"
                                  "      loose: {controller.scheme: decentralized, controller.load_distribution: "
                                  "pseudo_inverse}\n");
  EXPECT_NE(bad.find("parameters.variant.variants.loose.controller.load_distribution: decentralized distributes "
                     "no object wrench"),
            std::string::npos)
      << bad;
  EXPECT_NE(errorOf("not_a_map", "duration: 1\nparameters:\n  variant: {variants: [a, b]}\n")
                .find("parameters.variant.variants: expected a map of names"),
            std::string::npos);
}

// A variants parameter names a results.csv column: one a figure already has is refused.
TEST(StudyResultsFile, AParameterNamedLikeAFigureIsRefused) {
  const Study s = loadStudy(studyFile("scheme_column",
                                      "duration: 1\nparameters:\n  scheme:\n    variants:\n"
                                      "      plain: {}\n      stiff: {controller.kp: 60}\n"));
  const std::string folder = (fs::temp_directory_path() / "coopmanip_scheme_column").string();
  fs::remove_all(folder);
  try {
    coopmanip::io::StudyResults results(s, folder);
    ADD_FAILURE() << "a parameter named scheme opened a results table";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("parameters.scheme: is also the name of a figure's column"),
              std::string::npos)
        << e.what();
  }
}

TEST(StudyFile, DrawsAreTheSeedsAndStayInTheirRange) {
  const std::string body =
      "duration: 1\nsamples: 50\nseed: 7\nparameters:\n  errors.object_mass: {uniform: [0.8, 1.2]}\n"
      "  errors.friction: {normal: [1.0, 0.05]}\n  controller.internal_forces: {choice: [fixed, optimal]}\n";
  const Study a = loadStudy(studyFile("draws", body));
  const Study b = loadStudy(studyFile("draws_again", body));
  ASSERT_EQ(a.cases.size(), 50u);
  double mean_mass = 0.0, mean_mu = 0.0;
  int optimal = 0;
  for (std::size_t i = 0; i < a.cases.size(); ++i) {
    EXPECT_EQ(a.cases[i].values, b.cases[i].values) << "the same file, the same draws";
    const double mass = std::stod(a.cases[i].values[0]);
    EXPECT_GE(mass, 0.8);
    EXPECT_LT(mass, 1.2);
    mean_mass += mass / 50.0;
    mean_mu += std::stod(a.cases[i].values[1]) / 50.0;
    optimal += a.cases[i].values[2] == "optimal";
  }
  EXPECT_NEAR(mean_mass, 1.0, 0.05);
  EXPECT_NEAR(mean_mu, 1.0, 0.03);
  EXPECT_GT(optimal, 10);
  EXPECT_LT(optimal, 40);
  EXPECT_EQ(a.fingerprint, b.fingerprint);
  std::string other = body;
  other.replace(other.find("seed: 7"), 7, "seed: 8");
  const Study d = loadStudy(studyFile("draws_seed8", other));
  EXPECT_NE(d.cases[0].values[0], a.cases[0].values[0]) << "another seed, other draws";
  EXPECT_NE(d.fingerprint, a.fingerprint);
}

TEST(StudyFile, GridPointsShareTheDrawsAndRepeatsChangeOnlyTheSensorSeed) {
  const Study s =
      loadStudy(studyFile("mixed",
                          "duration: 1\nsamples: 2\nrepeat: 2\nparameters:\n  controller.kp: [20, 40]\n"
                          "  errors.object_mass: {uniform: [0.9, 1.1]}\n"));
  ASSERT_EQ(s.cases.size(), 8u);  // 2 grid points x 2 draws x 2 repeats
  EXPECT_EQ(s.cases[0].values[1], s.cases[4].values[1]) << "each grid point gets the same draws";
  EXPECT_EQ(s.cases[0].values, s.cases[1].values);
  EXPECT_EQ(s.cases[1].repeat, 1);
  const auto repeated = s.overrides(s.cases[1]);
  EXPECT_EQ(repeated.back(), "sensors.seed=" + std::to_string(s.base_sensor_seed + 1));
  EXPECT_EQ(s.overrides(s.cases[0]).size(), 2u) << "the first run of a case is the scenario's own";
}

TEST(StudyFile, EveryMistakeIsOneLineNamingTheFieldAndItsLine) {
  const std::string p = "parameters:\n  controller.kp: [10, 20]\n";
  EXPECT_NE(errorOf("no_duration", p).find("duration: expected the sim time"), std::string::npos);
  const std::string bad_value = errorOf("bad_value", "duration: 1\nparameters:\n  controller.kp: [10, -3]\n");
  EXPECT_NE(bad_value.find("bad_value.yaml:4: parameters.controller.kp: expected a number from 0"),
            std::string::npos)
      << bad_value;
  const std::string bad_path = errorOf("bad_path", "duration: 1\nparameters:\n  controller.kpp: [1]\n");
  EXPECT_NE(bad_path.find("parameters.controller.kpp: unknown setting"), std::string::npos) << bad_path;
  EXPECT_NE(
      errorOf("bad_uniform", "duration: 1\nsamples: 3\nparameters:\n  errors.friction: {uniform: [2, 1]}\n")
          .find("parameters.errors.friction.uniform: expected lo < hi"),
      std::string::npos);
  // Both bounds are checked, so that no draw can leave the setting's range.
  EXPECT_NE(errorOf("uniform_range",
                    "duration: 1\nsamples: 3\nparameters:\n  errors.friction: {uniform: [0.5, 20]}\n")
                .find("parameters.errors.friction: expected a number from 0.05 to 10"),
            std::string::npos);
  EXPECT_NE(errorOf("no_samples", "duration: 1\nparameters:\n  errors.friction: {normal: [1, 0.1]}\n")
                .find("samples: expected how many draws"),
            std::string::npos);
  EXPECT_NE(
      errorOf("samples_no_draws", "duration: 1\nsamples: 4\n" + p).find("samples: given, but no parameter"),
      std::string::npos);
  EXPECT_NE(
      errorOf("unknown_kind", "duration: 1\nsamples: 4\nparameters:\n  errors.friction: {beta: [1, 2]}\n")
          .find("got 'beta'"),
      std::string::npos);
  EXPECT_NE(errorOf("unknown_key", "duration: 1\nrepeats: 2\n" + p).find("repeats: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf("bad_set", "duration: 1\nset:\n  controller.kv: fast\n" + p)
                .find("set.controller.kv: expected"),
            std::string::npos);
  EXPECT_NE(
      errorOf("scalar", "duration: 1\nparameters:\n  controller.kp: 10\n").find("expected a list of values"),
      std::string::npos);
  EXPECT_NE(errorOf("empty", "duration: 1\nparameters:\n  controller.kp: []\n").find("at least one value"),
            std::string::npos);
  const std::string missing =
      coopmanip::test::writeTempFile("missing_scenario.yaml", "scenario: nowhere.yaml\nduration: 1\n" + p);
  try {
    loadStudy(missing);
    ADD_FAILURE() << "a study of a missing scenario loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing_scenario.yaml:1: scenario: expected a scenario file"),
              std::string::npos)
        << e.what();
  }
  for (const char* name : {"no_duration", "bad_value", "bad_path", "unknown_key"})
    EXPECT_EQ(
        errorOf(name + std::string("_1"), "duration: 1\nparameters:\n  controller.kpp: [1]\n").find('\n'),
        std::string::npos);
}

TEST(StudyShard, ShardsPartitionTheCases) {
  const Study s =
      loadStudy(studyFile("shards", "duration: 1\nparameters:\n  controller.kp: [1, 2, 3, 4, 5, 6, 7]\n"));
  std::vector<int> seen(7, 0);
  for (long k = 0; k < 3; ++k)
    for (const long i : coopmanip::io::shardCases(s, k, 3)) {
      EXPECT_EQ(i % 3, k);
      ++seen[i];
    }
  EXPECT_EQ(seen, std::vector<int>(7, 1));
}

TEST(StudyCase, ACaseHasTheFiguresOfTheSameScenarioRunDirectly) {
  const Study s = loadStudy(studyFile("one_case", "duration: 0.6\nparameters:\n  controller.kp: [20, 45]\n"));
  const coopmanip::io::CaseResult r = coopmanip::io::runCase(s, 1);
  ASSERT_EQ(r.status, "ok") << r.message;

  coopmanip::io::Scenario scenario = coopmanip::io::loadScenario(kScenario, {"controller.kp=45"});
  const coopmanip::sim::LoopModel model(scenario.loop);
  coopmanip::run::Run run(model, scenario.setpoint, 0.6);
  coopmanip::io::RunSummary summary;
  summary.describeCell(model, run.data());
  while (!run.done()) {
    run.step();
    summary.add(run.sample());
  }
  const auto direct = coopmanip::io::flattenFigures(summary.json(0.0, "two_puma_box", "friction"));
  EXPECT_EQ(r.figures, direct);
  const auto rms =
      std::find_if(r.figures.begin(), r.figures.end(), [](auto& f) { return f.first == "control_steps"; });
  ASSERT_NE(rms, r.figures.end());
  EXPECT_EQ(rms->second, "600");
}

TEST(StudyCase, ACaseThatLatchesIsAResultWithItsEvent) {
  // At a fifth of the friction the homework's -15 N cannot carry the box: the monitor latches when it drops.
  const Study s = loadStudy(studyFile("dropping",
                                      "duration: 1\nset:\n  controller.internal_forces: fixed\n"
                                      "parameters:\n  errors.friction: [0.2]\n"));
  const coopmanip::io::CaseResult r = coopmanip::io::runCase(s, 0);
  EXPECT_EQ(r.status, "latched");
  EXPECT_NE(r.message.find("t = "), std::string::npos) << r.message;
  EXPECT_FALSE(r.figures.empty());
  const coopmanip::io::CaseResult outside = coopmanip::io::runCase(s, 5);
  EXPECT_EQ(outside.status, "error");
  EXPECT_NE(outside.message.find("expected a case from 0 to 0"), std::string::npos) << outside.message;
}

TEST(StudyCase, AStopFlagEndsACaseWithoutAResult) {
  const Study s = loadStudy(studyFile("stopped", "duration: 5\nparameters:\n  controller.kp: [30]\n"));
  std::atomic<bool> stop{true};
  const coopmanip::io::CaseResult r = coopmanip::io::runCase(s, 0, "", &stop);
  EXPECT_TRUE(r.stopped);
}

TEST(StudyCsv, FieldsWithCommasAndQuotesReadBackWhole) {
  using coopmanip::io::csvField;
  const std::string line = csvField("[0.85, 1]") + "," + csvField("say \"hi\"") + "," + csvField("plain");
  std::vector<std::string> fields;
  ASSERT_TRUE(coopmanip::io::parseCsvLine(line, fields));
  EXPECT_EQ(fields, (std::vector<std::string>{"[0.85, 1]", "say \"hi\"", "plain"}));
  EXPECT_FALSE(coopmanip::io::parseCsvLine("1,\"open", fields)) << "a row cut off inside quotes is not whole";
}

}  // namespace

namespace {

// The studies shipped in studies/ load, expand to the cases their comments say, and check clean.
TEST(StudyFile, TheShippedStudiesLoad) {
  const std::map<std::string, std::size_t> expected{
      {"gain_sweep", 9},          {"robustness", 24},           {"mass_friction_sampled", 32},
      {"pick_place_robustness", 100}, {"scheme_gains", 6},      {"schemes_two_puma_box", 40},
      {"schemes_three_panda_table", 40}, {"schemes_four_arm_panel", 40}};
  std::size_t seen = 0;
  for (const auto& entry : fs::directory_iterator(std::string(COOPMANIP_SOURCE_DIR) + "/studies")) {
    if (entry.path().extension() != ".yaml") continue;
    const Study s = loadStudy(entry.path().string());
    ASSERT_TRUE(expected.count(s.name)) << "a study this test does not know: " << s.name;
    EXPECT_EQ(s.cases.size(), expected.at(s.name)) << s.name;
    ++seen;
  }
  EXPECT_EQ(seen, expected.size());
}

}  // namespace

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// README's study is studies/gain_sweep.yaml: every setting line it shows is in the file.
TEST(StudyFile, TheReadmesStudyIsTheShippedOne) {
  const std::string readme = slurp(std::string(COOPMANIP_SOURCE_DIR) + "/README.md");
  const std::string file = slurp(std::string(COOPMANIP_SOURCE_DIR) + "/studies/gain_sweep.yaml");
  const auto begin = readme.find("```yaml", readme.find("## Studies"));
  ASSERT_NE(begin, std::string::npos);
  const auto end = readme.find("```", begin + 7);
  std::istringstream block(readme.substr(begin + 7, end - begin - 7));
  int lines = 0;
  for (std::string line; std::getline(block, line);) {
    line = line.substr(0, line.find('#'));
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (line.empty()) continue;
    EXPECT_NE(file.find(line), std::string::npos)
        << "README shows '" << line << "', not in studies/gain_sweep.yaml";
    ++lines;
  }
  EXPECT_GE(lines, 4);
}

}  // namespace
