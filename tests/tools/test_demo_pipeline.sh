#!/usr/bin/env bash
# scripts/demo.sh's comparison (scripts/demo-compare.sh, the same functions)
# at 160x120 for a few frames: the pipeline parses and runs, every method's
# branch posts an autoexposure and an apriltag message per frame, the video
# holds the frames, and the summary, plot and still come out of them; and
# the summary and the still's frame on messages with the tag found. Prints
# each failure; exit 1 if any.
#
#   test_demo_pipeline.sh SOURCE_DIR AE_RECORD
set -uo pipefail
top=$1
ae_record=$2
frames=8
demo_timeout_s=60  # a pipeline that stalls fails before meson's timeout
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$top/scripts/demo-compare.sh"

failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

if ! demo_record "$ae_record" "$tmp" 160 120 "$frames" >"$tmp/record.log" 2>&1; then
  # Nothing after it can work (a video cut short can stall a reader).
  echo "FAIL: ae-record exited with an error:"
  cat "$tmp/record.log"
  exit 1
fi
for m in "${demo_methods[@]}"; do
  n=$(awk -F, -v e="ae-$m" '$13 == e' "$tmp/autoexposure.csv" 2>/dev/null | wc -l)
  [ "$n" -eq "$frames" ] || fail "$m: $n autoexposure messages, not $frames"
  n=$(awk -F, -v e="tags-$m" '$4 == e' "$tmp/apriltag.csv" 2>/dev/null | wc -l)
  [ "$n" -eq "$frames" ] || fail "$m: $n apriltag messages, not $frames"
done

# The video: every frame, the tiles two across and two down.
mkdir "$tmp/frames"
timeout 60 gst-launch-1.0 -q filesrc "location=$tmp/compare.avi" ! avidemux \
  ! multifilesink "location=$tmp/frames/%05d.jpg" >/dev/null 2>&1 || fail "compare.avi does not demux"
n=$(find "$tmp/frames" -name '*.jpg' | wc -l)
[ "$n" -eq "$frames" ] || fail "compare.avi: $n frames, not $frames"
timeout 60 gst-launch-1.0 -q filesrc "location=$tmp/compare.avi" ! avidemux ! jpegdec \
  ! video/x-raw,width=320,height=240 ! fakesink >/dev/null 2>&1 || fail "compare.avi is not 320x240"

demo_series "$tmp" || fail "demo_series exited $?"
demo_summary "$tmp" >"$tmp/summary.txt" 2>&1 || fail "demo_summary exited $?"
for m in "${demo_methods[@]}"; do
  grep -Eq "^$m +$frames +[0-9]+ +[0-9.]+ +([0-9]+|-)$" "$tmp/summary.txt" \
    || fail "summary: no row for $m over $frames frames"
done
grep -Eq "^winner: ($(IFS='|'; echo "${demo_methods[*]}")): " "$tmp/summary.txt" \
  || fail "summary: no winner line"

demo_plot "$tmp" >"$tmp/plot.log" 2>&1 || fail "demo_plot exited $?: $(cat "$tmp/plot.log")"
[ -s "$tmp/compare.png" ] || fail "compare.png not written"
still=$(demo_still_frame "$tmp")
[[ $still =~ ^[0-9]+$ ]] && [ "$still" -lt "$frames" ] || fail "still frame '$still' outside 0..$((frames - 1))"
demo_still "$tmp" "${still:-0}" "$tmp/still.png" >"$tmp/still.log" 2>&1 \
  || fail "demo_still exited $?: $(cat "$tmp/still.log")"
[ -s "$tmp/still.png" ] || fail "still.png not written"

# The summary on messages made up here, where the tag is found: tag 0
# counts, another id does not, and the winner is computed (the most frames
# with the tag, then the first to converge), whatever the order.
syn="$tmp/synthetic"
mkdir -p "$syn"
{
  echo "frame,running_time_s,detections,element,ids"
  for f in 0 1 2 3; do
    echo "$f,0,1,tags-mean,$([ "$f" -eq 0 ] && echo 0 || echo 3)"
    echo "$f,0,$((f > 0)),tags-detection-focus,$([ "$f" -gt 0 ] && echo 0)"
    echo "$f,0,0,tags-gamma-linear,"
    echo "$f,0,2,tags-gradient-ascent,$([ "$f" -gt 0 ] && echo "5 0" || echo 5)"
  done
} >"$syn/apriltag.csv"
{
  echo "frame,running_time_s,exposure_us,gain_db,focus,mean,saturated,metric,state,requested_exposure_us,requested_gain_db,process_time_us,element"
  for f in 0 1 2 3; do
    for m in "${demo_methods[@]}"; do
      state=searching
      { [ "$m" = detection-focus ] && [ "$f" -ge 2 ]; } && state=converged
      { [ "$m" = gradient-ascent ] && [ "$f" -ge 1 ]; } && state=converged
      echo "$f,0,1000,0,0.5,0.4,0,0.4,$state,1000,0,1,ae-$m"
    done
  done
} >"$syn/autoexposure.csv"
demo_series "$syn" && demo_summary "$syn" >"$syn/summary.txt" 2>&1 || fail "synthetic summary exited $?"
for row in "mean +4 +1 +0.250 +-" "detection-focus +4 +3 +0.750 +2" "gamma-linear +4 +0 +0.000 +-" \
    "gradient-ascent +4 +3 +0.750 +1"; do
  grep -Eq "^$row$" "$syn/summary.txt" || fail "synthetic summary: no row '$row'"
done
grep -q "^winner: gradient-ascent: the tag seen in 3 of 4 frames, 3.00x mean (1), as often as detection-focus (converged at frame 2), but converged first (frame 1);" \
  "$syn/summary.txt" || fail "synthetic summary: gradient-ascent not the winner"
[ "$(demo_still_frame "$syn")" = 2 ] || fail "synthetic still: frame $(demo_still_frame "$syn"), not 2"
if [ "$failures" -gt 0 ]; then
  echo "synthetic summary:"; cat "$syn/summary.txt"
  echo "summary:"; cat "$tmp/summary.txt"
  exit 1
fi
echo "the demo's pipeline: $frames frames of ${#demo_methods[@]} methods, summary, plot and still"
