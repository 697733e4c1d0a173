#!/usr/bin/env bash
# Installs every Debian package refshape needs to build, test, run, plot and render.
# Idempotent; works as root or through sudo. Nothing is fetched outside Debian's archive.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev                 # linear algebra (shaper, sim)
  libbullet-dev libbullet-extras-dev  # Bullet 3.24 incl. the double-precision (float64) build
  liburdfdom-dev                # URDF parser
  libtinyxml-dev                # TinyXML 1 (urdfdom's XML layer): the URDF loader's pre-pass (file order, line numbers)
  liborocos-kdl-dev             # the embedded controller's own kinematics/dynamics model
  libassimp-dev                 # mesh loading (sim collision meshes, render visuals)
  libosmesa6-dev libgl-dev      # offscreen OpenGL
  libegl-dev libopengl-dev      # render/'s EGL surfaceless context (REFSHAPE_GL_BACKEND=egl; Mesa >= 25.1 has no OSMesa)
  libyaml-cpp-dev               # scenario / params files
  libcli11-dev                  # command line
  libpng-dev                    # PNG frames
  zlib1g-dev                    # crc32() for the run folder's manifest (libpng-dev pulls it in too; named since sim links it)
  ffmpeg                        # MP4 encoding (program, over a pipe)
  libgtest-dev libgmock-dev     # tests
  libbenchmark-dev              # benchmarks
  clang-14 libclang-rt-14-dev llvm-14  # the asan preset (ASan + UBSan) and libFuzzer (tests/fuzz/); llvm-symbolizer for reports
  python3 python3-matplotlib python3-numpy   # figures (Debian's /usr/bin/python3)
  libjs-three                   # three.js (r111), embedded in the pages of `refshape view`
  chromium python3-pil          # the viewer's browser tests (headless chromium; screenshots read with PIL)
  libmujoco-dev                 # the MuJoCo engine (physics.engine: mujoco) and the peer benchmarks bench_peer_mujoco and bench_render_peer (bench/README.md); the build works without it (REFSHAPE_WITH_MUJOCO=AUTO)
  python3-yaml                  # scripts/calibrate_forearm.py reads the protocol's calibration rules
  pybind11-dev python3-pybind11 python3-dev python3-pandas python3-pytest  # the Python module (python/) and its tests
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup.sh: not root and no sudo: cannot install packages" >&2; exit 2; }
  SUDO="sudo"
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup.sh: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "setup.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
