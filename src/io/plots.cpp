#include "io/plots.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace coopmanip::io {

namespace fs = std::filesystem;

namespace {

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
  const char* column;
  const char* title;
  const char* style;  // gnuplot line style words
};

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

std::vector<std::string> writePlots(const std::string& run_dir, const std::string& scenario, int width,
                                    int height) {
  const fs::path dir(run_dir);
  const fs::path log = dir / "log.csv";
  if (!fs::is_regular_file(log))
    throw PlotError(log.string() + ": no such file (a run folder written by coopmanip run)");
  if (width < 100 || height < 100 || width > 10000 || height > 10000)
    throw PlotError("plot size " + std::to_string(width) + "x" + std::to_string(height) +
                    ": expected 100 to 10000 pixels each way");
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0)
    throw PlotError("plots need the gnuplot program: install the Debian package gnuplot-nox");

  std::vector<std::string> files;
  std::ostringstream g;
  g << "set datafile separator \",\"\nset terminal pngcairo size " << width << "," << height
    << " noenhanced font \"sans,11\"\nset grid\nset key outside right top\n";
  const std::string L = log.string();

  // Object position against desired: three panels.
  const fs::path position = dir / "position.png";
  g << "set output " << quoted(position.string()) << "\nset multiplot layout 3,1 title "
    << quoted(scenario + ": object position (world)") << "\n"
    << "set xlabel \"\"\n";
  const char* axes[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (a == 2) g << "set xlabel \"t (s)\"\n";
    g << "set ylabel " << quoted(std::string(axes[a]) + " (m)") << "\n";
    const std::string obj = std::string("obj_") + axes[a], des = std::string("des_") + axes[a];
    const std::string t1 = std::string(axes[a]), t2 = std::string(axes[a]) + " desired";
    plot(g, L, {{obj.c_str(), t1.c_str(), "lw 2"}, {des.c_str(), t2.c_str(), "dt 2 lw 2"}});
  }
  g << "unset multiplot\n";
  files.push_back(position.string());

  const fs::path tension = dir / "tension.png";
  begin(g, tension, scenario + ": internal tension", "tension (N, negative: compression)");
  plot(g, L, {{"tension_meas", "measured", "lw 2"}, {"tension_cmd", "commanded", "dt 2 lw 2"}});
  files.push_back(tension.string());

  const fs::path moments = dir / "internal_moments.png";
  begin(g, moments, scenario + ": internal moments, measured", "moment (N m)");
  plot(g, L,
       {{"moment_meas_1", "twist", "lw 2"},
        {"moment_meas_2", "bending y1", "lw 2"},
        {"moment_meas_3", "bending z1", "lw 2"},
        {"moment_meas_4", "bending y2", "lw 2"},
        {"moment_meas_5", "bending z2", "lw 2"}});
  files.push_back(moments.string());

  for (int arm = 1; arm <= 2; ++arm) {
    const fs::path torques = dir / ("torques_robot" + std::to_string(arm) + ".png");
    begin(g, torques, scenario + ": joint torques, robot " + std::to_string(arm), "torque (N m; gripper: N)");
    std::vector<std::string> columns, titles;
    for (int j = 1; j <= 7; ++j) {
      columns.push_back("tau" + std::to_string(arm) + "_" + std::to_string(j));
      titles.push_back(j == 7 ? "gripper" : "joint " + std::to_string(j));
    }
    std::vector<Series> series;
    for (int j = 0; j < 7; ++j) series.push_back({columns[j].c_str(), titles[j].c_str(), "lw 1.5"});
    plot(g, L, series);
    files.push_back(torques.string());
  }

  const fs::path friction = dir / "friction_use.png";
  begin(g, friction, scenario + ": friction use of each grasp", "|tangential| / (mu normal)");
  plot(g, L, {{"friction_use_1", "grasp 1", "lw 2"}, {"friction_use_2", "grasp 2", "lw 2"}});
  files.push_back(friction.string());

  std::FILE* gnuplot = popen("gnuplot 2>&1", "w");
  if (!gnuplot) throw PlotError("cannot start gnuplot");
  const std::string script = g.str();
  std::fwrite(script.data(), 1, script.size(), gnuplot);
  const int status = pclose(gnuplot);
  if (status != 0) throw PlotError("gnuplot failed (exit status " + std::to_string(status) + ") on " + L);
  for (const std::string& f : files)
    if (!fs::is_regular_file(f) || fs::file_size(f) == 0) throw PlotError("gnuplot wrote no " + f);
  return files;
}

}  // namespace coopmanip::io
