#include "io/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include "coopmanip/control/cooperative_controller.hpp"
#include "coopmanip/control/task.hpp"
#include "io/input_error.hpp"
#include "io/run_log.hpp"
#include "io/signal_schema.hpp"
#include "io/study_run.hpp"

namespace coopmanip::io {

namespace fs = std::filesystem;

namespace {

// A plot size gnuplot can draw and gnuplot itself, or a PlotError saying what to do.
void checkPlotting(int width, int height) {
  if (width < 100 || height < 100 || width > 10000 || height > 10000)
    throw PlotError("plot size " + std::to_string(width) + "x" + std::to_string(height) +
                    ": expected 100 to 10000 pixels each way");
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    throw PlotError("plots need the gnuplot program: install the Debian package gnuplot-nox");
}

// Runs the script through gnuplot and checks that it wrote every file; `source` names the data in errors.
void runGnuplot(const std::string& script, const std::vector<std::string>& files, const std::string& source) {
  std::FILE* gnuplot = popen("gnuplot 2>&1", "w");
  if (!gnuplot) throw PlotError("cannot start gnuplot");
  std::fwrite(script.data(), 1, script.size(), gnuplot);
  const int status = pclose(gnuplot);
  if (status != 0)
    throw PlotError("gnuplot failed (exit status " + std::to_string(status) + ") on " + source);
  for (const std::string& f : files)
    if (!fs::is_regular_file(f) || fs::file_size(f) == 0) throw PlotError("gnuplot wrote no " + f);
}

// gnuplot string literal (double quotes, backslashes and quotes escaped).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

struct Series {
  std::string column;
  std::string title;
  std::string style;  // gnuplot line style words
};

// The log's columns, from its header: the plots find their signals by name (io/signal_schema.hpp).
// The run's log: log.csv, else log.h5.
fs::path findLog(const fs::path& dir) {
  std::error_code ec;  // a name the file system refuses (too long, ...) is no file either
  for (const char* name : {"log.csv", "log.h5"})
    if (fs::is_regular_file(dir / name, ec)) return dir / name;
  throw PlotError((dir / "log.csv").string() + ": no such file, nor log.h5 (a run folder written by coopmanip run)");
}

// gnuplot reads CSV: an HDF5 log is written out as one in the temporary folder for the plots' while.
class PlottableLog {
 public:
  explicit PlottableLog(const fs::path& log) {
    try {
      table_ = readLog(log.string());
    } catch (const InputError& e) {
      throw PlotError(e.what());
    }
    if (log.extension() == ".csv") {
      csv_ = log;
      return;
    }
    std::error_code ec;
    csv_ = fs::temp_directory_path(ec) / ("coopmanip-plot-" + std::to_string(::getpid()) + "-" +
                                          std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".csv");
    temporary_ = true;
    std::ofstream out(csv_);
    out << csvText(table_);
    if (!out.flush()) throw PlotError("cannot write " + csv_.string() + " to plot " + log.string());
  }
  ~PlottableLog() {
    std::error_code ec;
    if (temporary_) fs::remove(csv_, ec);
  }
  PlottableLog(const PlottableLog&) = delete;
  PlottableLog& operator=(const PlottableLog&) = delete;
  const fs::path& csv() const { return csv_; }
  const std::vector<std::string>& columns() const { return table_.columns; }
  const LogTable& table() const { return table_; }

 private:
  LogTable table_;
  fs::path csv_;
  bool temporary_ = false;
};

// The log's schema, read back from its header with the arms' names and the members summary.json lists (a
// log without its summary: arm 1, arm 2, ...).
SignalSchema logSchema(const fs::path& dir, const fs::path& log, const std::vector<std::string>& columns) {
  std::vector<std::string> names;
  std::vector<SignalSchema::Member> members;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_object() && j.contains("arms") && j["arms"].is_array())
    for (const auto& n : j["arms"]) names.push_back(n.is_string() ? n.get<std::string>() : "");
  if (j.is_object() && j.contains("members") && j["members"].is_array())
    for (const auto& m : j["members"])
      if (m.is_array() && m.size() == 2 && m[0].is_number_integer() && m[1].is_number_integer())
        members.push_back({m[0].get<int>() - 1, m[1].get<int>() - 1});
  try {
    return SignalSchema::fromHeader(columns, names, members);
  } catch (const std::invalid_argument& e) {
    throw PlotError(log.string() + ": " + e.what());
  }
}

// Every column of the signals of that name (each index), with the signals' labels.
std::vector<Series> seriesOf(const SignalSchema& schema, const std::string& name, const std::string& style,
                             const std::string& label_suffix = "") {
  std::vector<Series> out;
  for (const Signal& s : schema.signals())
    if (s.name == name)
      for (std::size_t c = 0; c < s.columns.size(); ++c) out.push_back({s.columns[c], s.labels[c] + label_suffix, style});
  return out;
}

void plot(std::ostringstream& g, const std::string& log, const std::vector<Series>& series) {
  g << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i)
    g << (i ? ", " : "") << (i ? "\"\"" : quoted(log)) << " using \"t\":\"" << series[i].column
      << "\" with lines " << series[i].style << " title " << quoted(series[i].title);
  g << "\n";
}

void begin(std::ostringstream& g, const fs::path& file, const std::string& title, const char* ylabel) {
  g << "set output " << quoted(file.string()) << "\n"
    << "set title " << quoted(title) << "\nset ylabel " << quoted(ylabel) << "\nset xlabel \"t (s)\"\n";
}

}  // namespace

// Vertical lines on every plot where the controller's mode changes and, for a pick and place, its phase (grey
// and blue, named), and at each safety event of summary.json (red, its kind; a switch to the safe controller
// without one is marked "safe").
std::string eventMarks(const LogTable& table, const nlohmann::json& summary) {
  std::ostringstream g;
  const int t = table.column("t"), mode = table.column("mode"), phase = table.column("phase");
  if (t < 0) return "";
  int tag = 1;
  const auto mark = [&](double at, const std::string& text, const char* colour) {
    g << "set arrow " << tag << " from " << at << ", graph 0 to " << at << ", graph 1 nohead dt 3 lw 1.5 lc rgb \""
      << colour << "\"\n"
      << "set label " << tag << " " << quoted(text) << " at " << at << ", graph 0.98 rotate by 90 right offset -0.6,0 "
      << "font \",9\" tc rgb \"" << colour << "\"\n";
    ++tag;
  };
  bool events = false;
  if (summary.is_object() && summary.contains("safety_events") && summary["safety_events"].is_array())
    for (const auto& e : summary["safety_events"])
      if (e.is_object() && e.contains("t") && e["t"].is_number() && e.contains("kind") && e["kind"].is_string()) {
        mark(e["t"].get<double>(), e["kind"].get<std::string>(), "#c53030");
        events = true;
      }
  for (std::size_t r = 1; r < table.rows(); ++r) {
    const double at = table.at(r, t);
    if (mode >= 0 && table.at(r, mode) != table.at(r - 1, mode)) {
      const auto m = static_cast<control::Mode>(static_cast<int>(table.at(r, mode)));
      if (m != control::Mode::kSafe)
        mark(at, std::string(control::modeName(m)), "#555555");
      else if (!events)
        mark(at, "safe", "#c53030");
    }
    if (phase >= 0 && table.at(r, phase) != table.at(r - 1, phase))
      mark(at, std::string(control::taskPhaseName(static_cast<control::TaskPhase>(static_cast<int>(table.at(r, phase))))),
           "#2b6cb0");
  }
  return g.str();
}

std::vector<std::string> writePlots(const std::string& run_dir, const std::string& scenario, int width,
                                    int height) {
  const fs::path dir(run_dir);
  const fs::path log = findLog(dir);
  checkPlotting(width, height);
  const PlottableLog data(log);
  const SignalSchema schema = logSchema(dir, log, data.columns());

  std::vector<std::string> files;
  std::ostringstream g;
  g << "set datafile separator \",\"\nset terminal pngcairo size " << width << "," << height
    << " noenhanced font \"sans,11\"\nset grid\nset key outside right top\n";
  const std::string L = data.csv().string();
  {
    std::ifstream in(dir / "summary.json");
    g << eventMarks(data.table(), nlohmann::json::parse(in, nullptr, false));
  }

  // Object position against desired: three panels (the axes the log has).
  const char* axes[] = {"x", "y", "z"};
  std::vector<int> present;
  for (int a = 0; a < 3; ++a)
    if (schema.column(std::string("obj_") + axes[a]) >= 0) present.push_back(a);
  if (!present.empty()) {
    const fs::path position = dir / "object_position.png";
    g << "set output " << quoted(position.string()) << "\nset multiplot layout " << present.size() << ",1 title "
      << quoted(scenario + ": object position (world)") << "\n"
      << "set xlabel \"\"\n";
    for (int a : present) {
      if (a == present.back()) g << "set xlabel \"t (s)\"\n";
      g << "set ylabel " << quoted(std::string(axes[a]) + " (m)") << "\n";
      const std::string obj = std::string("obj_") + axes[a], des = std::string("des_") + axes[a];
      std::vector<Series> series = {{obj, axes[a], "lw 2"}};
      if (schema.column(des) >= 0) series.push_back({des, std::string(axes[a]) + " desired", "dt 2 lw 2"});
      plot(g, L, series);
    }
    g << "unset multiplot\n";
    files.push_back(position.string());
  }

  // One plot of these series, when the log has any.
  const auto draw = [&](const char* file, const std::string& title, const char* ylabel, const std::vector<Series>& series) {
    if (series.empty()) return;
    begin(g, dir / file, scenario + ": " + title, ylabel);
    plot(g, L, series);
    files.push_back((dir / file).string());
  };
  std::vector<Series> tensions = seriesOf(schema, "member.tension_measured", "lw 2", " measured");
  for (const Series& c : seriesOf(schema, "member.tension_commanded", "dt 2 lw 1", " commanded")) tensions.push_back(c);
  draw("internal_tension.png", "internal tension", "tension (N, negative: compression)", tensions);
  draw("internal_moments.png", "internal moments, measured", "moment (N m)",
       seriesOf(schema, "internal_moments.measured", "lw 2"));

  const std::vector<std::string>& names = schema.armNames();
  for (std::size_t arm = 0; arm < names.size(); ++arm) {
    const Signal* torque = schema.find("arm.torque", static_cast<int>(arm));
    if (!torque) continue;
    std::vector<Series> series;
    for (std::size_t c = 0; c < torque->columns.size(); ++c) series.push_back({torque->columns[c], torque->labels[c], "lw 1.5"});
    draw(("arm_torques_" + names[arm] + ".png").c_str(), "joint torques, " + names[arm], "torque (N m; slides: N)", series);
  }
  draw("grasp_friction_use.png", "friction use of each grasp", "|tangential| / (mu normal)",
       seriesOf(schema, "grasp.friction_use", "lw 2"));
  draw("grasp_grip_force.png", "grip force of each gripper", "grip (N)", seriesOf(schema, "grasp.grip_force", "lw 2"));

  if (files.empty()) throw PlotError(log.string() + ": none of the signals the plots draw is in this log");
  runGnuplot(g.str(), files, log.string());
  return files;
}

namespace {

bool numberOf(const std::string& text, double& v) {
  if (text.empty()) return false;
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return end && *end == '\0' && std::isfinite(v);
}

// The numbers gnuplot reads: a plain table of the cases that ran, "?" where a case has none.
void writeDataTable(const fs::path& data, const std::vector<std::vector<std::string>>& rows, std::size_t columns,
                    std::size_t status) {
  std::ofstream d(data);
  double v = 0.0;
  for (const auto& r : rows) {
    if (r[status] == "error") continue;
    for (std::size_t c = 0; c < columns; ++c)
      d << (numberOf(r[c], v) ? r[c] : std::string("?")) << (c + 1 < columns ? " " : "\n");
  }
}

}  // namespace

std::vector<std::string> writeStudyPlots(const std::string& study_dir, int width, int height) {
  const fs::path dir(study_dir), results = dir / "results.csv";
  checkPlotting(width, height);
  std::ifstream in(results);
  if (!in) throw PlotError("no " + results.string() + " to plot");
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> columns, fields;
  for (std::string line; std::getline(in, line);) {
    std::string whole = line;
    while (!parseCsvLine(whole, fields) && std::getline(in, line)) whole.append("\n").append(line);
    if (columns.empty())
      columns = fields;
    else if (fields.size() == columns.size())
      rows.push_back(fields);
  }
  const auto at = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) - columns.begin());
  };
  const std::size_t status = at("status");
  if (status >= columns.size() || at("repeat") >= status)
    throw PlotError(results.string() + ": not a coopmanip study's results (no case, repeat, status columns)");
  // Parameters sit between repeat and the first figure; the figures come from the base summary, whose first
  // is duration_s.
  const std::size_t first_param = at("repeat") + 1, first_figure = at("duration_s");
  if (first_figure >= status) throw PlotError(results.string() + ": no figures (no duration_s column)");
  const auto numeric = [&](std::size_t c, bool must_vary) {
    double first = 0.0, v = 0.0;
    bool any = false, varies = false;
    for (const auto& r : rows) {
      if (r[status] == "error") continue;
      if (!numberOf(r[c], v)) {
        if (!r[c].empty()) return false;
        continue;
      }
      if (!any) first = v;
      varies = varies || v != first;
      any = true;
    }
    return any && (varies || !must_vary);
  };
  std::vector<std::size_t> params, figures;
  for (std::size_t c = first_param; c < first_figure; ++c)
    if (numeric(c, false)) params.push_back(c);
  for (std::size_t c = first_figure; c < status; ++c)
    if (numeric(c, true)) figures.push_back(c);
  figures.push_back(at("wall_s"));
  if (params.empty())
    throw PlotError(results.string() + ": no parameter with numeric values to plot against");

  const fs::path out = dir / "plots";
  std::error_code ec;
  fs::create_directories(out, ec);
  const fs::path data = out / "data.txt";
  writeDataTable(data, rows, columns.size(), status);
  std::ostringstream g;
  g << "set terminal pngcairo size " << width << "," << height << " noenhanced font \"sans,11\"\n"
    << "set datafile missing \"?\"\nset grid\nunset key\n";
  std::vector<std::string> files;
  for (const std::size_t f : figures) {
    std::string name = columns[f];
    std::replace(name.begin(), name.end(), '.', '_');
    const fs::path png = out / (name + ".png");
    g << "set output " << quoted(png.string()) << "\nset multiplot layout 1," << params.size() << " title "
      << quoted(dir.filename().string() + ": " + columns[f]) << "\n";
    for (const std::size_t p : params)
      g << "set xlabel " << quoted(columns[p]) << "\nset ylabel " << quoted(columns[f]) << "\nplot "
        << quoted(data.string()) << " using " << p + 1 << ":" << f + 1 << " with points pt 7 ps 1\n";
    g << "unset multiplot\n";
    files.push_back(png.string());
  }
  runGnuplot(g.str(), files, results.string());
  return files;
}

}  // namespace coopmanip::io
