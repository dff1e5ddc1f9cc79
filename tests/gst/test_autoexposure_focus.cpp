/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * hdrsimsrc ! autoexposure with the methods that drive focus (issue 5):
 * particle-filter and sweep end near the simulator's sharp focus (0.5) at a
 * usable exposure; probe frames are flagged in the frame-settings meta
 * (probe-frames=mark), dropped (drop) or left alone (pass), always named in
 * the message; mean + autofocus=contrast focuses too; autofocus=contrast
 * with a method that searches focus itself is ignored with a warning.
 */
#include <cmath>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "gst/autoexposure/frame-settings-meta.h"

namespace {

struct Frame {
  double exposure_us = 0.0;
  double gain_db = 0.0;
  double focus = 0.0;
  double mean = 0.0;
  double metric = 0.0;
  gboolean probe = FALSE;
  double probe_share = -1.0;
  std::string state;
};

struct PipelineRun {
  std::vector<Frame> messages;
  int buffers = 0;          /* reaching the sink */
  int flagged = 0;          /* of those, with the PROBE flag */
  std::string warnings;
  std::string errors;
};

PipelineRun
run_pipeline (const std::string & ae_props, int frames)
{
  const std::string desc = "hdrsimsrc is-live=false seed=3 focus=0.1 exposure=500 "
      "num-buffers=" + std::to_string (frames) + " ! autoexposure name=ae exposure-max=33000 "
      "focus-property=focus " + ae_props;
  GstHarness *h = gst_harness_new_parse (desc.c_str ());
  gst_harness_set_sink_caps_str (h,
      "video/x-raw,format=GRAY8,width=320,height=240,framerate=30/1");
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  gst_harness_play (h);

  PipelineRun r;
  /* Until EOS: with probe-frames=drop fewer buffers than frames arrive. */
  gint64 deadline = g_get_monotonic_time () + 120 * G_TIME_SPAN_SECOND;
  bool eos = false;
  while (!eos && g_get_monotonic_time () < deadline) {
    if (GstBuffer * b = gst_harness_try_pull (h)) {
      r.buffers++;
      GstAeFrameSettingsMeta *m = gst_buffer_get_ae_frame_settings_meta (b);
      if (m && (m->flags & GST_AE_FRAME_SETTINGS_FLAG_PROBE))
        r.flagged++;
      gst_buffer_unref (b);
      continue;
    }
    while (GstEvent * e = gst_harness_try_pull_event (h)) {
      eos |= GST_EVENT_TYPE (e) == GST_EVENT_EOS;
      gst_event_unref (e);
    }
    if (!eos)
      g_usleep (1000);
  }
  while (GstBuffer * b = gst_harness_try_pull (h)) {
    r.buffers++;
    GstAeFrameSettingsMeta *m = gst_buffer_get_ae_frame_settings_meta (b);
    if (m && (m->flags & GST_AE_FRAME_SETTINGS_FLAG_PROBE))
      r.flagged++;
    gst_buffer_unref (b);
  }
  EXPECT_TRUE (eos) << "no EOS within 120 s";

  while (GstMessage * m = gst_bus_pop (bus)) {
    const GstStructure *s = gst_message_get_structure (m);
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT && gst_structure_has_name (s, "autoexposure")) {
      Frame f;
      gst_structure_get_double (s, "exposure", &f.exposure_us);
      gst_structure_get_double (s, "gain", &f.gain_db);
      gst_structure_get_double (s, "focus", &f.focus);
      gst_structure_get_double (s, "mean", &f.mean);
      gst_structure_get_double (s, "metric", &f.metric);
      EXPECT_TRUE (gst_structure_get_boolean (s, "probe", &f.probe));
      EXPECT_TRUE (gst_structure_get_double (s, "probe-share", &f.probe_share));
      f.state = gst_structure_get_string (s, "state");
      r.messages.push_back (f);
    } else if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING
        || GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR) {
      GError *err = nullptr;
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING)
        gst_message_parse_warning (m, &err, nullptr);
      else
        gst_message_parse_error (m, &err, nullptr);
      (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING ? r.warnings : r.errors) +=
          std::string (err->message) + "\n";
      g_error_free (err);
    }
    gst_message_unref (m);
  }
  gst_bus_set_flushing (bus, TRUE);
  gst_element_set_bus (h->element, nullptr);
  gst_object_unref (bus);
  gst_harness_teardown (h);
  return r;
}

int
probes (const PipelineRun & r)
{
  int n = 0;
  for (const Frame & f : r.messages)
    n += f.probe;
  return n;
}

/* The frames held at the estimate after the first decision (not probes). */
std::vector<Frame>
held (const PipelineRun & r)
{
  std::vector<Frame> out;
  for (const Frame & f : r.messages)
    if ((f.state == "converged" || f.state == "locked") && !f.probe)
      out.push_back (f);
  return out;
}

/* The message after the first scan's last probe. */
std::size_t
first_scan_end (const PipelineRun & r)
{
  std::size_t first = 0;
  while (first < r.messages.size () && !r.messages[first].probe)
    first++;
  while (first < r.messages.size () && r.messages[first].probe)
    first++;
  return first;
}

/* The most probes in any 100 messages after the first scan's last probe. */
int
max_probes_per_100_after_scan (const PipelineRun & r)
{
  const std::size_t first = first_scan_end (r);
  int worst = 0, in_window = 0;
  for (std::size_t i = first; i < r.messages.size (); i++) {
    in_window += r.messages[i].probe;
    if (i >= first + 100)
      in_window -= r.messages[i - 100].probe;
    worst = std::max (worst, in_window);
  }
  return worst;
}

}  /* namespace */

TEST (FocusDriving, ParticleFilterFocusesAndMarksProbes)
{
  /* Frames come as fast as the simulator renders them while the settings
   * are written on the element's worker thread, so under load a probe can
   * take a few frames more to arrive: room for the scan and a few rounds. */
  const PipelineRun r = run_pipeline ("algorithm=particle-filter", 480);
  ASSERT_TRUE (r.errors.empty ()) << r.errors;
  ASSERT_EQ (r.messages.size (), 480u);
  EXPECT_EQ (r.buffers, 480);
  /* mark (the default): every probe frame carries the flag, no other does. */
  EXPECT_GT (probes (r), 210);
  EXPECT_EQ (r.flagged, probes (r));
  const std::vector<Frame> h = held (r);
  ASSERT_GE (h.size (), 4u) << "not one decision held";
  const Frame & last = h.back ();
  /* The simulator is sharp at 0.5; hdrsimsrc's 0..1.3 gives 14 focus levels
   * 0.1 apart, 0.5 among them, and the filter holds a level. */
  EXPECT_NEAR (last.focus, 0.5, 0.1 + 1e-9) << "started at 0.1";
  EXPECT_NEAR (last.focus * 10.0, std::round (last.focus * 10.0), 1e-6)
      << "the held focus is not a level";
  EXPECT_GT (last.mean, 0.1);
  EXPECT_LT (last.mean, 0.8);
  EXPECT_GT (last.metric, 2.5);
}

/* The default probe-budget (0.1) beside 1, the paper's experiment. The
 * windows are checked from the first scan's end (the first scan is exempt
 * from the budget). */
TEST (FocusDriving, ProbeBudgetBoundsEveryWindowAndTheMessageSaysSo)
{
  const PipelineRun live = run_pipeline ("algorithm=particle-filter", 3000);
  ASSERT_EQ (live.messages.size (), 3000u) << live.warnings << live.errors;
  EXPECT_LE (max_probes_per_100_after_scan (live), 10);
  bool locked = false;
  /* Every window wholly past the first scan, which is exempt. */
  const std::size_t scan_end = first_scan_end (live);
  ASSERT_LT (scan_end + 100, live.messages.size ());
  for (std::size_t i = scan_end + 100; i < live.messages.size (); i++) {
    EXPECT_LE (live.messages[i].probe_share, 0.1 + 1e-9) << "frame " << i;
    locked |= live.messages[i].state == "locked";
  }
  EXPECT_TRUE (locked) << "the filter never settled on the still room";

  const PipelineRun paper = run_pipeline ("algorithm=particle-filter probe-budget=1", 800);
  ASSERT_EQ (paper.messages.size (), 800u);
  EXPECT_GT (max_probes_per_100_after_scan (paper), 50);
  EXPECT_GT (paper.messages.back ().probe_share, 0.5);
}

TEST (FocusDriving, DroppedProbesNeverReachTheSink)
{
  const PipelineRun r = run_pipeline ("algorithm=particle-filter probe-frames=drop", 300);
  ASSERT_TRUE (r.errors.empty ()) << r.errors;
  ASSERT_EQ (r.messages.size (), 300u);
  EXPECT_GT (probes (r), 0);
  EXPECT_EQ (r.buffers, 300 - probes (r));
  EXPECT_EQ (r.flagged, 0);
}

TEST (FocusDriving, PassedProbesAreNotFlagged)
{
  const PipelineRun r = run_pipeline ("algorithm=sweep probe-frames=pass", 320);
  ASSERT_TRUE (r.errors.empty ()) << r.errors;
  EXPECT_EQ (r.buffers, 320);
  EXPECT_EQ (r.flagged, 0);
  EXPECT_GE (probes (r), 210);
  const std::vector<Frame> h = held (r);
  ASSERT_GE (h.size (), 3u);
  /* Within a level (0.1) of the sharp 0.5: at a bright cell the entropy's
   * maximum can sit one level off (blurred clipped edges add magnitudes). */
  EXPECT_NEAR (h.back ().focus, 0.5, 0.1 + 1e-9) << "held "
      << h.back ().exposure_us << " us " << h.back ().gain_db << " dB, h " << h.back ().metric;
}

TEST (FocusDriving, MeanWithContrastAutofocus)
{
  const PipelineRun r = run_pipeline ("algorithm=mean autofocus=contrast", 150);
  ASSERT_TRUE (r.errors.empty ()) << r.errors;
  EXPECT_TRUE (r.warnings.empty ()) << r.warnings;
  ASSERT_EQ (r.messages.size (), 150u);
  EXPECT_EQ (probes (r), 0);
  const Frame & last = r.messages.back ();
  EXPECT_NEAR (last.focus, 0.5, 0.03);
  EXPECT_NEAR (last.mean, 0.4, 0.06);
}

TEST (FocusDriving, ContrastAutofocusIgnoredWhereTheMethodFocusesItself)
{
  const PipelineRun r = run_pipeline ("algorithm=sweep autofocus=contrast", 20);
  ASSERT_TRUE (r.errors.empty ()) << r.errors;
  EXPECT_NE (r.warnings.find ("autofocus=contrast is ignored"), std::string::npos)
      << r.warnings;
}

TEST (FocusDriving, WithoutFocusPropertyOnlyExposureIsSearchedAndTheUserIsTold)
{
  const PipelineRun r = run_pipeline ("algorithm=particle-filter focus-property=\"\"", 240);
  ASSERT_TRUE (r.errors.empty ()) << r.errors;
  EXPECT_NE (r.warnings.find ("focus-property is empty"), std::string::npos) << r.warnings;
  ASSERT_FALSE (r.messages.empty ());
  for (const Frame & f : r.messages)
    EXPECT_DOUBLE_EQ (f.focus, 0.1);
  /* One focus level: the full scan is the 15 exposure levels only. */
  const std::vector<Frame> h = held (r);
  ASSERT_GE (h.size (), 5u);
  EXPECT_GT (h.back ().mean, 0.1);
}

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
