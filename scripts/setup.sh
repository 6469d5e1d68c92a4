#!/usr/bin/env bash
# Sets coopmanip up on Debian 12: installs the Debian packages a fresh machine lacks (apt-get; nothing when all
# are there), then configures and builds into build/ (or $BUILD_DIR). Safe to run again. Nothing else is
# downloaded: the build uses only what these packages provide.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake          # compiler, CMake >= 3.25
  libeigen3-dev                  # linear algebra (the library core)
  libmujoco-dev                  # physics and the arms' rigid-body models (MuJoCo 2.2.2)
  libqhull-dev                   # named by Debian's MuJoCo CMake config (its include path), not pulled in by it
  libyaml-cpp-dev                # scenario and grasp-problem files
  libcli11-dev                   # the command line
  nlohmann-json3-dev             # JSON output
  libgtest-dev libgmock-dev      # tests
  libbenchmark-dev               # benchmarks
  libegl-dev libopengl-dev       # offscreen rendering for --record (EGL, OpenGL)
  libegl-mesa0 libgl1-mesa-dri   # Mesa's EGL and software renderer: works with no display and no GPU
  ffmpeg                         # --record encodes H.264 through the ffmpeg program; tests probe with ffprobe
  gnuplot-nox                    # --plots and coopmanip plot
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_dir=${BUILD_DIR:-build}
log="$build_dir/setup.log"
mkdir -p "$build_dir"
if ! { cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release && cmake --build "$build_dir" -j "$(nproc)"; } >"$log" 2>&1; then
  tail -n 40 "$log" >&2
  echo "setup: the build failed; the whole log is $log" >&2
  exit 1
fi
echo "setup: built into $build_dir/ (log: $log)"
