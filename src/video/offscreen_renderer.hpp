#pragma once

// Offscreen rendering of a MuJoCo scene without a display: an EGL context on Mesa's surfaceless platform and
// MuJoCo's renderer into its offscreen buffer. A front end above the core (the simulation never renders).
// One renderer per thread: its GL context is current on the thread that made it.

#include <mujoco/mujoco.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace coopmanip::video {

/// Thrown when offscreen rendering cannot start; what() names what to install.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class OffscreenRenderer {
 public:
  /// Renders `model` (copied; its offscreen buffer is sized to width x height) from camera `camera`: a camera
  /// name in the model ("front", "top", ...). Throws RenderError.
  OffscreenRenderer(const mjModel* model, int width, int height, const std::string& camera);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// Renders the state in `data` (positions already computed for this renderer's model) with `overlay` text
  /// at the top left, into rgb: width * height * 3 bytes, rows top to bottom.
  void render(mjData* data, const std::string& overlay, std::vector<std::uint8_t>& rgb);

  int width() const { return width_; }
  int height() const { return height_; }
  const mjModel* model() const { return model_; }

 private:
  int width_, height_;
  mjModel* model_ = nullptr;
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption option_;
  mjrContext context_mjr_;
  std::vector<std::uint8_t> flipped_;
};

}  // namespace coopmanip::video
