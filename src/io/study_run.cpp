#include "io/study_run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "coopmanip/run/run.hpp"
#include "io/input_error.hpp"
#include "coopmanip/run/session.hpp"
#include "io/run_record.hpp"
#include "io/run_summary.hpp"
#include "io/scenario.hpp"

namespace coopmanip::io {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

// What names the cell or the run's timing rather than what the run did: not figures.
const std::set<std::string>& notFigures() {
  static const std::set<std::string> keys{"scenario",        "grasp_type",   "arms",
                                          "members",         "wall_s",       "realtime_factor",
                                          "member_tensions", "safety_events"};
  return keys;
}

void flatten(const Json& j, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string name = prefix + it.key();
    if (prefix.empty() && notFigures().count(it.key())) continue;
    const Json& v = it.value();
    if (v.is_object())
      flatten(v, name + ".", out);
    else if (v.is_null())
      out.emplace_back(name, "");
    else if (v.is_string())
      out.emplace_back(name, v.get<std::string>());
    else if (!v.is_array())
      out.emplace_back(name, v.dump());  // numbers as the shortest text that reads back the same; true, false
  }
}

std::string eventText(const control::SafetyEvent& e) {
  char t[32];
  std::snprintf(t, sizeof t, "t = %.3f s: ", e.t);
  return t + std::string(control::safetyKindName(e.kind)) + ": " + e.message;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Writes `text` to `path` through a temporary file, so that the old file stays whole until the new one is.
void writeWhole(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) throw InputError(tmp.string(), 0, "", "cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path.string(), 0, "", "cannot write: " + ec.message());
}

std::string joinCsv(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) line += ',';
    line += csvField(fields[i]);
  }
  return line;
}

// The rows of a results.csv whose header is `header`: case -> line. Lines that are not whole rows (the last
// one of a crashed study) are left out. Throws InputError when the header is not `header`.
std::map<long, std::string> readRows(const fs::path& path, const std::string& header) {
  std::map<long, std::string> rows;
  const std::string text = readFile(path);
  std::size_t at = 0;
  bool first = true;
  std::string line;
  std::vector<std::string> fields;
  const std::size_t width = std::count(header.begin(), header.end(), ',') + 1;  // the names hold no comma
  while (at < text.size()) {
    std::size_t end = text.find('\n', at);
    if (end == std::string::npos) break;  // no newline: cut off mid-row
    line.assign(text, at, end - at);
    at = end + 1;
    // A quoted field may hold a newline: extend the line until its quotes close.
    while (!parseCsvLine(line, fields) && at < text.size()) {
      end = text.find('\n', at);
      if (end == std::string::npos) return rows;
      line.append("\n").append(text, at, end - at);
      at = end + 1;
    }
    if (first) {
      if (line != header)
        throw InputError(path.string(), 1, "columns",
                         "other columns than this study's (written by another version of coopmanip?)");
      first = false;
      continue;
    }
    if (fields.size() != width || fields[0].empty()) continue;
    try {
      rows[std::stol(fields[0])] = line;
    } catch (const std::exception&) {
    }
  }
  return rows;
}

Json readStudyJson(const fs::path& folder) {
  const fs::path path = folder / "study.json";
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path.string(), 0, "", "no study here (expected the study.json coopmanip batch writes)");
  try {
    return Json::parse(readFile(path));
  } catch (const Json::exception& e) {
    throw InputError(path.string(), 0, "", std::string("not valid JSON: ") + e.what());
  }
}

}  // namespace

std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

bool parseCsvLine(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(std::move(field));
  return !quoted;
}

std::vector<std::pair<std::string, std::string>> flattenFigures(const std::string& summary_json) {
  std::vector<std::pair<std::string, std::string>> out;
  flatten(Json::parse(summary_json), "", out);
  return out;
}

CaseResult runCase(const Study& study, long index, const std::string& log_dir,
                   const std::atomic<bool>* stop) {
  CaseResult result;
  result.index = index;
  const Clock::time_point start = Clock::now();
  try {
    if (index < 0 || index >= static_cast<long>(study.cases.size()))
      throw InputError(study.source, 0, "case",
                       "expected a case from 0 to " + std::to_string(study.cases.size() - 1) + ", got " +
                           std::to_string(index));
    Scenario scenario = loadScenario(study.scenario, study.overrides(study.cases[index]));
    scenario.duration = study.duration;
    const sim::LoopModel model(scenario.loop);
    run::Session session(model, scenario.setpoint, scenario.duration);
    const std::string grasp(sim::graspTypeName(model.world.grasp));
    if (!log_dir.empty()) {  // a case whose log is kept
      std::error_code ec;
      fs::create_directories(log_dir, ec);
    }
    RunRecord record(log_dir, session.current(), scenario.name, scenario.log, logContext(scenario));
    session.observe(record);
    session.run([stop] { return stop && stop->load(std::memory_order_relaxed); });
    if (!session.done()) {
      result.stopped = true;
      return result;
    }
    if (!record.problems().empty()) {
      const std::string& problem = record.problems().front();
      throw InputError(log_dir, 0, "", problem.substr(0, problem.find('\n')));
    }
    const RunSummary& s = record.summary();
    result.figures = flattenFigures(s.json(0.0, scenario.name, grasp));
    if (!s.events().empty()) {
      result.status = "latched";
      result.message = eventText(s.events().front());
    }
  } catch (const std::exception& e) {  // InputError, SimError, ModelError, GraspError: the case's own trouble
    result.status = "error";
    result.message = e.what();
    result.figures.clear();
  }
  result.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

StudyResults::StudyResults(const Study& study, const std::string& folder, const std::string& shard)
    : study_(study), folder_(folder) {
  // The columns: the case, its parameters, every figure of the base scenario's summary, how it ended.
  columns_ = {"case", "repeat"};
  for (const StudyParameter& p : study.parameters) columns_.push_back(p.path);
  {
    const Scenario base = loadScenario(study.scenario, study.settings);
    const sim::LoopModel model(base.loop);
    const sim::LoopData data(model);
    RunSummary summary;
    summary.describeCell(model, data);
    for (const auto& [name, value] : flattenFigures(summary.json(0.0, "", ""))) {
      for (const StudyParameter& p : study.parameters)
        if (p.path == name)  // a variants parameter's name: one column each
          throw InputError(study.source, p.line, "parameters." + p.path,
                           "is also the name of a figure's column in results.csv: expected another name");
      columns_.push_back(name);
    }
  }
  for (const char* c : {"status", "message", "wall_s"}) columns_.push_back(c);
  const std::string header = joinCsv(columns_);

  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw InputError(folder, 0, "--out", "cannot create the folder: " + ec.message());
  const fs::path dir(folder);
  if (fs::exists(dir / "study.json", ec)) {
    const Json j = readStudyJson(dir);
    if (j.value("fingerprint", "") != study.fingerprint)
      throw InputError((dir / "study.json").string(), 0, "fingerprint",
                       "this folder holds the results of another study (or of this one before it changed): " +
                           j.value("study", std::string("?")) + " " +
                           j.value("fingerprint", std::string("?")) + ", not " + study.name + " " +
                           study.fingerprint + "; use another --out");
    if (j.value("shard", "0/1") != shard)
      throw InputError((dir / "study.json").string(), 0, "shard",
                       "this folder holds shard " + j.value("shard", std::string("0/1")) + ", not " + shard +
                           "; use another --out");
  }
  Json j;
  j["study"] = study.name;
  j["source"] = study.source;
  j["scenario"] = study.scenario;
  j["duration_s"] = study.duration;
  j["fingerprint"] = study.fingerprint;
  j["cases"] = study.cases.size();
  j["shard"] = shard;
  writeWhole(dir / "study.json", j.dump(2) + "\n");
  if (fs::exists(path(), ec)) rows_ = readRows(path(), header);
  finish();  // the header, and no partial row left for the appends to follow
}

std::string StudyResults::path() const { return (fs::path(folder_) / "results.csv").string(); }

void StudyResults::add(const CaseResult& r) {
  const StudyCase& c = study_.cases.at(r.index);
  std::vector<std::string> cells;
  cells.reserve(columns_.size());
  cells.push_back(std::to_string(r.index));
  cells.push_back(std::to_string(c.repeat));
  for (const std::string& v : c.values) cells.push_back(v);
  const std::size_t first_figure = cells.size();
  cells.resize(columns_.size() - 3);
  for (std::size_t i = first_figure; i < cells.size(); ++i) {  // by name; a figure the base lacks is left out
    const auto it = std::find_if(r.figures.begin(), r.figures.end(),
                                 [&](const auto& f) { return f.first == columns_[i]; });
    if (it != r.figures.end()) cells[i] = it->second;
  }
  char wall[32];
  std::snprintf(wall, sizeof wall, "%.3f", r.wall_s);
  cells.push_back(r.status);
  cells.push_back(r.message);
  cells.push_back(wall);
  const std::string line = joinCsv(cells);
  std::ofstream out(path(), std::ios::binary | std::ios::app);
  out << line << '\n';
  if (!out.flush())
    throw InputError(path(), 0, "", "cannot append the row of case " + std::to_string(r.index));
  rows_[r.index] = line;
}

void StudyResults::finish() {
  std::string text = joinCsv(columns_) + "\n";
  for (const auto& [index, line] : rows_) text.append(line).append("\n");
  writeWhole(path(), text);
}

BatchProgress runStudy(const Study& study, const BatchOptions& options,
                       const std::function<void(const BatchProgress&, const CaseResult&)>& progress) {
  StudyResults results(study, options.out,
                       std::to_string(options.shard_k) + "/" + std::to_string(options.shard_n));
  std::vector<long> pending;
  const std::vector<long> shard = shardCases(study, options.shard_k, options.shard_n);
  for (const long i : shard)
    if (!results.done(i)) pending.push_back(i);
  BatchProgress p;
  p.total = static_cast<long>(pending.size());
  p.skipped = static_cast<long>(shard.size() - pending.size());

  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed_to_write{false};
  std::mutex mutex;
  std::string write_error;
  const Clock::time_point start = Clock::now();
  const auto stopped = [&] {
    return failed_to_write.load() || (options.stop && options.stop->load(std::memory_order_relaxed));
  };
  const auto worker = [&] {
    for (;;) {
      if (stopped()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= pending.size()) return;
      const long index = pending[i];
      char name[32];
      std::snprintf(name, sizeof name, "%06ld", index);
      const std::string log_dir = options.keep_logs ? (fs::path(options.out) / "cases" / name).string() : "";
      // A case polls the caller's stop flag itself; a row that cannot be written ends the study between
      // cases.
      const CaseResult r = runCase(study, index, log_dir, options.stop);
      if (r.stopped) return;
      const std::lock_guard lock(mutex);
      try {
        results.add(r);
      } catch (const InputError& e) {
        write_error = e.what();
        failed_to_write = true;
        return;
      }
      ++p.done;
      if (r.status != "ok") ++p.failed;
      p.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
      p.eta_s = p.elapsed_s / static_cast<double>(p.done) * static_cast<double>(p.total - p.done);
      if (progress) progress(p, r);
    }
  };
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(pending.size())));
  {
    std::vector<std::jthread> threads;
    for (int t = 1; t < jobs; ++t) threads.emplace_back(worker);
    worker();
  }
  results.finish();
  if (failed_to_write) throw InputError(results.path(), 0, "", write_error);
  p.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
  return p;
}

std::pair<long, long> mergeResults(const std::vector<std::string>& folders, const std::string& out) {
  if (folders.empty()) throw InputError("merge", 0, "DIR", "expected at least one study folder");
  std::string fingerprint, header;
  Json first;
  std::map<long, std::string> rows;
  for (const std::string& folder : folders) {
    const Json j = readStudyJson(folder);
    const fs::path results = fs::path(folder) / "results.csv";
    const std::string text = readFile(results);
    const std::string h = text.substr(0, text.find('\n'));
    if (fingerprint.empty()) {
      fingerprint = j.value("fingerprint", "");
      header = h;
      first = j;
    } else if (j.value("fingerprint", "") != fingerprint) {
      throw InputError((fs::path(folder) / "study.json").string(), 0, "fingerprint",
                       "of another study than " + folders.front() + " (" +
                           j.value("fingerprint", std::string("?")) + ", not " + fingerprint +
                           "): shards of different studies do not merge");
    }
    for (auto& [index, line] : readRows(results, header)) rows.emplace(index, std::move(line));
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InputError(out, 0, "--out", "cannot create the folder: " + ec.message());
  std::string text = header + "\n";
  for (const auto& [index, line] : rows) text.append(line).append("\n");
  writeWhole(fs::path(out) / "results.csv", text);
  first["shard"] = "0/1";
  writeWhole(fs::path(out) / "study.json", first.dump(2) + "\n");
  return {static_cast<long>(rows.size()), first.value("cases", 0L)};
}

}  // namespace coopmanip::io
