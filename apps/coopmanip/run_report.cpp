#include "run_report.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace coopmanip::app {

// " of member 1-3" when there is more than one member (the one furthest from its command), else "".
std::string headlineMember(const io::RunSummary& summary, const io::RunSummary::Figures& f) {
  const auto& pairs = summary.memberPairs();
  if (pairs.size() < 2) return "";
  const auto& p = pairs[f.tension_member];
  return " of member " + std::to_string(p[0]) + "-" + std::to_string(p[1]);
}

// A pick and place: one line per phase it entered, then the verdict.
void printTask(const io::TaskSummary& task, const std::vector<control::SafetyEvent>& events) {
  const io::TaskSummary::Figures f = task.figures(events);
  for (control::TaskPhase p : control::kTaskPhases) {
    const int k = static_cast<int>(p);
    if (std::isnan(f.start_s[k])) continue;
    std::printf("  %-8s from t = %6.3f s for %6.3f s", std::string(control::taskPhaseName(p)).c_str(), f.start_s[k],
                f.duration_s[k]);
    if (!std::isnan(f.tension_error_rms_N[k]))
      std::printf("; tension error %.2f N RMS, %.2f N max", f.tension_error_rms_N[k], f.tension_error_max_N[k]);
    std::printf("\n");
  }
  std::printf("task: %s (last phase %s): placement error %.2f mm, %.2f deg; touch-down %.1f N (%.1fx the weight); "
              "load slip %.2f mm\n",
              f.success ? "success" : "failed", f.last_phase.c_str(), 1e3 * f.placement_error_m, f.placement_error_deg,
              f.touchdown_force_N, f.object_weight_N > 0 ? f.touchdown_force_N / f.object_weight_N : 0.0,
              1e3 * f.load_slip_m);
}

void printFigures(const io::RunRecord& record, const std::filesystem::path& out) {
  const io::RunSummary::Figures f = record.summary().figures();
  const double wall = record.wallSeconds();
  const io::RunSummary::PhaseFigures& w = f.whole;
  if (w.steps == 0)
    std::printf("the run ended before the cooperative phase: no tracking or force figures\n");
  else
    std::printf(
        "whole cooperative phase (from t = %.3f s): tracking %.2f mm max; tension error %.2f N RMS; "
        "friction use %.2f max, over %.2f in %ld cycles; slip %.2f mm\n",
        w.start_s, 1e3 * w.tracking_max_m, w.tension_error_rms_N, w.friction_use_max, f.friction_margin,
        w.friction_over_margin_steps, 1e3 * w.grasp_slip_max_m);
  if (f.window_steps == 0 && w.steps > 0)
    std::printf("the run ended before the window after the cooperative phase's first second: no window figures\n");
  else if (f.window_steps > 0)
    std::printf(
        "after its first second: tracking %.2f mm RMS, %.2f mm max; orientation %.3f deg max; tension%s %.2f +- "
        "%.2f N (asked %.1f); friction use %.2f max\n",
        1e3 * f.tracking_rms_m, 1e3 * f.tracking_max_m, f.orientation_max_deg,
        headlineMember(record.summary(), f).c_str(), f.tension_meas_mean_N, f.tension_meas_std_N, f.tension_cmd_N,
        f.friction_use_max);
  if (const io::TaskSummary* task = record.summary().task()) printTask(*task, record.summary().events());
  std::printf("%.1f s of sim time in %.2f s (%.1fx real time)\n", f.duration_s, wall,
              wall > 0 ? f.duration_s / wall : 0.0);
  std::printf("results: %s (%s, summary.json)\n", out.string().c_str(),
              out.empty() ? "log.csv" : std::filesystem::path(record.logPath()).filename().string().c_str());
  std::fflush(stdout);
}

RunReport::RunReport(const io::RunRecord& record, std::filesystem::path out, bool headless, bool staying)
    : record_(record), out_(std::move(out)), headless_(headless), staying_(staying), tty_(isatty(STDERR_FILENO)) {}

void RunReport::line(const char* format, ...) const {
  if (tty_ && headless_) std::fputc('\n', stderr);
  std::va_list args;
  va_start(args, format);
  std::vprintf(format, args);
  va_end(args);
  std::fflush(stdout);
}

void RunReport::stepped(run::Session& session, const control::SafetyEvent* event) {
  const sim::Sample& s = session.sample();
  if (event) {
    latched_ = true;
    line("t = %.3f s: safety: %s: %s; latched the safe controller\n", event->t,
         std::string(control::safetyKindName(event->kind)).c_str(), event->message.c_str());
  }
  if (!s.internal_feasible && !told_infeasible_) {
    told_infeasible_ = true;
    line("t = %.3f s: internal forces: a grasp needs more grip than its gripper has; it gets all it has\n", s.t);
  }
  if (s.mode != mode_) {
    mode_ = s.mode;
    line("t = %.3f s: mode %s\n", s.t, std::string(control::modeName(mode_)).c_str());
  }
  if (record_.summary().task() && s.phase != phase_) {
    phase_ = s.phase;
    line("t = %.3f s: phase %s\n", s.t, std::string(control::taskPhaseName(phase_)).c_str());
  }
  if (!headless_ || !tty_) return;
  const run::Run& run = session.current();
  const int percent = static_cast<int>(100 * run.cycles() / run.totalCycles());
  if (percent == last_percent_) return;
  last_percent_ = percent;
  const int width = 30, filled = static_cast<int>(static_cast<double>(run.cycles()) / run.totalCycles() * width);
  std::fprintf(stderr, "\r[%.*s%*s] %3d%%  t = %.1f s", filled, "##############################",
               width - filled, "", percent, s.t);
  std::fflush(stderr);
}

void RunReport::second(run::Session& session) {
  if (headless_) return;
  const sim::Sample& s = session.sample();
  const int m = sim::worstMember(s);  // the headline member: the one furthest from its command
  if (member_names_.empty()) member_names_ = sim::memberNames(session.current().model());  // once a run
  const std::string member = s.tension_meas.size() > 1 ? " (" + member_names_[m] + ")" : std::string();
  // The worst grasp's friction use, as the page's header and the video's overlay have it.
  const auto& arms = session.current().model().world.arms;
  const int g = sim::worstGrasp(s, static_cast<int>(arms.size()));
  std::printf(
      "t = %6.2f s  %-11s  object (%.3f, %.3f, %.3f) m  error %.1f mm  tension %.2f N%s, %.2f N off  friction use "
      "%.2f (%s)  %.2fx real time\n",
      s.t, std::string(control::modeName(s.mode)).c_str(), s.object.p_WC.x(), s.object.p_WC.y(),
      s.object.p_WC.z(), 1e3 * (s.desired.p - s.object.p_WC).norm(), s.tension_meas[m], member.c_str(),
      std::abs(s.tension_meas[m] - s.tension_cmd[m]), s.grasp[g].friction_use, arms[g].prefix.c_str(),
      session.realtimeFactor());
  std::fflush(stdout);
}

void RunReport::ended(run::Session& session) {
  ended_at_ = session.current().time();
  if (tty_ && headless_) std::fputc('\n', stderr);
  last_percent_ = -1;
  if (session.done() && staying_) {
    printFigures(record_, out_);
    std::printf("finished; the page stays up (Reset runs again), Ctrl-C quits\n");
    std::fflush(stdout);
  }
}

void RunReport::restarted(run::Session& session) {
  mode_ = control::Mode::kStabilising;
  phase_ = control::TaskPhase::kApproach;
  if (session.stopped()) return;  // the record could not start over: said already
  const std::string n = std::to_string(session.segment());
  std::printf("reset at t = %.3f s; the run so far is in log.%s.csv, summary.%s.json\n", ended_at_, n.c_str(),
              n.c_str());
  std::fflush(stdout);
}

}  // namespace coopmanip::app
