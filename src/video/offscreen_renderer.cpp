#include "video/offscreen_renderer.hpp"

#include <EGL/egl.h>

#include <cstdlib>
#include <cstring>

namespace coopmanip::video {

namespace {

constexpr const char* kInstall =
    "offscreen rendering needs EGL with Mesa's software renderer: install the Debian packages libegl1 "
    "libegl-mesa0 libgl1-mesa-dri libopengl0";

std::string eglError(const char* what) {
  char code[32];
  std::snprintf(code, sizeof code, "0x%x", eglGetError());
  return std::string(what) + " failed (EGL error " + code + "); " + kInstall;
}

}  // namespace

OffscreenRenderer::OffscreenRenderer(const mjModel* model, int width, int height, const std::string& camera)
    : width_(width), height_(height) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw RenderError("video size " + std::to_string(width) + "x" + std::to_string(height) +
                      ": expected 16 to 8192 pixels each way");
  const int cam = mj_name2id(model, mjOBJ_CAMERA, camera.c_str());
  if (cam < 0) {
    std::string names;
    for (int c = 0; c < model->ncam; ++c)
      names.append(names.empty() ? "" : ", ").append(mj_id2name(model, mjOBJ_CAMERA, c));
    throw RenderError("camera '" + camera + "': the scene has " + (names.empty() ? "no cameras" : names));
  }
  // Mesa's surfaceless platform needs no display; respect a platform the user chose.
  setenv("EGL_PLATFORM", "surfaceless", 0);
  EGLDisplay display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor))
    throw RenderError(eglError("eglInitialize"));
  display_ = display;
  const EGLint attributes[] = {EGL_RED_SIZE,
                               8,
                               EGL_GREEN_SIZE,
                               8,
                               EGL_BLUE_SIZE,
                               8,
                               EGL_ALPHA_SIZE,
                               8,
                               EGL_DEPTH_SIZE,
                               24,
                               EGL_STENCIL_SIZE,
                               8,
                               EGL_COLOR_BUFFER_TYPE,
                               EGL_RGB_BUFFER,
                               EGL_SURFACE_TYPE,
                               EGL_PBUFFER_BIT,
                               EGL_RENDERABLE_TYPE,
                               EGL_OPENGL_BIT,
                               EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!eglChooseConfig(display, attributes, &config, 1, &count) || count < 1) {
    eglTerminate(display);
    throw RenderError(eglError("eglChooseConfig"));
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    eglTerminate(display);
    throw RenderError(eglError("eglBindAPI"));
  }
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT || !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    eglTerminate(display);
    throw RenderError(eglError("creating an OpenGL context"));
  }
  context_ = context;

  model_ = mj_copyModel(nullptr, model);
  model_->vis.global.offwidth = width;
  model_->vis.global.offheight = height;
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_mjr_);
  mjv_makeScene(model_, &scene_, 2000);
  mjr_makeContext(model_, &context_mjr_, mjFONTSCALE_150);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_mjr_);
  if (context_mjr_.currentBuffer != mjFB_OFFSCREEN || context_mjr_.offWidth < width)
    throw RenderError("MuJoCo could not make a " + std::to_string(width) + "x" + std::to_string(height) +
                      " offscreen buffer; " + kInstall);
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = cam;
  flipped_.resize(static_cast<std::size_t>(width) * height * 3);
}

OffscreenRenderer::~OffscreenRenderer() {
  if (model_) {
    mjr_freeContext(&context_mjr_);
    mjv_freeScene(&scene_);
    mj_deleteModel(model_);
  }
  auto display = static_cast<EGLDisplay>(display_);
  if (context_) {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, static_cast<EGLContext>(context_));
  }
  if (display_) eglTerminate(display);
}

void OffscreenRenderer::render(mjData* data, const std::string& overlay, std::vector<std::uint8_t>& rgb) {
  const mjrRect viewport{0, 0, width_, height_};
  mjv_updateScene(model_, data, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  mjr_render(viewport, &scene_, &context_mjr_);
  if (!overlay.empty())
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, overlay.c_str(), nullptr, &context_mjr_);
  mjr_readPixels(flipped_.data(), nullptr, viewport, &context_mjr_);
  // OpenGL's rows come bottom-up; video rows go top-down.
  rgb.resize(flipped_.size());
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y)
    std::memcpy(rgb.data() + static_cast<std::size_t>(y) * row,
                flipped_.data() + static_cast<std::size_t>(height_ - 1 - y) * row, row);
}

}  // namespace coopmanip::video
