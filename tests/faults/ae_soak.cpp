/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Soak: FRAMES frames through
 *   hdrsimsrc is-live=false target=tag ! GRAY8 WxH ! autoexposure ! apriltag ! fakesink
 * on simulated time (the source makes frames as fast as they are taken, no
 * sleeping). Measures the resident set after warm-up and at the end, and the
 * per-frame time over the first and the last 10 % of the frames: the
 * streaming thread's CPU time between consecutive buffers at the sink (the
 * criterion), its wall time and autoexposure's own process-time (shown; on a
 * shared machine they follow its load).
 *
 *   ae_soak [--frames N] [--width W] [--height H] [--max-rss-growth-kib K]
 *           [--max-drift R] [--algorithm NAME]
 *
 * Exit 0 when the resident set after warm-up grew by less than K KiB
 * (default 1024) and the median per-frame CPU time of the last 10 % is at
 * most R times (default 1.25) the first 10 %'s; 1 when not, 2 on bad use.
 */
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <gst/gst.h>
#include <time.h>
#include <unistd.h>
#include "system_plugins.h"

namespace {

struct Options {
  long frames = 100000;
  int width = 640;
  int height = 480;
  long max_rss_growth_kib = 1024;
  double max_drift = 1.25;
  std::string algorithm = "mean";
};

/* Resident set of this process, KiB. */
long
rss_kib ()
{
  FILE *f = std::fopen ("/proc/self/statm", "r");
  if (f == nullptr)
    return -1;
  long size = 0, resident = 0;
  const int n = std::fscanf (f, "%ld %ld", &size, &resident);
  std::fclose (f);
  return n == 2 ? resident * (sysconf (_SC_PAGESIZE) / 1024) : -1;
}

struct Probe {
  long frames = 0;
  long warmup = 0;
  std::vector<float> interval_us;   /* sink: time since the previous buffer */
  std::vector<float> cpu_us;        /* the same in CPU time of the streaming thread */
  gint64 last_us = 0;
  double last_cpu_us = 0;
  long rss_at_warmup = -1;
  long rss_max_after_warmup = -1;
  std::vector<std::pair<long, long>> rss_samples;  /* frame, KiB */
};

GstPadProbeReturn
on_buffer (GstPad *, GstPadProbeInfo *, gpointer data)
{
  auto *p = static_cast<Probe *> (data);
  const gint64 now = g_get_monotonic_time ();
  /* One streaming thread makes, meters and searches each frame (no queue):
   * its CPU time per frame does not depend on what else the machine runs. */
  struct timespec ts;
  clock_gettime (CLOCK_THREAD_CPUTIME_ID, &ts);
  const double cpu = ts.tv_sec * 1e6 + ts.tv_nsec / 1e3;
  if (p->frames > 0 && (size_t) p->frames <= p->interval_us.size ()) {
    p->interval_us[p->frames - 1] = (float) (now - p->last_us);
    p->cpu_us[p->frames - 1] = (float) (cpu - p->last_cpu_us);
  }
  p->last_us = now;
  p->last_cpu_us = cpu;
  p->frames++;
  /* Every 1000 frames: cheap enough not to show in the per-frame times. */
  if (p->frames % 1000 == 0 || p->frames == p->warmup) {
    const long kib = rss_kib ();
    p->rss_samples.emplace_back (p->frames, kib);
    if (p->frames == p->warmup)
      p->rss_at_warmup = kib;
    if (p->frames >= p->warmup)
      p->rss_max_after_warmup = std::max (p->rss_max_after_warmup, kib);
  }
  return GST_PAD_PROBE_OK;
}

double
median (std::vector<float> v)
{
  if (v.empty ())
    return NAN;
  std::nth_element (v.begin (), v.begin () + v.size () / 2, v.end ());
  return v[v.size () / 2];
}

gboolean
parse_args (int argc, char **argv, Options * o)
{
  for (int i = 1; i < argc; i++) {
    const std::string a = argv[i];
    if (i + 1 >= argc)
      return FALSE;
    const char *v = argv[++i];
    char *end = nullptr;
    if (a == "--frames")
      o->frames = std::strtol (v, &end, 10);
    else if (a == "--width")
      o->width = (int) std::strtol (v, &end, 10);
    else if (a == "--height")
      o->height = (int) std::strtol (v, &end, 10);
    else if (a == "--max-rss-growth-kib")
      o->max_rss_growth_kib = std::strtol (v, &end, 10);
    else if (a == "--max-drift")
      o->max_drift = std::strtod (v, &end);
    else if (a == "--algorithm") {
      o->algorithm = v;
      continue;
    } else
      return FALSE;
    if (end == v || *end != '\0')
      return FALSE;
  }
  return o->frames >= 100 && o->width >= 16 && o->height >= 16 && o->max_drift > 0;
}


}  // namespace

int
main (int argc, char **argv)
{
  add_system_plugins ();
  gst_init (&argc, &argv);
  Options o;
  if (!parse_args (argc, argv, &o)) {
    std::fprintf (stderr, "usage: %s [--frames N>=100] [--width W] [--height H] "
        "[--max-rss-growth-kib K] [--max-drift R] [--algorithm NAME]\n", argv[0]);
    return 2;
  }

  /* The tag is lit like the room: once autoexposure has brought the frame
   * up, apriltag finds it and sends it back upstream, so the whole loop runs. */
  gchar *desc = g_strdup_printf ("hdrsimsrc is-live=false num-buffers=%ld exposure=500 "
      "target=tag,size=0.3 ! video/x-raw,format=GRAY8,width=%d,height=%d,framerate=30/1 "
      "! autoexposure name=ae algorithm=%s ! apriltag name=tags ! fakesink name=sink sync=false",
      o.frames, o.width, o.height, o.algorithm.c_str ());
  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launch (desc, &err);
  if (pipeline == nullptr || err != nullptr) {
    std::fprintf (stderr, "cannot build '%s': %s\n", desc, err ? err->message : "?");
    return 1;
  }
  std::printf ("pipeline: %s\n", desc);
  g_free (desc);

  Probe probe;
  probe.warmup = std::max (1L, o.frames / 10);
  /* Touched now, not during the run (see ae_time_us). */
  probe.interval_us.assign (o.frames, 0.0f);
  probe.cpu_us.assign (o.frames, 0.0f);
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstElement *ae = gst_bin_get_by_name (GST_BIN (pipeline), "ae");
  GstElement *tags = gst_bin_get_by_name (GST_BIN (pipeline), "tags");
  GstPad *pad = gst_element_get_static_pad (sink, "sink");
  gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER, on_buffer, &probe, nullptr);
  gst_object_unref (pad);

  /* autoexposure's process-time per frame, from its messages. */
  /* Filled in (every page touched) before the run: a vector growing as the
   * frames come would show as a slow growth of the resident set. */
  std::vector<float> ae_time_us (o.frames, 0.0f);
  size_t ae_times = 0;
  long frames_with_tag = 0, ae_messages = 0;
  std::string error;

  const gint64 t0 = g_get_monotonic_time ();
  GstBus *bus = gst_element_get_bus (pipeline);
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE)
    error = "the pipeline does not start";
  bool eos = false;
  /* Every message is taken off the bus as it comes: three per frame would
   * otherwise pile up and be counted as a leak. */
  while (error.empty () && !eos) {
    GstMessage *m = gst_bus_timed_pop (bus, 60 * GST_SECOND);
    if (m == nullptr) {
      error = "no message for 60 s: stalled";
      break;
    }
    switch (GST_MESSAGE_TYPE (m)) {
      case GST_MESSAGE_ERROR:{
        GError *e = nullptr;
        gchar *dbg = nullptr;
        gst_message_parse_error (m, &e, &dbg);
        error = std::string (GST_OBJECT_NAME (GST_MESSAGE_SRC (m))) + ": " + e->message;
        g_error_free (e);
        g_free (dbg);
        break;
      }
      case GST_MESSAGE_EOS:
        eos = true;
        break;
      case GST_MESSAGE_ELEMENT:{
        const GstStructure *s = gst_message_get_structure (m);
        if (GST_MESSAGE_SRC (m) == GST_OBJECT (ae)) {
          guint64 ns = 0;
          if (gst_structure_get_uint64 (s, "process-time", &ns) && ae_times < ae_time_us.size ())
            ae_time_us[ae_times++] = (float) (ns / 1000.0);
          ae_messages++;
        } else if (GST_MESSAGE_SRC (m) == GST_OBJECT (tags)) {
          const GValue *d = gst_structure_get_value (s, "detections");
          if (d && GST_VALUE_HOLDS_LIST (d) && gst_value_list_get_size (d) > 0)
            frames_with_tag++;
        }
        break;
      }
      default:
        break;
    }
    gst_message_unref (m);
  }
  const double wall_s = (g_get_monotonic_time () - t0) / 1e6;
  const long rss_end = rss_kib ();
  ae_time_us.resize (ae_times);
  gst_element_set_state (pipeline, GST_STATE_NULL);

  const long n = probe.frames;
  const long tenth = std::max (1L, n / 10);
  const long measured = std::max (0L, std::min (n - 1, o.frames));
  std::vector<float> intervals (probe.interval_us.begin (), probe.interval_us.begin () + measured);
  std::vector<float> cpu (probe.cpu_us.begin (), probe.cpu_us.begin () + measured);
  auto slice = [] (const std::vector<float> &v, size_t from, size_t count) {
    from = std::min (from, v.size ());
    count = std::min (count, v.size () - from);
    return std::vector<float> (v.begin () + from, v.begin () + from + count);
  };
  const double first_frame_us = median (slice (intervals, 0, tenth));
  const double last_frame_us = median (slice (intervals, intervals.size () > (size_t) tenth ?
          intervals.size () - tenth : 0, tenth));
  const double first_cpu_us = median (slice (cpu, 0, tenth));
  const double last_cpu_us = median (slice (cpu, cpu.size () > (size_t) tenth ?
          cpu.size () - tenth : 0, tenth));
  const double first_ae_us = median (slice (ae_time_us, 0, tenth));
  const double last_ae_us = median (slice (ae_time_us, ae_time_us.size () > (size_t) tenth ?
          ae_time_us.size () - tenth : 0, tenth));
  const long growth = (probe.rss_at_warmup >= 0 && rss_end >= 0) ?
      rss_end - probe.rss_at_warmup : -1;

  std::printf ("frames %ld of %ld in %.1f s (%.1f frames/s); %ld autoexposure messages; "
      "tag found in %ld frames (%.1f %%)\n", n, o.frames, wall_s, n / wall_s, ae_messages,
      frames_with_tag, n ? 100.0 * frames_with_tag / n : 0.0);
  std::printf ("resident set: %ld KiB after warm-up (frame %ld), %ld KiB at the end, max %ld KiB "
      "after warm-up; growth %+ld KiB (limit %ld)\n", probe.rss_at_warmup, probe.warmup,
      rss_end, probe.rss_max_after_warmup, growth, o.max_rss_growth_kib);
  std::printf ("per-frame CPU time of the streaming thread (median): first 10 %% %.1f us, "
      "last 10 %% %.1f us, ratio %.3f\n", first_cpu_us, last_cpu_us, last_cpu_us / first_cpu_us);
  std::printf ("per-frame wall time at the sink (median): first 10 %% %.1f us, last 10 %% %.1f us, "
      "ratio %.3f (depends on the machine's load)\n", first_frame_us, last_frame_us,
      last_frame_us / first_frame_us);
  std::printf ("autoexposure process-time (median, wall): first 10 %% %.1f us, last 10 %% %.1f us, "
      "ratio %.3f (depends on the machine's load)\n", first_ae_us, last_ae_us,
      last_ae_us / first_ae_us);
  std::printf ("resident set samples (frame: KiB):");
  for (size_t i = 0; i < probe.rss_samples.size (); i++) {
    /* About 20 of them. */
    const size_t step = std::max<size_t> (1, probe.rss_samples.size () / 20);
    if (i % step == 0 || i + 1 == probe.rss_samples.size ())
      std::printf (" %ld:%ld", probe.rss_samples[i].first, probe.rss_samples[i].second);
  }
  std::printf ("\n");

  bool pass = true;
  auto check = [&] (bool ok, const std::string &what) {
    if (!ok) {
      std::printf ("FAIL: %s\n", what.c_str ());
      pass = false;
    }
  };
  check (error.empty (), "pipeline error: " + error);
  check (eos && n == o.frames, "not all frames reached the sink");
  check (growth >= 0 && growth < o.max_rss_growth_kib, "resident set grew too much after warm-up");
  check (last_cpu_us <= o.max_drift * first_cpu_us, "per-frame CPU time drifts");
  check (frames_with_tag > 0, "the tag was never found: the loop did not run");
  std::printf ("%s\n", pass ? "PASS" : "FAIL");

  gst_object_unref (bus);
  gst_object_unref (sink);
  gst_object_unref (ae);
  gst_object_unref (tags);
  gst_object_unref (pipeline);
  return pass ? 0 : 1;
}
