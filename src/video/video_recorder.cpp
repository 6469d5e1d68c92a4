#include "video/video_recorder.hpp"

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>

namespace coopmanip::video {

namespace {

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

constexpr std::size_t kSlots = 8;

}  // namespace

VideoRecorder::VideoRecorder(const mjModel* model, const VideoOptions& options)
    : options_(options), period_(1.0 / options.fps), nq_(model->nq) {
  if (!(options.fps >= 1.0 && options.fps <= 240.0))
    throw RenderError("--fps " + std::to_string(options.fps) + ": expected 1 to 240 frames per second");
  if (options.width % 2 || options.height % 2)
    throw RenderError("--video-size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                      ": H.264 needs an even width and height");
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0)
    throw RenderError("--record needs the ffmpeg program: install the Debian package ffmpeg");
  std::signal(SIGPIPE, SIG_IGN);  // a dying ffmpeg must show up as a write error, not kill the run
  slots_.resize(kSlots);
  for (Slot& s : slots_) s.qpos.resize(static_cast<std::size_t>(nq_));
  thread_ = std::thread([this, model] { renderLoop(model); });
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return started_; });
  if (!error_.empty()) {
    lock.unlock();
    thread_.join();
    throw RenderError(error_);
  }
}

VideoRecorder::~VideoRecorder() { finish(); }

void VideoRecorder::offer(const mjData* data, std::string_view overlay) {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return count_ < slots_.size() || done_; });
  ++next_frame_;
  if (done_) return;  // the renderer stopped (an error): the run goes on without video
  Slot& slot = slots_[(head_ + count_) % slots_.size()];
  std::copy(data->qpos, data->qpos + nq_, slot.qpos.begin());
  slot.overlay.assign(overlay);  // reuses the slot's buffer
  ++count_;
  lock.unlock();
  cv_.notify_all();
}

std::string VideoRecorder::finish() {
  {
    std::lock_guard lock(mutex_);
    if (finished_) return error_;
    finished_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  return error_;
}

void VideoRecorder::renderLoop(const mjModel* model) {
  std::unique_ptr<OffscreenRenderer> renderer;
  std::FILE* ffmpeg = nullptr;
  try {
    renderer = std::make_unique<OffscreenRenderer>(model, options_.width, options_.height, options_.camera);
    // ffmpeg in its own session (setsid), so a Ctrl-C at the terminal stops coopmanip, which then closes the
    // video properly, instead of killing the encoder mid-file.
    const std::string encoder = "ffmpeg -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " +
                                std::to_string(options_.width) + "x" + std::to_string(options_.height) +
                                " -r " + std::to_string(options_.fps) +
                                " -i - -an -c:v libx264 -preset veryfast " + "-pix_fmt yuv420p " +
                                shellQuote(options_.path);
    const std::string command = "if command -v setsid >/dev/null 2>&1; then exec setsid " + encoder +
                                "; else exec " + encoder + "; fi";
    ffmpeg = popen(command.c_str(), "w");
    if (!ffmpeg) throw RenderError("cannot start ffmpeg");
  } catch (const RenderError& e) {
    std::lock_guard lock(mutex_);
    error_ = e.what();
    started_ = done_ = true;
    cv_.notify_all();
    return;
  }
  {
    std::lock_guard lock(mutex_);
    started_ = true;
  }
  cv_.notify_all();

  mjData* data = mj_makeData(renderer->model());
  std::vector<std::uint8_t> rgb;
  Slot slot;  // swapped with ring slots: every slot always holds nq positions
  slot.qpos.resize(static_cast<std::size_t>(nq_));
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return count_ > 0 || finished_; });
      if (count_ == 0) break;  // finished and drained
      std::swap(slot, slots_[head_]);
      head_ = (head_ + 1) % slots_.size();
      --count_;
    }
    cv_.notify_all();
    std::copy(slot.qpos.begin(), slot.qpos.end(), data->qpos);
    const mjModel* m = renderer->model();
    mj_kinematics(m, data);
    mj_comPos(m, data);
    mj_camlight(m, data);
    renderer->render(data, slot.overlay, rgb);
    if (std::fwrite(rgb.data(), 1, rgb.size(), ffmpeg) != rgb.size()) {
      std::lock_guard lock(mutex_);
      error_ = "ffmpeg stopped taking frames (see its message above); the video is incomplete";
      done_ = true;
      count_ = 0;
      cv_.notify_all();
      break;
    }
  }
  mj_deleteData(data);
  const int status = pclose(ffmpeg);
  std::lock_guard lock(mutex_);
  if (error_.empty() && status != 0)
    error_ = "ffmpeg failed writing " + options_.path + " (exit status " + std::to_string(status) + ")";
  done_ = true;
  cv_.notify_all();
}

void SessionVideo::restarted(run::Session&) { safety_.clear(); }  // a reset starts over

void SessionVideo::stepped(run::Session& session, const control::SafetyEvent* event) {
  const sim::Sample& s = session.sample();
  if (event) safety_.assign(control::safetyKindName(event->kind));  // kept on every later frame
  if (!recorder_.due(session.earlier() + s.t)) return;
  // The worst member's tension error and the worst grasp's friction use, as the page's header has them.
  if (member_names_.empty()) member_names_ = sim::memberNames(session.current().model());  // once a run
  const int m = sim::worstMember(s);
  const int g = sim::worstGrasp(s, static_cast<int>(session.current().model().world.arms.size()));
  // A pick and place's phase beside the mode.
  const bool task = session.current().model().controller.task.type == control::TaskType::kPickAndPlace;
  const std::string_view mode = control::modeName(s.mode);
  const std::string_view phase = task ? control::taskPhaseName(s.phase) : std::string_view("");
  char overlay[240];
  std::snprintf(overlay, sizeof overlay,
                "t = %.2f s   %.*s%s%.*s   tension error %.2f N (%s)   friction use %.2f (%s)%s%s", s.t,
                static_cast<int>(mode.size()), mode.data(), task ? ", " : "", static_cast<int>(phase.size()),
                phase.data(), std::abs(s.tension_meas[m] - s.tension_cmd[m]),
                member_names_[m].c_str(), s.grasp[g].friction_use,
                session.current().model().world.arms[g].prefix.c_str(), safety_.empty() ? "" : "   SAFETY: ",
                safety_.c_str());
  recorder_.offer(session.current().data().world.mj.get(), overlay);
}

}  // namespace coopmanip::video
