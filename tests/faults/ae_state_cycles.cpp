/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * NULL ↔ PLAYING cycles of
 *   hdrsimsrc is-live=false ! GRAY8 64×48 ! autoexposure ! fakesink
 * for the leak check (test_state_cycles_valgrind.sh runs it under
 * valgrind memcheck). Each cycle waits, bounded, for a few frames to reach
 * the sink, so autoexposure has attached to the camera and started its
 * worker before it is stopped again; every 20th cycle builds the whole
 * pipeline anew, so elements are finalized too.
 *
 *   ae_state_cycles [CYCLES]   (default 200)
 *
 * Exit 0 when every cycle streamed and stopped, 1 when not.
 */
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <gst/gst.h>
#include "system_plugins.h"

namespace {

GstPadProbeReturn
count_buffer (GstPad *, GstPadProbeInfo *, gpointer data)
{
  (*static_cast<std::atomic<int> *> (data))++;
  return GST_PAD_PROBE_OK;
}

GstElement *
build (std::atomic<int> *frames)
{
  GError *err = nullptr;
  GstElement *p = gst_parse_launch ("hdrsimsrc is-live=false ! "
      "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1 ! "
      "autoexposure message-interval=0 ! fakesink name=sink sync=false", &err);
  if (p == nullptr || err != nullptr) {
    std::fprintf (stderr, "cannot build the pipeline: %s\n", err ? err->message : "?");
    g_clear_error (&err);
    if (p)
      gst_object_unref (p);
    return nullptr;
  }
  GstElement *sink = gst_bin_get_by_name (GST_BIN (p), "sink");
  GstPad *pad = gst_element_get_static_pad (sink, "sink");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, count_buffer, frames, nullptr);
  gst_object_unref (pad);
  gst_object_unref (sink);
  return p;
}


}  // namespace

int
main (int argc, char **argv)
{
  add_system_plugins ();
  gst_init (&argc, &argv);
  const int cycles = argc > 1 ? std::atoi (argv[1]) : 200;
  if (cycles <= 0) {
    std::fprintf (stderr, "usage: %s [CYCLES>0]\n", argv[0]);
    return 2;
  }
  std::atomic<int> frames {0};
  GstElement *pipeline = nullptr;
  int failed = 0;
  const gint64 t0 = g_get_monotonic_time ();
  for (int c = 0; c < cycles && !failed; c++) {
    if (c % 20 == 0) {
      if (pipeline)
        gst_object_unref (pipeline);
      pipeline = build (&frames);
      if (pipeline == nullptr)
        return 1;
    }
    frames = 0;
    if (gst_element_set_state (pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
      std::fprintf (stderr, "cycle %d: the pipeline does not start\n", c);
      failed = 1;
      break;
    }
    /* Under valgrind a frame takes milliseconds; 60 s means stuck. */
    const gint64 until = g_get_monotonic_time () + 60 * G_USEC_PER_SEC;
    while (frames < 3 && g_get_monotonic_time () < until)
      g_usleep (1000);
    if (frames < 3) {
      std::fprintf (stderr, "cycle %d: no frames within 60 s\n", c);
      failed = 1;
    }
    GstBus *bus = gst_element_get_bus (pipeline);
    while (GstMessage * m = gst_bus_pop (bus)) {
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR) {
        std::fprintf (stderr, "cycle %d: error from %s\n", c, GST_OBJECT_NAME (GST_MESSAGE_SRC (m)));
        failed = 1;
      }
      gst_message_unref (m);
    }
    gst_object_unref (bus);
    if (gst_element_set_state (pipeline, GST_STATE_NULL) != GST_STATE_CHANGE_SUCCESS) {
      std::fprintf (stderr, "cycle %d: the pipeline does not stop\n", c);
      failed = 1;
    }
  }
  std::printf ("%d NULL/PLAYING cycles in %.1f s: %s\n", cycles,
      (g_get_monotonic_time () - t0) / 1e6, failed ? "FAIL" : "ok");
  if (pipeline)
    gst_object_unref (pipeline);
  /* Frees the registry and the plugins, so valgrind sees only what the
   * cycles left behind. */
  gst_deinit ();
  return failed;
}
