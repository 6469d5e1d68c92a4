#include "io/study.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <string_view>

#include "io/input_error.hpp"
#include "io/scenario.hpp"

namespace coopmanip::io {

namespace {

namespace fs = std::filesystem;

constexpr long kMaxCases = 1000000;

int lineOf(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

[[noreturn]] void fail(const std::string& source, const YAML::Node& node, const std::string& field,
                       const std::string& problem) {
  throw InputError(source, lineOf(node), field, problem);
}

// A value as --set takes it: YAML in flow style ("40", "optimal", "[0.85, 1]").
std::string flowText(const YAML::Node& node) {
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

// The shortest text that reads back as the same double.
std::string numberText(double v) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, end) : std::to_string(v);
}

double number(const std::string& source, const YAML::Node& node, const std::string& field) {
  double v = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v))
    fail(source, node, field,
         "expected a number, got " + (node.IsScalar() ? "'" + node.Scalar() + "'" : "a list or map"));
  return v;
}

long integer(const std::string& source, const YAML::Node& node, const std::string& field, long lo, long hi) {
  long v = 0;
  if (!node.IsScalar() || !YAML::convert<long>::decode(node, v) || v < lo || v > hi)
    fail(source, node, field,
         "expected a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " +
             (node.IsScalar() ? "'" + node.Scalar() + "'" : "a list or map"));
  return v;
}

// A uniform draw in [0, 1) from the top 53 bits: the same on every standard library (unlike
// std::uniform_real_distribution, whose algorithm is the library's own).
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// A standard normal draw (Box-Muller, one of the pair), again the same everywhere.
double standardNormal(std::mt19937_64& rng) {
  const double u1 = 1.0 - unit(rng), u2 = unit(rng);  // u1 in (0, 1]
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

StudyParameter readParameter(const std::string& source, const std::string& path, const YAML::Node& node) {
  const std::string field = "parameters." + path;
  StudyParameter p;
  p.path = path;
  p.line = lineOf(node);
  if (node.IsSequence()) {
    if (node.size() == 0) fail(source, node, field, "expected at least one value, got an empty list");
    p.kind = StudyParameter::Kind::kList;
    for (const YAML::Node& v : node) p.values.push_back(flowText(v));
    return p;
  }
  const char* expected =
      "expected a list of values, or {uniform: [lo, hi]}, {normal: [mean, std]}, {choice: [...]} or "
      "{variants: {name: {path: value, ...}, ...}}";
  if (!node.IsMap() || node.size() != 1) fail(source, node, field, expected);
  const std::string kind = node.begin()->first.Scalar();
  const YAML::Node args = node.begin()->second;
  if (kind == "variants") {  // a list whose every value is a named set of settings
    if (!args.IsMap() || args.size() == 0)
      fail(source, args, field + ".variants", "expected a map of names to maps of scenario paths and values");
    p.kind = StudyParameter::Kind::kList;
    for (const auto& v : args) {
      const std::string name = v.first.Scalar();
      if (!v.second.IsMap())
        fail(source, v.second, field + ".variants." + name, "expected a map of scenario paths to values ({} for none)");
      p.values.push_back(name);
      p.variants.emplace_back();
      for (const auto& kv : v.second) p.variants.back().push_back(kv.first.Scalar() + "=" + flowText(kv.second));
    }
    return p;
  }
  if (kind == "choice") {
    if (!args.IsSequence() || args.size() == 0)
      fail(source, args, field + ".choice", "expected a list of at least one value");
    p.kind = StudyParameter::Kind::kChoice;
    for (const YAML::Node& v : args) p.values.push_back(flowText(v));
    return p;
  }
  if (kind != "uniform" && kind != "normal") fail(source, node, field, expected + (", got '" + kind + "'"));
  if (!args.IsSequence() || args.size() != 2)
    fail(source, args, field + "." + kind,
         kind == "uniform" ? "expected [lo, hi], two numbers" : "expected [mean, std], two numbers");
  p.a = number(source, args[0], field + "." + kind);
  p.b = number(source, args[1], field + "." + kind);
  if (kind == "uniform") {
    p.kind = StudyParameter::Kind::kUniform;
    if (!(p.a < p.b))
      fail(source, args, field + ".uniform",
           "expected lo < hi, got [" + numberText(p.a) + ", " + numberText(p.b) + "]");
  } else {
    p.kind = StudyParameter::Kind::kNormal;
    if (!(p.b >= 0.0))
      fail(source, args, field + ".normal", "expected a standard deviation >= 0, got " + numberText(p.b));
  }
  return p;
}

// FNV-1a, 64 bits: a fingerprint of the study's definition, not a security measure.
struct Fingerprint {
  std::uint64_t h = 1469598103934665603ULL;
  void add(const std::string& s) {
    for (const unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
    h = (h ^ 0xff) * 1099511628211ULL;  // a separator no text holds
  }
  std::string hex() const {
    char buffer[17];
    std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
    return buffer;
  }
};

}  // namespace

std::vector<std::string> Study::overrides(const StudyCase& c) const {
  std::vector<std::string> out = settings;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const StudyParameter& p = parameters[i];
    if (p.variants.empty()) {
      out.push_back(p.path + "=" + c.values[i]);
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(std::find(p.values.begin(), p.values.end(), c.values[i]) - p.values.begin());
    if (k < p.variants.size()) out.insert(out.end(), p.variants[k].begin(), p.variants[k].end());
  }
  if (c.repeat > 0) out.push_back("sensors.seed=" + std::to_string(base_sensor_seed + c.repeat));
  return out;
}

namespace {

// The file's top-level keys, and scenario, duration and set.
void readBase(const std::string& path, const YAML::Node& root, Study& study) {
  if (!root.IsMap())
    fail(path, root, "", "expected a map (scenario, duration, set, parameters, samples, seed, repeat)");
  static const std::set<std::string> known{"scenario", "duration", "set",   "parameters",
                                           "samples",  "seed",     "repeat"};
  for (const auto& kv : root)
    if (!known.count(kv.first.Scalar()))
      fail(path, kv.first, kv.first.Scalar(),
           "unknown key; allowed: scenario, duration, set, parameters, samples, seed, repeat");

  const YAML::Node scenario = root["scenario"];
  if (!scenario || !scenario.IsScalar())
    fail(path, scenario ? scenario : root, "scenario",
         "expected the base scenario's file (relative to this one)");
  const fs::path scenario_path = fs::path(scenario.Scalar()).is_absolute()
                                     ? fs::path(scenario.Scalar())
                                     : fs::path(path).parent_path() / scenario.Scalar();
  study.scenario = scenario_path.lexically_normal().string();
  std::error_code ec;
  if (!fs::is_regular_file(study.scenario, ec))
    fail(path, scenario, "scenario",
         "expected a scenario file, got '" + scenario.Scalar() + "' (no such file)");

  const YAML::Node duration = root["duration"];
  if (!duration) fail(path, root, "duration", "expected the sim time of each case (s), got nothing");
  study.duration = number(path, duration, "duration");
  if (!(study.duration > 0.0 && study.duration <= 86400.0))
    fail(path, duration, "duration",
         "expected a number from 0 (excluded) to 86400 (s), got '" + duration.Scalar() + "'");

  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap()) fail(path, set, "set", "expected a map of scenario paths to values");
    for (const auto& kv : set) study.settings.push_back(kv.first.Scalar() + "=" + flowText(kv.second));
  }
}

// parameters (each a list or a distribution), samples, seed and repeat.
void readParameters(const std::string& path, const YAML::Node& root, Study& study) {
  const YAML::Node parameters = root["parameters"];
  if (!parameters || !parameters.IsMap() || parameters.size() == 0)
    fail(path, parameters ? parameters : root, "parameters",
         "expected a map of scenario paths to a list of values or a distribution");
  for (const auto& kv : parameters) {
    const std::string p = kv.first.Scalar();
    for (const StudyParameter& q : study.parameters)
      if (q.path == p) fail(path, kv.first, "parameters." + p, "given twice");
    study.parameters.push_back(readParameter(path, p, kv.second));
  }
  bool distributions = false;
  for (const StudyParameter& p : study.parameters) distributions |= p.kind != StudyParameter::Kind::kList;
  if (const YAML::Node samples = root["samples"]) {
    if (!distributions)
      fail(path, samples, "samples", "given, but no parameter has a distribution to draw from");
    study.samples = integer(path, samples, "samples", 1, kMaxCases);
  } else if (distributions) {
    fail(path, root, "samples", "expected how many draws of the distributions to run, got nothing");
  }
  if (const YAML::Node seed = root["seed"])
    study.seed = static_cast<std::uint64_t>(integer(path, seed, "seed", 0, 2147483647));
  if (const YAML::Node repeat = root["repeat"])
    study.repeat = static_cast<int>(integer(path, repeat, "repeat", 1, 1000));
}

// The draws: samples x (every distribution, in the file's order), the same for every grid point.
std::vector<std::vector<std::string>> drawSamples(const Study& study) {
  std::vector<std::vector<std::string>> draws(std::max(1L, study.samples));
  std::mt19937_64 rng(study.seed);
  for (long s = 0; s < study.samples; ++s)
    for (const StudyParameter& p : study.parameters) switch (p.kind) {
        case StudyParameter::Kind::kList:
          break;
        case StudyParameter::Kind::kUniform:
          draws[s].push_back(numberText(p.a + (p.b - p.a) * unit(rng)));
          break;
        case StudyParameter::Kind::kNormal:
          draws[s].push_back(numberText(p.a + p.b * standardNormal(rng)));
          break;
        case StudyParameter::Kind::kChoice:
          draws[s].push_back(
              p.values[static_cast<std::size_t>(unit(rng) * static_cast<double>(p.values.size()))]);
          break;
      }
  return draws;
}

// The cases: the grid of the lists (the last varies fastest) x the draws x the repeats.
void makeCases(const std::string& path, const YAML::Node& root, const std::vector<std::vector<std::string>>& draws,
               Study& study) {
  const YAML::Node parameters = root["parameters"];
  long grid = 1;
  for (const StudyParameter& p : study.parameters)
    if (p.kind == StudyParameter::Kind::kList) {
      grid *= static_cast<long>(p.values.size());
      if (grid > kMaxCases)
        fail(path, parameters, "parameters", "expected at most 1000000 cases, the grid has more");
    }
  const long total = grid * static_cast<long>(draws.size()) * study.repeat;
  if (total > kMaxCases)
    fail(path, root, "parameters", "expected at most 1000000 cases, got " + std::to_string(total));
  for (long g = 0; g < grid; ++g)
    for (std::size_t s = 0; s < draws.size(); ++s)
      for (int r = 0; r < study.repeat; ++r) {
        StudyCase c;
        c.index = static_cast<long>(study.cases.size());
        c.repeat = r;
        long rest = g;
        std::size_t drawn = 0;
        // The grid's last list varies fastest.
        std::vector<std::string> grid_values(study.parameters.size());
        for (std::size_t i = study.parameters.size(); i-- > 0;)
          if (study.parameters[i].kind == StudyParameter::Kind::kList) {
            const long n = static_cast<long>(study.parameters[i].values.size());
            grid_values[i] = study.parameters[i].values[static_cast<std::size_t>(rest % n)];
            rest /= n;
          }
        for (std::size_t i = 0; i < study.parameters.size(); ++i)
          c.values.push_back(study.parameters[i].kind == StudyParameter::Kind::kList ? grid_values[i]
                                                                                     : draws[s][drawn++]);
        study.cases.push_back(std::move(c));
      }
}

// Every value any case takes, checked once against the base scenario with the settings.
void checkValues(const std::string& path, const YAML::Node& root, const std::vector<std::vector<std::string>>& draws,
                 Study& study) {
  try {
    const Scenario base = loadScenario(study.scenario, study.settings);
    study.base_sensor_seed = base.loop.sensor_noise.seed;
  } catch (const InputError& e) {
    if (std::string_view(e.what()).rfind("--set", 0) != 0) throw;  // the scenario file itself
    fail(path, root["set"], "set." + e.field(), e.problem());
  }
  std::set<std::string> checked;
  const auto check = [&](const StudyParameter& p, const std::string& value) {
    if (!checked.insert(p.path + "=" + value).second) return;
    std::vector<std::string> overrides = study.settings;
    std::string field = "parameters." + p.path;
    if (p.variants.empty()) {
      overrides.push_back(p.path + "=" + value);
    } else {  // a variant's settings together
      const std::size_t k = static_cast<std::size_t>(std::find(p.values.begin(), p.values.end(), value) - p.values.begin());
      overrides.insert(overrides.end(), p.variants[k].begin(), p.variants[k].end());
      field += ".variants." + value;
    }
    try {
      loadScenario(study.scenario, overrides);
    } catch (const InputError& e) {  // the base scenario loads (checked above): the value is at fault
      throw InputError(path, p.line, p.variants.empty() ? field : field + "." + e.field(), e.problem());
    }
  };
  for (std::size_t i = 0; i < study.parameters.size(); ++i) {
    const StudyParameter& p = study.parameters[i];
    if (p.kind == StudyParameter::Kind::kUniform) {
      check(p, numberText(p.a));
      check(p, numberText(p.b));
    } else if (p.kind != StudyParameter::Kind::kNormal) {
      for (const std::string& v : p.values) check(p, v);
    }
  }
  for (std::size_t i = 0, drawn = 0; i < study.parameters.size(); ++i) {
    if (study.parameters[i].kind == StudyParameter::Kind::kList) continue;
    if (study.parameters[i].kind == StudyParameter::Kind::kNormal) {
      // A setting's range is an interval: the least and the greatest draw stand for every one.
      std::size_t lo = 0, hi = 0;
      for (std::size_t s = 1; s < static_cast<std::size_t>(study.samples); ++s) {
        if (std::stod(draws[s][drawn]) < std::stod(draws[lo][drawn])) lo = s;
        if (std::stod(draws[s][drawn]) > std::stod(draws[hi][drawn])) hi = s;
      }
      check(study.parameters[i], draws[lo][drawn]);
      check(study.parameters[i], draws[hi][drawn]);
    }
    ++drawn;
  }
}

// What the results depend on: the scenario file's text, the duration and every case's overrides.
std::string fingerprintOf(const Study& study) {
  Fingerprint f;
  std::ifstream scenario_file(study.scenario, std::ios::binary);
  std::ostringstream text;
  text << scenario_file.rdbuf();
  f.add(text.str());
  f.add(numberText(study.duration));
  for (const StudyCase& c : study.cases)
    for (const std::string& o : study.overrides(c)) f.add(o);
  return f.hex();
}

}  // namespace

Study loadStudy(const std::string& path) {
  Study study;
  study.source = path;
  study.name = fs::path(path).stem().string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "", "cannot read the study file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path, e.mark.line + 1, "", "not valid YAML: " + e.msg);
  }
  readBase(path, root, study);
  readParameters(path, root, study);
  const std::vector<std::vector<std::string>> draws = drawSamples(study);
  makeCases(path, root, draws, study);
  checkValues(path, root, draws, study);
  study.fingerprint = fingerprintOf(study);
  return study;
}

std::vector<long> shardCases(const Study& study, long k, long n) {
  std::vector<long> out;
  for (long i = k; i < static_cast<long>(study.cases.size()); i += n) out.push_back(i);
  return out;
}

}  // namespace coopmanip::io
