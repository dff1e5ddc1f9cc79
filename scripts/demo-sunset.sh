#!/usr/bin/env bash
# One method on the simulated camera: the built-in room at dusk (daylight
# falls 8 stops over 10 s, the lamp is switched on half way) through
# autoexposure. Writes out/demo/sunset/: demo.avi, demo.csv, plot.png,
# summary.txt.
#   scripts/demo.sh --sunset [EXTRA autoexposure PROPERTIES...]   e.g. target=0.3
#   scripts/demo-sunset.sh [EXTRA autoexposure PROPERTIES...]     the same
set -euo pipefail
top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$top"

"$top/scripts/setup.sh" gst/libgstautoexposure.so tools/ae-record >/dev/null

out="$top/out/demo/sunset"
mkdir -p "$out"
# This build's plugin first; the system's for videoconvert, jpegenc, avimux.
export GST_PLUGIN_PATH_1_0="$top/build/gst${GST_PLUGIN_PATH_1_0:+:$GST_PLUGIN_PATH_1_0}"
export GST_REGISTRY_1_0="$top/build/demo-registry.bin"

frames=300
# The element's settings, for the plot's title (default: algorithm=mean).
props="${*:-algorithm=mean}"
illumination="sunset,frames=$frames,stops=8;step,layer=lamp,frame=150,before=0,factor=1"

echo "demo: $frames frames of the simulated camera (10 s at 30 fps) ..."
"$top/build/tools/ae-record" --csv "$out/demo.csv" --timeout 120 \
  hdrsimsrc num-buffers=$frames seed=1 exposure=10000 illumination="$illumination" \
  ! video/x-raw,format=GRAY8,width=640,height=480,framerate=30/1 \
  ! autoexposure name=ae "$@" \
  ! videoconvert ! jpegenc quality=85 ! avimux ! filesink location="$out/demo.avi"

gnuplot <<GNUPLOT
set terminal pngcairo size 1200,800 font ",11"
set output "$out/plot.png"
set datafile separator ","
set key autotitle columnhead outside top center horizontal
set multiplot layout 2,1 title "autoexposure ${props} on hdrsimsrc: sunset of 8 stops, lamp on at frame 150"
set grid
set xlabel "frame"
set ylabel "exposure (ms)"
set y2label "gain (dB)"
set ytics nomirror
set y2tics
plot "$out/demo.csv" using 1:(\$3/1000) with lines lw 2 title "exposure (ms)", \
     "" using 1:4 axes x1y2 with lines lw 2 title "gain (dB)"
set ylabel "mean brightness (0..1)"
unset y2label
unset y2tics
set yrange [0:1]
plot "$out/demo.csv" using 1:6 with lines lw 2 title "mean", \
     "" using 1:7 with lines lw 1 title "saturated share", \
     0.4 with lines dt 2 lc rgb "black" title "target"
unset multiplot
GNUPLOT

awk -F, -v target=0.4 -v props="$props" '
  NR == 1 { next }
  {
    n++; mean[n] = $6; exp_us[n] = $3; gain[n] = $4; pt += $12
    if ($12 > ptmax) ptmax = $12
    dev = $6 / target - 1; if (dev < 0) dev = -dev
    if (dev <= 0.05) { inband++; if (!first) first = $1 }
  }
  END {
    printf "autoexposure demo (%s; hdrsimsrc builtin:default, 640x480 GRAY8, 30 fps)\n", props
    printf "  illumination: sunset over %d frames (8 stops), lamp on at frame 150\n", n
    printf "  frames: %d; first within 5%% of target %.2f at frame %d\n", n, target, first
    printf "  frames within 5%% of target: %d of %d (%.0f%%)\n", inband, n, 100 * inband / n
    printf "  exposure: %.0f us at start, %.0f us at frame 149, %.0f us at the end\n", exp_us[1], exp_us[150], exp_us[n]
    printf "  gain: %.1f dB at start, %.1f dB at frame 149, %.1f dB at the end\n", gain[1], gain[150], gain[n]
    printf "  mean: %.3f at start, %.3f at frame 149, %.3f at frame 151, %.3f at the end\n", mean[1], mean[150], mean[152], mean[n]
    printf "  processing time per frame: %.1f us mean, %.1f us max\n", pt / n, ptmax
  }' "$out/demo.csv" | tee "$out/summary.txt"

echo
echo "demo: wrote"
echo "  $out/demo.avi      the video (MJPEG in AVI)"
echo "  $out/demo.csv      every autoexposure message"
echo "  $out/plot.png      exposure, gain and mean against frame number"
echo "  $out/summary.txt   this summary"
