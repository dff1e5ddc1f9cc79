#!/usr/bin/env bash
# The full benchmark report of docs/benchmarks.md ("ae-bench: the full
# report"): renders two exposure stacks from the shared Desk scene with
# ae-make-stack (a 37-image bracket; a 60-instant panned sequence of
# 19-image brackets), then runs ae-bench ONCE over every scenario with
# --report. Everything in docs/images/ae-bench comes from that one run:
# with --docs the report's PNGs, CSV, scripts and report.md are copied
# there unchanged (old files removed first).
#   scripts/bench-report.sh [--docs]      (OUT=out/bench-report,
#                                          AE_SHARED_DATA=../shared/data)
# Without BUILD, scripts/setup.sh first installs what is missing and builds
# build/ (as scripts/demo.sh does); BUILD=DIR uses that build as it is.
# Needs ae-bench (OpenCV, AprilTag) and gnuplot for the plots.
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"
if [ -z "${BUILD:-}" ]; then
  "$top/scripts/setup.sh" >/dev/null
fi
build=${BUILD:-build}
out=${OUT:-out/bench-report}
data=${AE_SHARED_DATA:-../shared/data}
docs=no
[ "${1:-}" = "--docs" ] && docs=yes
for tool in ae-bench ae-make-stack; do
  if [ ! -x "$build/tools/$tool" ]; then
    echo "bench-report: $build/tools/$tool not built (meson setup $build && ninja -C $build)" >&2
    exit 1
  fi
done
desk=$data/hdr/openexr/ScanLines/Desk.exr
if [ ! -f "$desk" ]; then
  echo "bench-report: $desk missing: the shared data is expected at $data (AE_SHARED_DATA)" >&2
  exit 1
fi
export OPENCV_IO_ENABLE_OPENEXR=1
rm -rf "$out"
mkdir -p "$out"

# Exposure stacks rendered from Desk (default sensor, noise seed 1 + k of
# image k): 100 µs..409.6 ms a third of a stop apart; and a pan of 3 px a
# frame over 60 instants, each bracketed 200 µs..102.4 ms half a stop apart.
stack=$(python3 -c "print(','.join('%.6g' % (100e-6 * 2 ** (k / 3)) for k in range(37)))")
seq=$(python3 -c "print(','.join('%.6g' % (200e-6 * 2 ** (k / 2)) for k in range(19)))")
start=$(date +%s)
"$build/tools/ae-make-stack" --scene "$desk" --out "$out/desk-stack" --exposures "$stack"
"$build/tools/ae-make-stack" --scene "$desk" --out "$out/desk-seq" --exposures "$seq" \
  --sequence 60 --motion pan,speed=3
stacks=$(date +%s)

# The thesis' drone experiment (issue 4) squeezed into the 60 frames of a
# run: the backlit tag approaching through the frames, the sun rising
# behind the window by 8 stops from frame 6 to 36.
tag=tag,id=0,x=0.24,y=0.62,from=0.04,size=0.2,frames=60,irradiance=0.05
sunrise=sunrise,layer=daylight,frames=30,stops=8,start=6

"$build/tools/ae-bench" \
  --scene builtin:default \
  --scene "$desk" \
  --scene "$data/hdr/openexr/ScanLines/StillLife.exr" \
  --scene "$data/hdr/openexr/ScanLines/MtTamWest.exr" \
  --scene "$data/hdr/openexr/MultiResolution/StageEnvLatLong.exr" \
  --scene "$data/hdr/polyhaven/bridge.exr" \
  --scene "$data/hdr/polyhaven/studio.exr" \
  --stack-mode nearest --scene "stack:$out/desk-stack" \
  --stack-mode merge --scene "stack:$out/desk-stack" \
  --stack-mode nearest --scene "stack-seq:$out/desk-seq" \
  --target "$tag" --illumination "$sunrise" --scene builtin:default \
  --algorithms mean,detection-focus,gamma-linear,gamma-nonlinear,gradient-ascent,noise-aware \
  --motion none --motion pan,speed=3 \
  --start-exposure-ratio 0.01,100 --frames 60 --control-delay 3 --seed 11 \
  --csv "$out/ae-bench.csv" --md "$out/ae-bench.md" --report "$out/report"
end=$(date +%s)
echo "bench-report: stacks $((stacks - start)) s, ae-bench $((end - stacks)) s," \
  "in all $((end - start)) s; load average $(cut -d' ' -f1-3 /proc/loadavg)" \
  | tee "$out/time.txt"

if [ "$docs" = yes ]; then
  dest=docs/images/ae-bench
  rm -rf "$dest"
  mkdir -p "$dest"
  cp "$out"/report/*.png "$out"/report/*.csv "$out"/report/*.gp "$out"/report/report.md "$dest"/
  cp "$out/time.txt" "$dest/"
  echo "bench-report: copied to $dest"
fi
