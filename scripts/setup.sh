#!/usr/bin/env bash
# Install every system dependency of timelight from Debian 12's packages. Idempotent: when all
# packages are present it only checks and returns (about a second). Run as root (or with sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  qt6-base-dev libqt6opengl6-dev qt6-svg-dev                      # the studio
  libopencv-dev libopencv-contrib-dev                             # vision, threads (parallel_for_)
  libopenimageio-dev openimageio-tools libimath-dev libopenexr-dev libpng-dev  # stills and sequences
  libavformat-dev libavcodec-dev libswscale-dev libavutil-dev ffmpeg  # movies
  libosmesa6-dev libglfw3-dev python3-glad                        # GPU: headless, desktop, loader
  libglm-dev libeigen3-dev nlohmann-json3-dev
  librsvg2-dev                                                    # SVG drawings as light-painting input
  libcgal-dev libgmp-dev libmpfr-dev                              # 3D Delaunay (light sculpting)
  libzstd-dev                                                     # light painting: the lighting images, compressed
  gegl                                                            # a peer the motion-blur benchmark times
  libgtest-dev libgmock-dev libbenchmark-dev
  clang                                                           # the fuzz build (scripts/fuzz.sh): libFuzzer, sanitizers
  xvfb xauth                                                      # the studio's tests (a virtual display)
  libgl1-mesa-dri qt6-qpa-plugins                                 # Qt's X11 platform, Mesa's GLX under Xvfb
  desktop-file-utils                                              # the package test validates the desktop entry
  slurm-wlm munge parallel                                        # the farm test: a one-node Slurm cluster; GNU parallel
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed."
  exit 0
fi

echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done."
