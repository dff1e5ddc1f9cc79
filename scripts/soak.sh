#!/usr/bin/env bash
# Soak (issue 6, item 4): 100 000 frames at 640×480 through
#   hdrsimsrc is-live=false ! autoexposure ! apriltag ! fakesink
# on simulated time (no sleeping). Passes when the resident set after
# warm-up (the first 10 % of the frames) grows by less than 1 MiB and the
# median per-frame time of the last 10 % is within 1.25× of the first 10 %'s.
# Takes about an hour on one busy core (figures in docs/reliability.md).
#   scripts/soak.sh [BUILD_DIR] [ae_soak OPTIONS...]   e.g. build --frames 20000
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$top/build}
[ $# -gt 0 ] && shift
soak="$build/tests/faults/ae_soak"
if [ ! -x "$soak" ]; then
  echo "soak: $soak not built (meson setup $build && ninja -C $build; needs AprilTag)" >&2
  exit 1
fi
# This build's plugin first, the system's for fakesink; a registry of its own.
export GST_PLUGIN_PATH_1_0="$build/gst"
export GST_REGISTRY_1_0="$build/soak-registry.bin"
export GST_DEBUG="${GST_DEBUG:-*:1}"
exec "$soak" --frames 100000 --width 640 --height 480 "$@"
