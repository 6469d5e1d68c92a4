#!/usr/bin/env bash
# Sets coopmanip up on Debian 12: installs the Debian packages a fresh machine lacks (apt-get; nothing when all
# are there) and the live page's npm packages (npm ci, pinned by web/package-lock.json), then configures and
# builds into build/ (or $BUILD_DIR). Safe to run again. The build itself downloads nothing.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake          # compiler, CMake >= 3.25
  libeigen3-dev                  # linear algebra (the library core)
  libmujoco-dev                  # physics and the arms' rigid-body models (MuJoCo 2.2.2)
  libqhull-dev                   # named by Debian's MuJoCo CMake config (its include path), not pulled in by it
  libyaml-cpp-dev                # scenario and grasp-problem files
  libtinyxml2-dev                # composing the world's MJCF from the arms' model files
  liburdfdom-dev                 # arms from URDF files (urdfdom, the reference URDF parser)
  libmujoco-samples              # MuJoCo's own tools (mujoco-compile, -testspeed): tests open the exported cell with them
  libcli11-dev                   # the command line
  nlohmann-json3-dev             # JSON output
  libhdf5-dev                    # run.log_format: hdf5 (log.h5, one compressed table)
  libgtest-dev libgmock-dev      # tests
  libbenchmark-dev               # benchmarks
  libnlopt-dev                   # a general solver, the baseline the optimal internal forces are checked against
  libegl-dev libopengl-dev       # offscreen rendering for --record (EGL, OpenGL)
  libegl-mesa0 libgl1-mesa-dri   # Mesa's EGL and software renderer: works with no display and no GPU
  ffmpeg                         # --record encodes H.264 through the ffmpeg program; tests probe with ffprobe
  gnuplot-nox                    # --plots and coopmanip plot
  libboost1.81-dev               # Boost.Beast (HTTP, WebSocket) and lockfree queues for the live page's server
  chromium                       # the live page's browser tests (driven by playwright-core)
  libhiredis-dev                 # the Redis bridge (run --redis, sim, control)
  redis-server                   # its tests start a real server on a free port
  clang-14                       # the fuzz targets (libFuzzer, ASan, UBSan come with it)
  python3                        # scripts/robustness.py and scripts/soak.sh, and the tests that run them
  python3-dev pybind11-dev       # the Python module (python/)
  python3-numpy python3-pandas   # its arrays and the Dask path's table
  python3-distributed            # Dask: a study on a cluster (coopmanip.dask)
  python3-pytest                 # the Python module's tests
  python3-h5py                   # ...which open log.h5 as robot-learning datasets are read
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)  # the page's three.js and uPlot come from npm
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The page's JavaScript packages, exactly as web/package-lock.json pins them (again only when the lock changed).
if ! cmp -s web/package-lock.json web/node_modules/.coopmanip-lock 2>/dev/null; then
  echo "setup: npm ci in web/"
  (cd web && npm ci --no-audit --no-fund --loglevel=error >/dev/null) || {
    echo "setup: npm ci failed in web/ (it needs the npm registry once; afterwards nothing is downloaded)" >&2
    exit 1
  }
  cp web/package-lock.json web/node_modules/.coopmanip-lock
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
