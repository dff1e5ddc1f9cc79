#!/usr/bin/env bash
# The main job, on the simulated camera: one scene through four exposure
# methods side by side (scripts/demo-compare.sh): a shaded AprilTag below a
# window while the sun rises behind it, as in docs/benchmarks.md's detection
# experiment. Writes out/demo/: compare.avi (the four outputs tiled, tags
# drawn), compare.png (exposure, gain and detections per method),
# summary.txt (detection ratio and convergence per method, the winner), the
# CSVs they come from; and the still of the README, docs/images/demo-compare.png,
# with the summary beside it (demo-summary.txt).
#   scripts/demo.sh
#   scripts/demo.sh --sunset [EXTRA autoexposure PROPERTIES...]   one method at dusk
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"

if [ "${1:-}" = --sunset ]; then
  shift
  exec "$top/scripts/demo-sunset.sh" "$@"
fi
if [ $# -gt 0 ]; then
  echo "usage: scripts/demo.sh [--sunset [AUTOEXPOSURE PROPERTIES...]]" >&2
  exit 2
fi

# Only what the demo runs (80 of the 264 build steps), for a quick first run.
"$top/scripts/setup.sh" gst/libgstautoexposure.so tools/ae-record >/dev/null

out="$top/out/demo"
mkdir -p "$out"
# This build's plugin first; the system's for compositor, textoverlay, jpegenc, avimux.
export GST_PLUGIN_PATH_1_0="$top/build/gst${GST_PLUGIN_PATH_1_0:+:$GST_PLUGIN_PATH_1_0}"
export GST_REGISTRY_1_0="$top/build/demo-registry.bin"
. "$top/scripts/demo-compare.sh"

frames=200
echo "demo: $frames frames of the simulated camera through ${demo_methods[*]} ..."
demo_record "$top/build/tools/ae-record" "$out" 640 480 "$frames"
demo_series "$out"
demo_summary "$out" | tee "$out/summary.txt"
demo_plot "$out"
still=$(demo_still_frame "$out")
demo_still "$out" "$still" "$top/docs/images/demo-compare.png"
echo "still: frame $still" | tee -a "$out/summary.txt"
# The figures beside the still, with the command that made them.
{
  echo "# scripts/demo.sh: ${demo_methods[*]} on hdrsimsrc, $frames frames of 640x480"
  cat "$out/summary.txt"
} >"$top/docs/images/demo-summary.txt"

echo
echo "demo: wrote"
echo "  $out/compare.avi       the methods side by side (MJPEG in AVI)"
echo "  $out/compare.png       exposure, gain and tag detections against frame number"
echo "  $out/summary.txt       this summary"
echo "  $out/autoexposure.csv  every autoexposure message; apriltag.csv every apriltag message"
echo "  $top/docs/images/demo-compare.png  frame $still of compare.avi"
echo "  $top/docs/images/demo-summary.txt  the summary beside it"
