#pragma once

// Records a run to MP4: the simulation loop hands over a copy of the positions at the video's frame times
// (sim time, so the video plays at real speed); a thread with its own GL context renders them and pipes the
// frames to the ffmpeg program (H.264). The loop pays for the copy, and waits only if the renderer falls 8
// frames behind.

#include <mujoco/mujoco.h>

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "coopmanip/run/session.hpp"
#include "video/offscreen_renderer.hpp"

namespace coopmanip::video {

struct VideoOptions {
  std::string path;  // the .mp4 to write
  int width = 1280, height = 720;
  double fps = 30.0;             // frames per second of sim time
  std::string camera = "three_quarter";  // a camera of the scene (sim/cameras.hpp)
};

class VideoRecorder {
 public:
  /// Starts the render thread and ffmpeg. Throws RenderError if GL or ffmpeg is missing (naming what to
  /// install) or the options are bad.
  VideoRecorder(const mjModel* model, const VideoOptions& options);
  ~VideoRecorder();  // finish()
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  /// True when sim time t has reached the next frame.
  bool due(double t) const { return t + 1e-9 >= next_frame_ * period_; }

  /// Hands over the positions of `data` (the world's) for the next frame, with an overlay line.
  void offer(const mjData* data, std::string_view overlay);

  /// Renders what is queued, closes the video and returns an error message, empty if all went well.
  std::string finish();

  long frames() const { return next_frame_; }

 private:
  struct Slot {
    std::vector<mjtNum> qpos;
    std::string overlay;
  };
  void renderLoop(const mjModel* model);

  VideoOptions options_;
  double period_;
  long next_frame_ = 0;
  int nq_;
  std::vector<Slot> slots_;  // a ring
  std::size_t head_ = 0, count_ = 0;
  bool done_ = false, finished_ = false, started_ = false;
  std::string error_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread thread_;
};

/// A recorder as a run session's observer: a frame at each frame time of the session's sim time (going on
/// over resets), its overlay the time, the mode (and a pick and place's phase), the worst member's tension
/// error, the worst grasp's friction use, and the safety event once one has latched.
class SessionVideo : public run::Observer {
 public:
  explicit SessionVideo(VideoRecorder& recorder) : recorder_(recorder) {}
  void stepped(run::Session& session, const control::SafetyEvent* event) override;
  void restarted(run::Session& session) override;

 private:
  VideoRecorder& recorder_;
  std::string safety_;  // the latched safety event's kind, empty before
  std::vector<std::string> member_names_;  // the overlay's names of the members (sim::memberNames)
};

}  // namespace coopmanip::video
