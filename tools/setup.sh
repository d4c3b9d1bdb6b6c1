#!/usr/bin/env bash
# AWC set-up: installs every Debian package the project needs (build, tests,
# benchmarks), then configures and builds into ./build.  Idempotent: packages
# already present are skipped by apt, and the build is incremental.
#
#   tools/setup.sh            install packages (when root) + configure + build
#   tools/setup.sh --no-build install packages only
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${AWC_BUILD_DIR:-$here/build}"

# The list checked on a bare Debian 12 for a ParaView plugin to configure,
# build and load in pvbatch, plus what AWC itself adds (OpenMP runtime,
# clang + libFuzzer for the decoder fuzz target, numpy/matplotlib for plots,
# Bullet for the simulated data, Xvfb for pvbatch rendering and the GUI test
# (xwd and ImageMagick for its screenshots), the peers of the benchmark:
# Draco, ZFP, fpzip, zstd, scipy, and Open MPI's mpiexec for the tests of
# ParaView under MPI).
packages=(
  build-essential cmake paraview-dev python3-paraview libeigen3-dev
  libgtest-dev libzstd-dev qtbase5-dev qttools5-dev libqt5svg5-dev
  libqt5opengl5-dev qtxmlpatterns5-dev-tools libutfcpp-dev libxml2-dev
  libhdf5-openmpi-dev libogg-dev libtheora-dev libavformat-dev libavcodec-dev
  libavutil-dev libswscale-dev libgl2ps-dev libpng-dev libnetcdf-dev
  libgdal-dev libglew-dev libdouble-conversion-dev libjsoncpp-dev
  libpugixml-dev libproj-dev libsqlite3-dev libxt-dev tao-pegtl-dev
  libfmt-dev libcli11-dev nlohmann-json3-dev libhpdf-dev libprotobuf-dev
  protobuf-compiler libcgns-dev libtbb-dev libexpat1-dev libfreetype-dev
  libjpeg-dev libtiff-dev liblz4-dev liblzma-dev libx11-dev python3-dev
  python3-mpi4py
  # AWC additions
  libomp-dev zstd python3-numpy python3-matplotlib
  clang-14 libclang-rt-14-dev libbullet-dev xvfb xauth x11-apps imagemagick
  draco zfp fpzip-utils python3-zfpy python3-zstandard python3-scipy
  # mpiexec for the writer and reader tests under MPI (python3-mpi4py pulls
  # it in too; named here because the tests use it)
  openmpi-bin
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing Debian packages (run as root to install): ${missing[*]}" >&2
    exit 1
  fi
  echo "setup: installing ${#missing[@]} Debian packages"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ "${1:-}" = "--no-build" ] && exit 0

cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j "$(nproc)"
