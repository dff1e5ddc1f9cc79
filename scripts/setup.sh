#!/usr/bin/env bash
# Installs the Debian packages the build and tests need (only those missing),
# then configures build/ and builds. Idempotent: a second run does nothing but
# an incremental build.
#   scripts/setup.sh [NINJA TARGETS...]   only these targets (scripts/demo.sh
#                                         builds the plugin and ae-record alone)
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"

packages=(
  build-essential pkg-config meson ninja-build
  libglib2.0-dev libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev
  gstreamer1.0-tools gstreamer1.0-plugins-base gstreamer1.0-plugins-good
  libaravis-dev libusb-1.0-0-dev aravis-tools
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libopencv-features2d-dev libopencv-video-dev libopencv-calib3d-dev
  libapriltag-dev
  libgtest-dev libbenchmark-dev
  gnuplot-nox
  # scripts/demo.sh: textoverlay (GStreamer's pango plugin) and a font for it.
  gstreamer1.0-x fonts-dejavu-core
  python3-gi gir1.2-gstreamer-1.0 gir1.2-gst-plugins-base-1.0
  # GStreamer's Python overrides: GstValueList fields (apriltag's detections).
  python3-gst-1.0
  iproute2 util-linux
  # The locale tests compile de_DE.UTF-8 with localedef from its sources.
  locales
  # The sanitizer runs of scripts/test.sh: GCC 12's ASan, UBSan and TSan.
  libgcc-12-dev libasan8 libubsan1 libtsan2
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing missing packages: ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if [ ! -f build/build.ninja ]; then
  meson setup build --buildtype=release
fi
ninja -C build "$@"
