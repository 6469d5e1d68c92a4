// Video and plot images from headless runs, checked with the real ffprobe/ffmpeg: the MP4's size, rate and
// length, frames that show the scene and move, the box in the default camera; plots that decode at the asked
// size; and the clear errors (with the run's results still written) when GL, ffmpeg or gnuplot are missing.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/run_command.hpp"
#include "support/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using coopmanip::test::CommandResult;
using coopmanip::test::runCommand;

CommandResult coopmanip(const std::string& args, const std::string& env = "") {
  return runCommand(env + (env.empty() ? "" : " ") + std::string(COOPMANIP_BIN) + " " + args);
}

std::string freshDir(const std::string& name) { return coopmanip::test::freshDir("video", name, true); }

std::vector<unsigned char> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Decodes an image or video frames to raw RGB with the real ffmpeg.
std::vector<unsigned char> decodeRgb(const std::string& input, const std::string& filter,
                                     const std::string& out_dir) {
  const std::string raw = out_dir + "/decoded.rgb";
  const CommandResult r = runCommand("ffmpeg -v error -y -i '" + input + "' " + filter +
                                     " -f rawvideo -pix_fmt rgb24 '" + raw + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return readBytes(raw);
}

double stddev(const unsigned char* p, std::size_t n) {
  double sum = 0, sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += p[i];
    sq += double(p[i]) * p[i];
  }
  const double mean = sum / n;
  return std::sqrt(std::max(sq / n - mean * mean, 0.0));
}

nlohmann::json probe(const std::string& file) {
  const CommandResult r = runCommand(
      "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
      "stream=width,height,r_frame_rate,nb_read_frames,duration,codec_name -of json '" +
      file + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out)["streams"][0];
}

TEST(Video, AHeadlessRunRecordsTheSceneAtRealSpeed) {
  const std::string dir = freshDir("record");
  const std::string mp4 = dir + "/run.mp4";
  const CommandResult r = coopmanip("run --headless --duration 3 --record " + mp4 +
                                    " --video-size 640x360 --fps 30 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("video: " + mp4 + " (90 frames, 30 fps)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_regular_file(dir + "/log.csv"));

  const auto s = probe(mp4);
  EXPECT_EQ(s["codec_name"], "h264");
  EXPECT_EQ(s["width"], 640);
  EXPECT_EQ(s["height"], 360);
  EXPECT_EQ(s["r_frame_rate"], "30/1");
  EXPECT_NEAR(std::stod(s["nb_read_frames"].get<std::string>()), 90.0, 1.0);
  EXPECT_NEAR(std::stod(s["duration"].get<std::string>()), 3.0, 1.0 / 30.0);

  // Frames 15 (0.5 s) and 75 (2.5 s): not blank, different (the box moved from y = +0.1 to -0.12).
  const auto rgb = decodeRgb(mp4, "-vf \"select='eq(n\\,15)+eq(n\\,75)'\" -vsync 0", dir);
  const std::size_t frame = 640 * 360 * 3;
  ASSERT_EQ(rgb.size(), 2 * frame);
  EXPECT_GT(stddev(rgb.data(), frame), 20.0) << "frame 15 is blank";
  EXPECT_GT(stddev(rgb.data() + frame, frame), 20.0) << "frame 75 is blank";
  double diff = 0;
  for (std::size_t i = 0; i < frame; ++i) diff += std::abs(int(rgb[i]) - int(rgb[frame + i]));
  EXPECT_GT(diff / frame, 0.5) << "the frames do not change";
  // The box (orange: 0.85 0.55 0.2) is in view of the default camera, the cell's three-quarter view.
  for (int f = 0; f < 2; ++f) {
    std::size_t orange = 0;
    for (std::size_t p = 0; p < frame; p += 3) {
      const int R = rgb[f * frame + p], G = rgb[f * frame + p + 1], B = rgb[f * frame + p + 2];
      if (R > 120 && R - B > 70 && G > 0.45 * R && G < 0.85 * R) ++orange;
    }
    EXPECT_GT(orange, 640u * 360u / 200u) << "frame " << (f ? 75 : 15) << ": the box is not in view";
  }
}

TEST(Video, BadVideoOptionsAreOneLineErrors) {
  const std::string dir = freshDir("bad");
  for (const std::string& args : {std::string("--video-size 640by360"), std::string("--camera side"),
                                  std::string("--video-size 641x360")}) {
    const CommandResult r =
        coopmanip("run --headless --duration 0.1 --record " + dir + "/x.mp4 " + args + " --out " + dir);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find("coopmanip run: --"), std::string::npos) << args << ": " << r.err;
  }
}

TEST(Plots, RunPlotsAndThePlotCommandDrawEveryImageAtTheAskedSize) {
  const std::string dir = freshDir("plots");
  const CommandResult r = coopmanip("run --headless --duration 1.5 --plots --plot-size 800x600 --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::vector<std::string> names = {"object_position.png", "internal_tension.png", "internal_moments.png",
                                          "arm_torques_robot1.png", "arm_torques_robot2.png", "grasp_friction_use.png", "grasp_grip_force.png"};
  auto check = [&](int w, int h) {
    for (const std::string& name : names) {
      const std::string png = dir + "/" + name;
      ASSERT_TRUE(fs::is_regular_file(png)) << name;
      const auto s = probe(png);
      EXPECT_EQ(s["width"], w) << name;
      EXPECT_EQ(s["height"], h) << name;
      const auto rgb = decodeRgb(png, "", dir);
      ASSERT_EQ(rgb.size(), std::size_t(w) * h * 3) << name;
      EXPECT_GT(stddev(rgb.data(), rgb.size()), 5.0) << name << " is blank";
    }
  };
  check(800, 600);
  fs::remove(dir + "/internal_tension.png");
  const CommandResult p = coopmanip("plot " + dir + " --size 640x480");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_NE(p.out.find(dir + "/internal_tension.png"), std::string::npos) << p.out;
  check(640, 480);
}

TEST(Plots, ThePlotCommandNamesWhatIsWrong) {
  const CommandResult r = coopmanip("plot /nonexistent-run");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent-run/log.csv: no such file"), std::string::npos) << r.err;
  EXPECT_EQ(coopmanip("plot /tmp --size big").exit_code, 2);
}

TEST(Extras, MissingToolsAreNamedAndTheResultsAreStillWritten) {
  // No ffmpeg and no gnuplot on the PATH.
  {
    const std::string dir = freshDir("no_tools");
    const CommandResult r =
        coopmanip("run --headless --duration 0.5 --record " + dir + "/x.mp4 --plots --out " + dir,
                  "env PATH=/nonexistent");
    EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
    EXPECT_NE(r.err.find("install the Debian package ffmpeg"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("install the Debian package gnuplot-nox"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_regular_file(dir + "/log.csv"));
    EXPECT_TRUE(fs::is_regular_file(dir + "/summary.json"));
    EXPECT_FALSE(fs::exists(dir + "/x.mp4"));
  }
  // No working GL: Mesa cannot find its drivers.
  {
    const std::string dir = freshDir("no_gl");
    const CommandResult r = coopmanip("run --headless --duration 0.5 --record " + dir + "/x.mp4 --out " + dir,
                                      "env LIBGL_DRIVERS_PATH=/nonexistent");
    EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
    EXPECT_NE(r.err.find("install the Debian packages libegl1 libegl-mesa0 libgl1-mesa-dri"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(readBytes(dir + "/log.csv").empty(), false);
    EXPECT_TRUE(fs::is_regular_file(dir + "/summary.json"));
  }
}

}  // namespace
