#pragma once

// Studies: many runs of one scenario with some of its settings varied, described in a YAML file
// (docs/studies.md). A study is a base scenario, a duration, settings for every case, and parameters: any
// scenario path with a list of values (a grid: the cross product of every list), a list of named variants
// (each a set of settings) or a distribution (uniform, normal, choice) drawn `samples` times from `seed`; every case may be repeated. loadStudy expands the cases
// and checks every value they use the way a scenario file is checked, before anything runs. The same file
// gives the same cases, in the same order, on every machine (the draws are the study's own, from a 64-bit
// Mersenne Twister).

#include <cstdint>
#include <string>
#include <vector>

namespace coopmanip::io {

/// One varied setting.
struct StudyParameter {
  enum class Kind { kList, kUniform, kNormal, kChoice };
  std::string path;  // the scenario's dotted path ("controller.kp")
  Kind kind = Kind::kList;
  std::vector<std::string> values;  // kList, kChoice: each value as --set takes it ("40", "[0.85, 1]")
  // A list of named variants (`name: {variants: {a: {path: value, ...}, ...}}`): values are the variants'
  // names, and each one's settings ("path=value") are what a case with it is given; path is only a name.
  std::vector<std::vector<std::string>> variants;
  double a = 0.0, b = 0.0;          // kUniform: [a, b); kNormal: mean a, standard deviation b
  int line = 0;                     // where the study file gives it
};

/// One run of the study.
struct StudyCase {
  long index = 0;                   // 0-based, in the study's order
  std::vector<std::string> values;  // per parameter, as --set takes it
  int repeat = 0;                   // 0-based
};

struct Study {
  std::string name;                   // the file's stem
  std::string source;                 // the study file
  std::string scenario;               // the base scenario file (relative paths are the study file's)
  double duration = 0.0;              // s of sim time per case
  std::vector<std::string> settings;  // "path=value" for every case, before the parameters
  std::vector<StudyParameter> parameters;
  long samples = 0;        // draws of the distributions (0: no distribution)
  std::uint64_t seed = 1;  // of the draws
  int repeat = 1;          // runs of each case; a repeat r > 0 adds r to the scenario's sensors.seed
  std::uint64_t base_sensor_seed = 0;  // the base scenario's (with the settings)
  std::vector<StudyCase> cases;
  std::string fingerprint;  // 16 hex digits of the scenario file, the duration, the settings and every case

  /// Everything --set would be given for this case: the settings, then its parameters' values.
  std::vector<std::string> overrides(const StudyCase& c) const;
};

/// Reads and expands a study file. Every value a case can take is checked against the base scenario (a list's
/// and a choice's every value, a uniform's bounds, the least and the greatest normal draw). Throws InputError
/// naming the file, the line and the field ("parameters.controller.kp: expected a number from 0 to 1e+09
/// (1/s^2), got '-3'").
Study loadStudy(const std::string& path);

/// The cases of shard `k` of `n` (every n-th from the k-th, 0-based); all of them for 0 of 1.
std::vector<long> shardCases(const Study& study, long k, long n);

}  // namespace coopmanip::io
