# The comparison of scripts/demo.sh, sourced by it and by
# tests/tools/test_demo_pipeline.sh, so the test runs the pipeline the demo
# runs: the pipeline description, the summary and the plot.
#
# The scene is the first of docs/benchmarks.md's "Detection feedback"
# (tests/closedloop/test_detection_closed_loop.cpp): the builtin room, an
# AprilTag (tag36h11 id 0) in the shade below the window, approaching from
# 4 % to 20 % of the frame height over 200 frames, while the sun rises behind
# the window by 8 stops over frames 20-120; noise seed 5, control delay 3,
# start at 10 ms and 0 dB, exposure 10 us-33 ms, gain 0-24 dB, target 0.4,
# the detector at decimate 1 on every frame.

demo_methods=(mean detection-focus gamma-linear gradient-ascent)
demo_tag="tag,id=0,x=0.24,y=0.62,from=0.04,size=0.2,frames=200,irradiance=0.05"
demo_light="sunrise,layer=daylight,frames=100,stops=8,start=20"

# demo_pipeline VIDEO WIDTH HEIGHT FRAMES
# Sets the array demo_description: one gst-launch description, one branch per
# method (hdrsimsrc cam-M ! autoexposure ae-M ! apriltag tags-M ! label),
# tiled two across by compositor into an MJPEG AVI at VIDEO. Every branch
# has its own camera with the same seed. apriltag follows autoexposure with
# no queue between them, so the boxes of frame k reach the controller before
# frame k + 1, as in the closed-loop test. The sources are not live: the run
# goes as fast as the machine allows, and autoexposure waits for each write
# to the camera, so a run repeats whatever the load.
# The caps name interlace-mode, which hdrsimsrc leaves out: compositor's
# pads want it, and textoverlay refuses caps without it once compositor's
# are known.
demo_pipeline() {
  local video=$1 width=$2 height=$3 frames=$4
  local font=$((height / 16)) i=0 m
  demo_description=(compositor name=mix background=black)
  for m in "${demo_methods[@]}"; do
    demo_description+=("sink_$i::xpos=$((i % 2 * width))" "sink_$i::ypos=$((i / 2 * height))")
    i=$((i + 1))
  done
  demo_description+=(! video/x-raw,format=I420 ! jpegenc quality=85 ! avimux
    ! filesink "location=$video")
  i=0
  for m in "${demo_methods[@]}"; do
    demo_description+=(
      hdrsimsrc "name=cam-$m" is-live=false "num-buffers=$frames" seed=5 control-delay=3
        exposure=10000 gain=0 "target=$demo_tag" "illumination=$demo_light"
      ! "video/x-raw,format=GRAY8,width=$width,height=$height,framerate=30/1,interlace-mode=progressive"
      ! autoexposure "name=ae-$m" "algorithm=$m" target=0.4 exposure-min=10 exposure-max=33000
        gain-min=0 gain-max=24
      ! apriltag "name=tags-$m" decimate=1 draw=true
      ! textoverlay "text=$m" "font-desc=Sans Bold $font" halignment=left valignment=top
        shaded-background=true
      ! "mix.sink_$i")
    i=$((i + 1))
  done
}

# demo_record AE_RECORD DIR WIDTH HEIGHT FRAMES: runs the pipeline through
# the ae-record program AE_RECORD into DIR/compare.avi, DIR/autoexposure.csv
# (every autoexposure message) and DIR/apriltag.csv (every apriltag message).
# It gives up after $demo_timeout_s seconds (default 600).
demo_record() {
  local ae_record=$1 dir=$2
  demo_pipeline "$dir/compare.avi" "$3" "$4" "$5"
  "$ae_record" --csv "$dir/autoexposure.csv" --tags "$dir/apriltag.csv" \
    --timeout "${demo_timeout_s:-600}" "${demo_description[@]}"
}

# demo_series DIR: the two CSVs joined per method, DIR/series/METHOD.dat, a
# row per autoexposure message: frame, exposure_ms, gain_db, tag 0 detected
# in that frame (0/1), state.
demo_series() {
  local dir=$1
  mkdir -p "$dir/series"
  rm -f "$dir"/series/*.dat
  awk -F, -v dir="$dir/series" '
    FNR == 1 { next }
    FILENAME ~ /apriltag.csv$/ {
      k = split($5, ids, " "); seen = 0
      for (j = 1; j <= k; j++) if (ids[j] == "0") seen = 1
      found[substr($4, 6), $1] = seen   # tags-METHOD
      next
    }
    {
      m = substr($13, 4)                # ae-METHOD
      printf "%d %.4f %.3f %d %s\n", $1, $3 / 1000, $4, found[m, $1], $9 > (dir "/" m ".dat")
    }' "$dir/apriltag.csv" "$dir/autoexposure.csv"
}

# The series files of demo_methods, in their order, for awk.
demo_series_files() {
  local m
  for m in "${demo_methods[@]}"; do printf '%s\n' "$1/series/$m.dat"; done
}

# demo_summary DIR (after demo_series): per method the frames with tag 0
# detected and the first frame the controller reported `converged`, then
# which method won: the most frames with the tag, ties broken by the earlier
# convergence. "-" for a method that never converged.
demo_summary() {
  local dir=$1 files
  mapfile -t files < <(demo_series_files "$dir")
  awk -v methods="${demo_methods[*]}" '
    BEGIN {
      n = split(methods, method, " ")
      # How each method sets the exposure, for the winner line.
      how["mean"] = "it meters the whole frame"
      how["detection-focus"] = "it meters the tag the detector found, not the bright window"
      how["gamma-linear"] = "it maximises the gradient information around the tag"
      how["gamma-nonlinear"] = "it maximises the gradient information around the tag"
      how["gradient-ascent"] = "it climbs the gradient metric on the tag'"'"'s region"
      how["noise-aware"] = "it weighs gradient, entropy and noise around the tag"
    }
    FNR == 1 { m = method[++f] }
    {
      frames[m]++; found[m] += $4
      if ($5 == "converged" && !(m in converged)) converged[m] = $1
    }
    END {
      printf "%-16s %8s %8s %8s %10s\n", "method", "frames", "tag seen", "ratio", "converged"
      best = ""
      for (i = 1; i <= n; i++) {
        m = method[i]
        conv = (m in converged) ? converged[m] : "-"
        printf "%-16s %8d %8d %8.3f %10s\n", m, frames[m], found[m], frames[m] ? found[m] / frames[m] : 0, conv
        c = (m in converged) ? converged[m] : 1e9
        if (best == "" || found[m] > found[best] || (found[m] == found[best] && c < bestc)) {
          best = m; bestc = c
        }
      }
      base = method[1]
      printf "winner: %s: the tag seen in %d of %d frames", best, found[best], frames[best]
      if (best != base && found[base] > 0)
        printf ", %.2fx %s (%d)", found[best] / found[base], base, found[base]
      # Others level with it: the earlier convergence decided.
      level = ""; sooner = (best in converged)
      for (i = 1; i <= n; i++) {
        m = method[i]
        if (m == best || found[m] != found[best]) continue
        level = level (level == "" ? "" : ", ") m " (converged " \
          ((m in converged) ? "at frame " converged[m] : "never") ")"
        if ((m in converged) && converged[m] <= bestc) sooner = 0
      }
      if (level != "" && sooner)
        printf ", as often as %s, but converged first (frame %s)", level, converged[best]
      else if (level != "")
        printf ", as often as %s, and converged no sooner: first in the list", level
      printf "; %s\n", how[best]
    }' "${files[@]}"
}

# demo_plot DIR (after demo_series): DIR/compare.png, per method the
# exposure and gain over the frames and a strip marking the frames with tag 0
# detected, the detection ratio in the legend.
demo_plot() {
  local dir=$1 m i=0 titles=""
  for m in "${demo_methods[@]}"; do
    i=$((i + 1))
    titles+="T[$i] = \"$m ($(awk '{ s += $4 } END { printf "%.0f", NR ? 100 * s / NR : 0 }' \
      "$dir/series/$m.dat") % of frames)\"; M[$i] = \"$m\"; "
  done
  gnuplot <<GNUPLOT
set terminal pngcairo size 1200,900 font ",11"
set output "$dir/compare.png"
n = ${#demo_methods[@]}
array T[n]
array M[n]
$titles
set multiplot layout 3,1 title "hdrsimsrc, the backlit approach at sunrise (docs/benchmarks.md): a shaded tag, the sun rising 8 stops behind the window over frames 20-120"
set grid
set key outside right top vertical
set lmargin 10
set rmargin 42
set ylabel "exposure (ms)"
set logscale y
plot for [i=1:n] "$dir/series/".M[i].".dat" using 1:2 with lines lw 2 title M[i]
unset logscale y
set ylabel "gain (dB)"
plot for [i=1:n] "$dir/series/".M[i].".dat" using 1:3 with lines lw 2 title M[i]
set ylabel "tag detected"
set xlabel "frame"
set yrange [0.5:n + 0.5]
set ytics ("" 0)
plot for [i=1:n] "$dir/series/".M[i].".dat" using 1:(\$4 > 0 ? i : 1/0) with points pt 5 ps 0.6 title T[i]
unset multiplot
GNUPLOT
}

# demo_still DIR FRAME STILL: frame FRAME of DIR/compare.avi, scaled to
# 960x720, as a PNG at STILL.
demo_still() {
  local dir=$1 frame=$2 still=$3 tmp
  tmp=$(mktemp -d)
  gst-launch-1.0 -q filesrc "location=$dir/compare.avi" ! avidemux \
    ! multifilesink "location=$tmp/%05d.jpg" >/dev/null
  gst-launch-1.0 -q filesrc "location=$(printf "%s/%05d.jpg" "$tmp" "$frame")" ! jpegdec \
    ! videoscale ! video/x-raw,width=960,height=720 ! videoconvert ! pngenc \
    ! filesink "location=$still" >/dev/null
  rm -rf "$tmp"
}

# demo_still_frame DIR (after demo_series): the frame for the still, one
# where the methods differ most. Of the frames in which the method with the
# most detections (the first of them) sees the tag, those with the fewest
# methods seeing it; the middle of the longest run of such frames.
demo_still_frame() {
  local files
  mapfile -t files < <(demo_series_files "$1")
  awk '
    FNR == 1 { f++ }
    { seen[f, $1] = $4; count[f] += $4; seers[$1] += $4; if ($1 > last) last = $1 }
    END {
      best = 1
      for (i = 2; i <= f; i++) if (count[i] > count[best]) best = i
      fewest = f + 1
      for (k = 0; k <= last; k++) if (seen[best, k] && seers[k] < fewest) fewest = seers[k]
      run = longest = 0
      for (k = 0; k <= last; k++) {
        run = (seen[best, k] && seers[k] == fewest) ? run + 1 : 0
        if (run > longest) { longest = run; end = k }
      }
      print end - int((longest - 1) / 2)
    }' "${files[@]}"
}
