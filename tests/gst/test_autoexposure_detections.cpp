/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* autoexposure and a detector: autoexposure-detections events from
 * downstream (also through queue ! videoconvert ! tee), ROI metas from
 * upstream, ageing out, malformed events, and detection-focus metering the
 * reported target. */
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include "gst/autoexposure/detection-event.h"
#include "gst/autoexposure/frame-settings-meta.h"
#include "test_camera_object.h"

namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;
constexpr guint kDetectionFocus = 1;

/* A bright frame (200) with a dark 16×12 square (20) at (24, 18), scaled
 * to @width × @height. */
GstBuffer *
target_frame (guint64 index, int width = kWidth, int height = kHeight)
{
  GstBuffer *b = gst_buffer_new_allocate (nullptr, (gsize) width * height, nullptr);
  GstMapInfo map;
  gst_buffer_map (b, &map, GST_MAP_WRITE);
  for (int y = 0; y < height; y++)
    for (int x = 0; x < width; x++) {
      const int sx = x * kWidth / width, sy = y * kHeight / height;
      map.data[y * width + x] = (sx >= 24 && sx < 40 && sy >= 18 && sy < 30) ? 20 : 200;
    }
  gst_buffer_unmap (b, &map);
  GST_BUFFER_PTS (b) = index * GST_SECOND / 30;
  GST_BUFFER_DURATION (b) = GST_SECOND / 30;
  return b;
}

/* The dark square as the detector reports it, in a frame of @scale × our size. */
GstEvent *
square_event (GstClockTime running_time, double scale = 1.0)
{
  GstAeDetectionBox box = { { 24, 18, 40, 18, 40, 30, 24, 30 }, 0.8, 5 };
  for (double &c : box.corners)
    c *= scale;
  GstAeDetections d = { running_time, running_time, (guint) (kWidth * scale),
    (guint) (kHeight * scale), 1, &box };
  return gst_ae_detections_event_new (&d);
}

class DetectionsTest : public ::testing::Test
{
protected:
  void SetUp () override
  {
    h_ = gst_harness_new ("autoexposure");
    ASSERT_NE (h_, nullptr);
    bus_ = gst_bus_new ();
    gst_element_set_bus (h_->element, bus_);
    cam_ = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
    gst_object_ref_sink (cam_);
    g_object_set (h_->element, "source", cam_, "algorithm", kDetectionFocus, NULL);
    const std::string caps = "video/x-raw,format=GRAY8,width=" + std::to_string (width_) +
        ",height=" + std::to_string (height_) + ",framerate=30/1";
    gst_harness_set_src_caps_str (h_, caps.c_str ());
  }
  void TearDown () override
  {
    gst_harness_teardown (h_);
    gst_object_unref (cam_);
    while (GstMessage * m = gst_bus_pop (bus_))
      gst_message_unref (m);
    gst_object_unref (bus_);
  }

  struct Report {
    guint targets = 0;
    double metric = 0.0;
    double mean = 0.0;
    std::string state;
  };

  /* Pushes frame @index (optionally changed by @edit) and returns what its message said. */
  Report push (guint64 index, void (*edit) (GstBuffer *) = nullptr)
  {
    GstBuffer *b = target_frame (index, width_, height_);
    /* The pushed frames never respond to the exposure: they say what they
     * were taken with, so that every frame is judged (a camera that does not
     * say is the camera-path tests' subject). */
    gdouble exposure = 0.0;
    g_object_get (cam_, "exposure", &exposure, NULL);
    gst_buffer_add_ae_frame_settings_meta (b, exposure, 0.0, 0.0,
        GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
    if (edit)
      edit (b);
    EXPECT_EQ (gst_harness_push (h_, b), GST_FLOW_OK);
    gst_buffer_unref (gst_harness_pull (h_));
    Report r;
    drain (&r);
    return r;
  }

  /* Takes every message off the bus: the report of the last autoexposure
   * message into @r, warnings counted (gst_bus_pop_filtered would drop them). */
  void drain (Report * r = nullptr)
  {
    while (GstMessage * m = gst_bus_pop (bus_)) {
      const GstStructure *s = gst_message_get_structure (m);
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING) {
        GError *err = nullptr;
        gst_message_parse_warning (m, &err, nullptr);
        last_warning_ = err->message;
        g_error_free (err);
        warnings_++;
      } else if (r && GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT
          && gst_structure_has_name (s, "autoexposure")) {
        EXPECT_TRUE (gst_structure_get_uint (s, "targets", &r->targets));
        gst_structure_get_double (s, "metric", &r->metric);
        gst_structure_get_double (s, "mean", &r->mean);
        const gchar *state = gst_structure_get_string (s, "state");
        r->state = state ? state : "";
      }
      gst_message_unref (m);
    }
  }

  guint warnings ()
  {
    drain ();
    const guint n = warnings_;
    warnings_ = 0;
    return n;
  }

  /* Frames until the worker has read the camera and the controller runs
   * (until then every frame reports "locked"); returns the next index. */
  guint64 warm_up ()
  {
    guint64 i = 0;
    for (; i < 400; i++) {
      if (push (i).state != "locked")
        return i + 1;
      g_usleep (2000);
    }
    ADD_FAILURE () << "the controller never started";
    return i;
  }

  int width_ = kWidth;
  int height_ = kHeight;
  GstHarness *h_ = nullptr;
  GstBus *bus_ = nullptr;
  TestCamera *cam_ = nullptr;
  std::string last_warning_;
  guint warnings_ = 0;
};

TEST_F (DetectionsTest, EventTargetIsMeteredByDetectionFocus)
{
  guint64 n = warm_up ();
  Report before = push (n++);
  EXPECT_EQ (before.targets, 0u);
  /* Without a target, detection-focus meters the frame like mean. */
  EXPECT_NEAR (before.metric, before.mean, 1e-9);

  ASSERT_TRUE (gst_harness_push_upstream_event (h_, square_event (n * GST_SECOND / 30)));
  Report seen = push (n);
  EXPECT_EQ (seen.targets, 1u);
  /* The masked mean sits near the dark square's 20/255, far below the frame's. */
  EXPECT_LT (seen.metric, 0.5 * seen.mean);
  EXPECT_GT (seen.metric, 20.0 / 255.0 - 1e-6);
}

TEST_F (DetectionsTest, BoxesFromAScaledFrameMeterTheSamePlace)
{
  guint64 n = warm_up ();
  ASSERT_TRUE (gst_harness_push_upstream_event (h_, square_event (n * GST_SECOND / 30)));
  const Report same = push (n++);
  EXPECT_LT (same.metric, 0.5 * same.mean);
  /* A detector behind videoscale ×2 reports corners in its own pixels. */
  ASSERT_TRUE (gst_harness_push_upstream_event (h_, square_event (n * GST_SECOND / 30, 2.0)));
  const double scaled = push (n).metric;
  EXPECT_NEAR (scaled, same.metric, 0.01);
}

TEST_F (DetectionsTest, StaleBoxesAgeOutAndEmptyEventsClear)
{
  g_object_set (h_->element, "detection-timeout", (guint64) (100 * GST_MSECOND), NULL);
  push (0);
  ASSERT_TRUE (gst_harness_push_upstream_event (h_, square_event (0)));
  EXPECT_EQ (push (1).targets, 1u);  /* 33 ms after the detection */
  EXPECT_EQ (push (3).targets, 1u);  /* 100 ms */
  EXPECT_EQ (push (4).targets, 0u);  /* 133 ms: gone */
  EXPECT_EQ (push (5).targets, 0u);

  ASSERT_TRUE (gst_harness_push_upstream_event (h_, square_event (5 * GST_SECOND / 30)));
  EXPECT_EQ (push (6).targets, 1u);
  GstAeDetections none = { 6 * GST_SECOND / 30, 6 * GST_SECOND / 30, kWidth, kHeight, 0,
    nullptr };
  ASSERT_TRUE (gst_harness_push_upstream_event (h_, gst_ae_detections_event_new (&none)));
  EXPECT_EQ (push (7).targets, 0u);  /* the detector looked and found nothing */
}

TEST_F (DetectionsTest, MalformedEventsAreIgnoredWithOneWarning)
{
  push (0);
  warnings ();  /* whatever start-up said */
  ASSERT_TRUE (gst_harness_push_upstream_event (h_, square_event (0)));
  EXPECT_EQ (push (1).targets, 1u);

  const char *bad[] = {
    "autoexposure-detections, frame-width=(uint)64, frame-height=(uint)48, "
        "boxes=< [box, corners=< 1.0, 2.0, 30.0, 2.0, 30.0, nan, 1.0, 40.0 >] >",
    "autoexposure-detections, frame-width=(uint)64, frame-height=(uint)48, "
        "boxes=< [box, corners=< 100.0, 2.0, 130.0, 2.0, 130.0, 40.0, 100.0, 40.0 >] >",
    "autoexposure-detections, frame-width=(uint)64, boxes=<>",
  };
  for (const char *text : bad) {
    GstStructure *s = gst_structure_from_string (text, nullptr);
    ASSERT_NE (s, nullptr) << text;
    gst_harness_push_upstream_event (h_, gst_event_new_custom (GST_EVENT_CUSTOM_UPSTREAM, s));
  }
  /* The good boxes stay: a bad event changes nothing. */
  EXPECT_EQ (push (2).targets, 1u);
  EXPECT_EQ (warnings (), 1u);
  EXPECT_NE (last_warning_.find ("malformed"), std::string::npos) << last_warning_;
}

TEST_F (DetectionsTest, RoiMetaOnTheInputIsATarget)
{
  guint64 n = warm_up ();
  Report r = push (n++, [](GstBuffer * b) {
    gst_buffer_add_video_region_of_interest_meta (b, "apriltag", 24, 18, 16, 12);
  });
  EXPECT_EQ (r.targets, 1u);
  EXPECT_LT (r.metric, 0.5 * r.mean);
  /* A meta wholly outside the frame is not. */
  r = push (n, [](GstBuffer * b) {
    gst_buffer_add_video_region_of_interest_meta (b, "apriltag", 100, 100, 16, 12);
  });
  EXPECT_EQ (r.targets, 0u);
}

/* Per frame; instrumented code is several times slower, and the stall
 * this bounds took 10–50 s, so a sanitizer build keeps a looser bound. */
#ifdef AE_SANITIZED
constexpr double kFrameBoundS = 5.0;
#else
constexpr double kFrameBoundS = 0.5;
#endif

/* One box x0..x1 × y0..y1 in pixels of a @fw × @fh frame. */
GstEvent *
box_event (GstClockTime running_time, guint fw, guint fh, double x0, double y0, double x1,
    double y1)
{
  GstAeDetectionBox box = { { x0, y0, x1, y0, x1, y1, x0, y1 }, 0.8, 5 };
  GstAeDetections d = { running_time, running_time, fw, fh, 1, &box };
  return gst_ae_detections_event_new (&d);
}

/* Boxes that reach far past the frame (valid: they overlap it) are metered
 * as the part in the frame, in time bounded by the frame. They took 18 s a
 * frame (±1000 px), more than 50 s (±3000), 9.6 s (a sender thinking the
 * 640×480 frame 64×48), and ±1e300 failed every frame in OpenCV. */
class HugeBoxes : public DetectionsTest
{
protected:
  /* Sends @event, pushes frame @n; its report in *@r, its time returned. */
  double push_timed (GstEvent * event, guint64 n, Report * r)
  {
    EXPECT_TRUE (gst_harness_push_upstream_event (h_, event));
    const gint64 t0 = g_get_monotonic_time ();
    *r = push (n);
    return (g_get_monotonic_time () - t0) / 1e6;
  }
  void run ()
  {
    guint64 n = warm_up ();
    warnings ();
    const GstClockTime dt = GST_SECOND / 30;
    /* The reference: the whole frame, as the clipped boxes all come out. */
    Report clipped;
    push_timed (box_event (n * dt, kWidth, kHeight, 0, 0, kWidth, kHeight), n, &clipped);
    n++;
    ASSERT_EQ (clipped.targets, 1u);
    struct Box { const char *name; double x0, y0, x1, y1; } boxes[] = {
      {"+-1000 px", -1000, -1000, 1000, 1000},
      {"+-3000 px", -3000, -3000, 3000, 3000},
      {"10..400 px of a 64x48 frame", 10, 10, 400, 400},
      {"+-1e300 px", -1e300, -1e300, 1e300, 1e300},
      {"+-DBL_MAX px", -G_MAXDOUBLE, -G_MAXDOUBLE, G_MAXDOUBLE, G_MAXDOUBLE},
    };
    for (const Box &b : boxes) {
      for (int repeat = 0; repeat < 2; repeat++, n++) {
        Report r;
        const double s = push_timed (box_event (n * dt, kWidth, kHeight, b.x0, b.y0, b.x1, b.y1),
            n, &r);
        EXPECT_LT (s, kFrameBoundS) << b.name << " at " << width_ << "x" << height_;
        EXPECT_EQ (r.targets, 1u) << b.name;
        EXPECT_NEAR (r.metric, clipped.metric, 1e-6) << b.name;
      }
    }
    EXPECT_EQ (warnings (), 0u) << last_warning_;
  }
};

class HugeBoxes640 : public HugeBoxes
{
protected:
  HugeBoxes640 ()
  {
    width_ = 640;
    height_ = 480;
  }
};

TEST_F (HugeBoxes, MeteredAsTheirPartInTheFrameInBoundedTime)
{
  run ();
}

TEST_F (HugeBoxes640, MeteredAsTheirPartInTheFrameInBoundedTime)
{
  run ();
}

/* The event of a detector behind queue ! videoconvert ! tee reaches autoexposure. */
TEST (DetectionsPipeline, EventTravelsThroughQueueVideoconvertTee)
{
  const gchar *system_dir = g_getenv ("GST_PLUGIN_SYSTEM_DIR");
  if (system_dir)
    gst_registry_scan_path (gst_registry_get (), system_dir);
  GstElementFactory *vc = gst_element_factory_find ("videoconvert");
  if (!vc)
    GTEST_SKIP () << "videoconvert (gstreamer1.0-plugins-base) is not installed";
  gst_object_unref (vc);

  GError *error = nullptr;
  GstElement *pipeline = gst_parse_launch ("appsrc name=src is-live=false format=time "
      "caps=\"video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1\" ! "
      "autoexposure name=ae algorithm=detection-focus ! queue ! videoconvert ! tee name=t ! "
      "queue ! fakesink name=sink sync=false", &error);
  ASSERT_NE (pipeline, nullptr) << (error ? error->message : "");
  GstElement *src = gst_bin_get_by_name (GST_BIN (pipeline), "src");
  GstElement *sink = gst_bin_get_by_name (GST_BIN (pipeline), "sink");
  GstBus *bus = gst_element_get_bus (pipeline);
  ASSERT_NE (gst_element_set_state (pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);

  auto push_and_report = [&](guint64 index) -> guint {
    GstFlowReturn ret;
    /* The push-buffer signal takes a reference of its own. */
    GstBuffer *buffer = target_frame (index);
    g_signal_emit_by_name (src, "push-buffer", buffer, &ret);
    gst_buffer_unref (buffer);
    EXPECT_EQ (ret, GST_FLOW_OK);
    /* Wait (bounded) for this frame's message. */
    guint targets = G_MAXUINT;
    for (int tries = 0; tries < 100 && targets == G_MAXUINT; tries++) {
      GstMessage *m = gst_bus_timed_pop_filtered (bus, 50 * GST_MSECOND, GST_MESSAGE_ELEMENT);
      if (!m)
        continue;
      const GstStructure *s = gst_message_get_structure (m);
      guint64 frame = 0;
      if (gst_structure_has_name (s, "autoexposure")
          && gst_structure_get_uint64 (s, "frame", &frame) && frame == index)
        gst_structure_get_uint (s, "targets", &targets);
      gst_message_unref (m);
    }
    return targets;
  };

  EXPECT_EQ (push_and_report (0), 0u);
  /* Let frame 0 reach the sink so the upstream path is linked and flowing. */
  g_usleep (50000);
  GstPad *sinkpad = gst_element_get_static_pad (sink, "sink");
  EXPECT_TRUE (gst_pad_push_event (sinkpad, square_event (0)));
  gst_object_unref (sinkpad);
  EXPECT_EQ (push_and_report (1), 1u);

  gst_element_set_state (pipeline, GST_STATE_NULL);
  /* Messages left on the bus hold the pipeline, which holds the bus. */
  gst_bus_set_flushing (bus, TRUE);
  gst_object_unref (bus);
  gst_object_unref (src);
  gst_object_unref (sink);
  gst_object_unref (pipeline);
}

}  // namespace

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
