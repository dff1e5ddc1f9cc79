#!/usr/bin/env bash
# SPDX-License-Identifier: LGPL-2.1-or-later
#
# gst-launch-1.0 pipelines with the autoexposure element.
#
#   examples/pipelines.sh           run the simulated camera (90 frames, ends by itself)
#   examples/pipelines.sh NAME      run another example below
#   examples/pipelines.sh --list    list them
#
# The plugin is taken from the build tree when there is one ($AE_BUILD_DIR,
# else build/, else the newest build*/gst/libgstautoexposure.so); the system
# plugins stay on the path (videoconvert, autovideosink, aravissrc, v4l2src).
# Only the elements' `autoexposure` and `apriltag` bus messages are shown,
# one line each.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${AE_BUILD_DIR:-}
if [ -z "$build" ]; then
  if [ -e "$root/build/gst/libgstautoexposure.so" ]; then
    build=$root/build
  else
    # shellcheck disable=SC2012  # build directory names are plain
    newest=$(ls -t "$root"/build*/gst/libgstautoexposure.so 2>/dev/null | head -n 1 || true)
    [ -n "$newest" ] && build=$(dirname "$(dirname "$newest")")
  fi
fi
if [ -n "$build" ]; then
  export GST_PLUGIN_PATH="$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"
fi

# Turns gst-launch-1.0 -m output into one line per autoexposure message.
show_messages() {
  awk '
    function field(name,   m) {
      if (match($0, ", " name "=\\([a-z0-9]+\\)[^,]*")) {
        m = substr($0, RSTART, RLENGTH); sub(/^[^)]*\)/, "", m); return m
      }
      return "?"
    }
    /\(element\): autoexposure, / {
      printf "frame %5s  exposure %9.1f us  gain %5.2f dB  mean %.3f  %-9s  %7.1f us\n",
        field("frame"), field("exposure"), field("gain"), field("mean"), field("state"),
        field("process-time") / 1000; fflush()
    }
    /\(element\): apriltag, / {
      line = $0; n = gsub(/\\ id\\=/, "", line)
      printf "frame %5s  %3d tag(s)  detector %7.1f us\n", field("frame"), n,
        field("process-time") / 1000; fflush()
    }
    /^Got EOS/ { print "end of stream" }'
}

run() {
  echo "gst-launch-1.0 $*" >&2
  gst-launch-1.0 -m "$@" | show_messages
}

# --- The simulated camera (hdrsimsrc) ---------------------------------------
# hdrsimsrc renders each frame from a scene with the exposure (µs) and gain
# (dB) it is given, and attaches what the frame was taken with, so
# autoexposure pairs every frame with the right settings. It is live by
# default (30 fps on the clock); is-live=false runs as fast as possible.

sim() {
  # The built-in room (window and lamp, > 14 stops), started far too dark:
  # the mean controller brings the mean to target=0.4 within a few frames.
  run hdrsimsrc num-buffers=90 scene=builtin:default exposure=500 gain=0 \
    ! video/x-raw,format=GRAY8,width=640,height=480,framerate=30/1 \
    ! autoexposure algorithm=mean target=0.4 message-interval=5 \
    ! fakesink
}

sim_sunset() {
  # Daylight falls 8 stops over 10 s and the lamp goes off half-way: exposure
  # rises to the frame period (33 ms at 30 fps), then gain takes over.
  run hdrsimsrc num-buffers=300 is-live=false \
      illumination="sunset,frames=300,stops=8;step,layer=lamp,frame=150,factor=0" \
    ! video/x-raw,format=GRAY8,width=640,height=480,framerate=30/1 \
    ! autoexposure gain-max=18 message-interval=15 \
    ! fakesink
}

sim_16bit() {
  # 12-bit samples in GRAY16_LE (values 0..4095): autoexposure must know the
  # bit depth, from its bit-depth property or from the settings meta of the
  # source. The camera pans over a wider scene, a 100 Hz mains flicker is
  # averaged over the shutter, and shutters are whole flicker periods.
  run hdrsimsrc num-buffers=150 is-live=false bit-depth=12 motion="pan,speed=4,width=2" \
      illumination="flicker,hz=100,depth=0.3" \
    ! video/x-raw,format=GRAY16_LE,width=1280,height=720,framerate=30/1 \
    ! autoexposure bit-depth=12 flicker-period=10000 roi=0.25,0.25,0.5,0.5 message-interval=10 \
    ! fakesink
}

sim_file() {
  # A real HDR photograph as the scene (hdrsimsrc enables OpenCV's OpenEXR reader).
  # HDR_FILE=/path/to/scene.exr examples/pipelines.sh sim-file
  run hdrsimsrc num-buffers=120 is-live=false scene="${HDR_FILE:?set HDR_FILE to an .exr, .hdr or .pfm file}" \
    ! video/x-raw,format=GRAY8,width=640,height=480,framerate=30/1 \
    ! autoexposure metering=centre-weighted message-interval=10 \
    ! fakesink
}

sim_view() {
  # The room on screen (needs a display), the lamp dimmed at 3 s and back on
  # at 6 s (step factors multiply); Ctrl-C to stop.
  run hdrsimsrc illumination="step,layer=lamp,frame=90,factor=0.001;step,layer=lamp,frame=180,factor=1000" \
    ! video/x-raw,format=BGR,width=640,height=480,framerate=30/1 \
    ! autoexposure message-interval=30 \
    ! videoconvert ! autovideosink
}

# --- AprilTag feedback (apriltag) --------------------------------------------
# apriltag finds tags in the luma, attaches them as region-of-interest metas,
# posts an `apriltag` message per frame and sends the boxes upstream, where
# autoexposure meters them. Built when libapriltag-dev is installed.

sim_apriltag() {
  # The loop on the simulated camera: a tag36h11 tag (id 0) in the room,
  # started far too dark; once autoexposure has brought it up, apriltag finds
  # it in every frame and autoexposure's messages count it in `targets`.
  run hdrsimsrc num-buffers=30 is-live=false exposure=500 target=tag,size=0.3 \
    ! video/x-raw,format=GRAY8,width=640,height=480,framerate=30/1 \
    ! autoexposure message-interval=15 \
    ! queue ! apriltag \
    ! fakesink
}

apriltag_photo() {
  # Tags in a photo: PHOTO=/path/to/tags.jpg examples/pipelines.sh apriltag-photo
  # (full-resolution quad search: decimate=1 also finds the small ones).
  run filesrc location="${PHOTO:?set PHOTO to a JPEG with AprilTags (tag36h11)}" \
    ! jpegdec ! videoconvert ! apriltag decimate=1 \
    ! fakesink
}

# --- GigE Vision / USB3 Vision cameras (aravissrc) --------------------------
# autoexposure turns exposure-auto and gain-auto off, reads the real bounds
# through the `camera` property and writes exposure/gain on its own thread
# (aravissrc holds its lock while it waits for a frame). aravissrc's gain is
# in camera units; set gain-min/gain-max to the camera's range.

aravis() {
  # A real camera: CAMERA="Vendor-Model-Serial" examples/pipelines.sh aravis
  # (arv-tool-0.8 lists the names).
  run aravissrc camera-name="${CAMERA:?set CAMERA to the Aravis camera name}" do-timestamp=true \
    ! video/x-raw,format=GRAY8 \
    ! autoexposure exposure-max=20000 gain-max=12 message-interval=30 \
    ! queue ! videoconvert ! autovideosink
}

aravis_fake() {
  # Aravis' GigE Vision fake camera (package aravis-tools), in a private
  # network namespace (unshare -rn: root, or unprivileged user namespaces)
  # so discovery never reaches a real network. Its image
  # brightens with log(exposure) and with GainRaw (0..10).
  # The in-process "Fake_1" camera needs arv_enable_interface("Fake") in the
  # process itself: examples/embed.py --aravis-fake does that. gst-launch-1.0
  # cannot, so never give it camera-name=Fake_1 outside a namespace: with
  # Fake off, Aravis looks the name up as a host name and then broadcasts
  # GigE Vision discovery on every interface.
  # shellcheck disable=SC2016  # expanded by the inner shell
  exec unshare -rn bash -c '
    set -euo pipefail
    ip link set lo up
    arv-fake-gv-camera-0.8 -i 127.0.0.1 & cam=$!
    trap "kill $cam" EXIT
    sleep 1
    source "$0" --functions
    run aravissrc camera-name=127.0.0.1 do-timestamp=true num-buffers=60 \
      ! video/x-raw,format=GRAY8,width=512,height=512 \
      ! autoexposure gain-max=10 message-interval=5 \
      ! fakesink' "$0"
}

# --- V4L2 cameras (v4l2src) --------------------------------------------------
# v4l2src is driven through extra-controls: exposure_time_absolute (100 µs
# units) with auto_exposure set to manual. Webcams mostly send YUY2 or MJPEG,
# which autoexposure does not meter: convert to I420 (its Y plane is metered).

v4l2() {
  # DEVICE=/dev/video0 examples/pipelines.sh v4l2
  run v4l2src device="${DEVICE:-/dev/video0}" \
    ! videoconvert ! video/x-raw,format=I420 \
    ! autoexposure message-interval=30 \
    ! videoconvert ! autovideosink
}

examples="sim sim-sunset sim-16bit sim-file sim-view sim-apriltag apriltag-photo aravis aravis-fake v4l2"

case "${1:-sim}" in
  --functions) ;;  # sourced by aravis-fake inside its namespace
  --list) echo "$examples" | tr ' ' '\n' ;;
  sim|sim-sunset|sim-16bit|sim-file|sim-view|sim-apriltag|apriltag-photo|aravis|aravis-fake|v4l2)
    if ! gst-inspect-1.0 autoexposure >/dev/null 2>&1; then
      echo "autoexposure not found: build the project (meson setup build && ninja -C build)" \
        "or set GST_PLUGIN_PATH to the directory of libgstautoexposure.so" >&2
      exit 1
    fi
    "$(echo "${1:-sim}" | tr - _)"
    ;;
  *) echo "usage: $0 [--list | $(echo "$examples" | tr ' ' '|')]" >&2; exit 2 ;;
esac
