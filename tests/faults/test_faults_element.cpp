/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Faults at the autoexposure element's pads and at its camera (GstHarness):
 * a camera that ignores or clamps writes, caps switching between GRAY8 and
 * GRAY16 mid-stream, odd sizes and strides, 1×1 and very large frames, and
 * all-black, all-white and noise-only frames, for every implemented
 * algorithm. Every posted 'autoexposure' message must be free of NaN/inf and
 * its requests within the limits in force.
 */
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

#include "test_camera_object.h"

namespace {

/* Every method but `off`. */
const char *const kAlgorithms[] = {
  "mean", "detection-focus", "gamma-linear", "gamma-nonlinear", "gradient-ascent",
  "noise-aware", "particle-filter", "sweep",
};

/* Limits in force with the test camera (exposure 1..1e6 µs as an int, gain
 * 0..30 dB) and the element's defaults (exposure 1..1e6 µs, gain 0..24 dB)
 * at 30 fps: the frame period caps the exposure. */
constexpr double kExposureMin = 1.0;
constexpr double kExposureMax = 1e6 / 30.0;
constexpr double kGainMin = 0.0;
constexpr double kGainMax = 24.0;

/* What went wrong in the messages seen so far; empty when nothing did. */
struct MessageAudit {
  int messages = 0;
  int requests = 0;          /* messages whose request differs from the frame's settings */
  std::string problems;
  double last_mean = NAN;
  double last_requested_exposure = NAN;

  void check (const GstStructure * s, double exposure_max = kExposureMax)
  {
    messages++;
    const int n = gst_structure_n_fields (s);
    for (int i = 0; i < n; i++) {
      const char *name = gst_structure_nth_field_name (s, i);
      const GValue *v = gst_structure_get_value (s, name);
      if (G_VALUE_HOLDS_DOUBLE (v) && !std::isfinite (g_value_get_double (v)))
        add (s, std::string (name) + " is not finite");
    }
    double req_e = NAN, req_g = NAN, e = NAN, g = NAN, mean = NAN;
    gst_structure_get_double (s, "requested-exposure", &req_e);
    gst_structure_get_double (s, "requested-gain", &req_g);
    gst_structure_get_double (s, "exposure", &e);
    gst_structure_get_double (s, "gain", &g);
    gst_structure_get_double (s, "mean", &mean);
    if (!(req_e >= kExposureMin && req_e <= exposure_max * (1 + 1e-9)))
      add (s, "requested-exposure out of limits");
    if (!(req_g >= kGainMin && req_g <= kGainMax))
      add (s, "requested-gain out of limits");
    if (!(mean >= 0.0 && mean <= 1.0))
      add (s, "mean outside 0..1");
    if (req_e != e || req_g != g)
      requests++;
    last_mean = mean;
    last_requested_exposure = req_e;
  }

  void add (const GstStructure * s, const std::string & what)
  {
    if (problems.size () > 4000)
      return;
    gchar *text = gst_structure_to_string (s);
    problems += what + ": " + text + "\n";
    g_free (text);
  }
};

/* A harness around autoexposure driving a TestCamera, its bus drained by
 * the audit. */
class Rig
{
public:
  explicit Rig (const char *algorithm, TestCamera * cam = nullptr)
  {
    h = gst_harness_new ("autoexposure");
    bus = gst_bus_new ();
    gst_element_set_bus (h->element, bus);
    cam_ = cam ? TEST_CAMERA (gst_object_ref (cam)) :
        TEST_CAMERA (gst_object_ref_sink (g_object_new (TEST_TYPE_CAMERA, NULL)));
    gst_util_set_object_arg (G_OBJECT (h->element), "algorithm", algorithm);
    g_object_set (h->element, "source", cam_, "control-delay", 1u, NULL);
  }
  ~Rig ()
  {
    drain ();
    gst_harness_teardown (h);
    /* The state changes of the teardown left messages naming the element
     * on its bus, which the element holds: dropped, or the two keep each
     * other alive. */
    gst_bus_set_flushing (bus, TRUE);
    gst_object_unref (bus);
    gst_object_unref (cam_);
  }
  Rig (const Rig &) = delete;
  Rig & operator= (const Rig &) = delete;

  /* Pushes @b and pulls it back; FALSE when the element refused it. */
  GstFlowReturn push (GstBuffer * b)
  {
    GST_BUFFER_PTS (b) = pushed * GST_SECOND / 30;
    GST_BUFFER_DURATION (b) = GST_SECOND / 30;
    pushed++;
    const GstFlowReturn r = gst_harness_push (h, b);
    if (r == GST_FLOW_OK)
      gst_buffer_unref (gst_harness_pull (h));
    else
      pushed--;  /* refused: the next one is the first again */
    if (pushed == 1 && r == GST_FLOW_OK)
      wait_prepared ();
    drain ();
    return r;
  }

  /* The worker prepares the camera after the first frame (turns its own
   * loop off, then reads the bounds); the controller runs from then on. */
  void wait_prepared ()
  {
    for (int k = 0; k < 2000; k++) {
      GST_OBJECT_LOCK (cam_);
      const gboolean on = cam_->exposure_auto;
      GST_OBJECT_UNLOCK (cam_);
      if (!on)
        break;
      g_usleep (1000);
    }
    g_usleep (20000);
  }

  void drain ()
  {
    while (GstMessage * m = gst_bus_pop (bus)) {
      const GstStructure *s = gst_message_get_structure (m);
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT && gst_structure_has_name (s, "autoexposure"))
        audit.check (s, exposure_max);
      else if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING
          || GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR) {
        GError *err = nullptr;
        gchar *dbg = nullptr;
        if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR) {
          gst_message_parse_error (m, &err, &dbg);
          errors += std::string (err->message) + "\n";
        } else {
          gst_message_parse_warning (m, &err, &dbg);
          warnings += std::string (err->message) + "\n";
        }
        g_error_free (err);
        g_free (dbg);
      }
      gst_message_unref (m);
    }
  }

  TestCamera *cam () { return cam_; }

  GstHarness *h = nullptr;
  GstBus *bus = nullptr;
  MessageAudit audit;
  std::string warnings, errors;
  guint64 pushed = 0;
  double exposure_max = kExposureMax;

private:
  TestCamera *cam_ = nullptr;
};

enum class Fill { Black, White, Noise, DarkNoise, Ramp };

const char *
fill_name (Fill f)
{
  switch (f) {
    case Fill::Black: return "black";
    case Fill::White: return "white";
    case Fill::Noise: return "noise";
    case Fill::DarkNoise: return "dark-noise";
    case Fill::Ramp: return "ramp";
  }
  return "?";
}

/* A frame of @caps (any format the element takes) whose whole memory is
 * @fill; GRAY16 samples are bounded by @max16 (2^bit-depth − 1). */
GstBuffer *
frame_for_caps (const char *caps_str, Fill fill, std::mt19937 * rng, guint max16 = 65535)
{
  GstCaps *caps = gst_caps_from_string (caps_str);
  GstVideoInfo info;
  gsize size = 0;
  gboolean gray16 = FALSE;
  const GstStructure *s = gst_caps_get_structure (caps, 0);
  if (gst_structure_has_name (s, "video/x-bayer")) {
    gint w = 0, hgt = 0;
    gst_structure_get_int (s, "width", &w);
    gst_structure_get_int (s, "height", &hgt);
    size = (gsize) GST_ROUND_UP_4 (w) * hgt;
  } else {
    EXPECT_TRUE (gst_video_info_from_caps (&info, caps)) << caps_str;
    size = GST_VIDEO_INFO_SIZE (&info);
    gray16 = GST_VIDEO_INFO_FORMAT (&info) == GST_VIDEO_FORMAT_GRAY16_LE;
  }
  gst_caps_unref (caps);
  GstBuffer *b = gst_buffer_new_allocate (nullptr, size, nullptr);
  GstMapInfo map;
  gst_buffer_map (b, &map, GST_MAP_WRITE);
  std::uniform_int_distribution<int> any (0, 65535);
  std::normal_distribution<double> dark (2.0, 2.0);
  const guint top = gray16 ? max16 : 255;
  for (gsize i = 0; i < size; i += gray16 ? 2 : 1) {
    guint v = 0;
    switch (fill) {
      case Fill::Black: v = 0; break;
      case Fill::White: v = top; break;
      case Fill::Noise: v = (guint) any (*rng) % (top + 1); break;
      case Fill::DarkNoise: v = (guint) std::lround (std::fmin (std::fmax (dark (*rng), 0.0), top)); break;
      case Fill::Ramp: v = (guint) (i * 7 % (top + 1)); break;
    }
    map.data[i] = (guint8) (v & 0xff);
    if (gray16 && i + 1 < size)
      map.data[i + 1] = (guint8) (v >> 8);
  }
  gst_buffer_unmap (b, &map);
  return b;
}

/* A frame of the linear test camera: reflectance ramp 0.2..0.8 (mean 0.5)
 * times exposure / 20000 µs and the gain, so the mean is 0.4 at 16 ms, 0 dB. */
GstBuffer *
camera_frame (TestCamera * cam, int w, int hgt)
{
  GST_OBJECT_LOCK (cam);
  const double e = cam->exposure_us, g = cam->gain_db;
  GST_OBJECT_UNLOCK (cam);
  GstBuffer *b = gst_buffer_new_allocate (nullptr, (gsize) w * hgt, nullptr);
  GstMapInfo map;
  gst_buffer_map (b, &map, GST_MAP_WRITE);
  const double k = e * std::pow (10.0, g / 20.0) / 20000.0;
  for (int y = 0; y < hgt; y++)
    for (int x = 0; x < w; x++)
      map.data[y * w + x] = (guint8) std::lround (std::fmin ((0.2 + 0.6 * x / (w - 1)) * k, 1.0) * 255);
  gst_buffer_unmap (b, &map);
  return b;
}

}  // namespace

/* ---- the camera does not take what is written ---- */

/* A camera that drops every write for a while: the loop asks for ever more
 * light, must stay within its limits and never stall, and once the camera
 * takes writes again it must converge — even though its request has been
 * the same (the maximum) for many frames. */
TEST (SourceWrites, IgnoredWritesStayBoundedAndTheLoopRecovers)
{
  TestCamera *cam = TEST_CAMERA (gst_object_ref_sink (g_object_new (TEST_TYPE_CAMERA, NULL)));
  cam->write_mode = TEST_CAMERA_WRITES_IGNORED;
  Rig rig ("mean", cam);
  gst_harness_set_src_caps_str (rig.h, "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1");
  const gint64 t0 = g_get_monotonic_time ();
  for (int i = 0; i < 60; i++) {
    ASSERT_EQ (rig.push (camera_frame (cam, 64, 48)), GST_FLOW_OK);
    g_usleep (2000);  /* let the worker write */
  }
  EXPECT_LT (g_get_monotonic_time () - t0, 10 * G_USEC_PER_SEC);
  EXPECT_GT (cam->ignored, 0u);
  EXPECT_EQ (rig.audit.problems, "");
  EXPECT_NEAR (rig.audit.last_requested_exposure, kExposureMax, 1.0)
      << "a dark frame that stays dark: the request should sit at the longest exposure";
  EXPECT_NE (rig.warnings.find ("does not keep the exposure written"), std::string::npos)
      << "no warning about the dropped writes: " << rig.warnings;

  GST_OBJECT_LOCK (cam);
  cam->write_mode = TEST_CAMERA_WRITES_APPLY;
  GST_OBJECT_UNLOCK (cam);
  int converged_at = -1;
  for (int i = 0; i < 80; i++) {
    ASSERT_EQ (rig.push (camera_frame (cam, 64, 48)), GST_FLOW_OK);
    g_usleep (2000);  /* let the worker write */
    if (converged_at < 0 && std::fabs (rig.audit.last_mean / 0.4 - 1) < 0.05)
      converged_at = i;
  }
  std::printf ("[ignored writes] %u writes ignored; after the camera takes writes again: "
      "within 5 %% at frame %d, final mean %.3f, camera %d us %.1f dB\n", cam->ignored,
      converged_at, rig.audit.last_mean, cam->exposure_us, cam->gain_db);
  EXPECT_GE (converged_at, 0) << "the loop never recovers once the camera takes writes again";
  EXPECT_NEAR (rig.audit.last_mean, 0.4, 0.04);
  EXPECT_EQ (rig.audit.problems, "");
  gst_object_unref (cam);
}

/* A camera whose real exposure range ends at 2 ms though its property
 * says 1 s: requests stay within limits and finite; the gain makes up for
 * the missing light. */
TEST (SourceWrites, ClampedWritesStayBounded)
{
  TestCamera *cam = TEST_CAMERA (gst_object_ref_sink (g_object_new (TEST_TYPE_CAMERA, NULL)));
  cam->write_mode = TEST_CAMERA_WRITES_CLAMPED;
  cam->real_max_us = 2000;
  Rig rig ("mean", cam);
  gst_harness_set_src_caps_str (rig.h, "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1");
  for (int i = 0; i < 120; i++) {
    ASSERT_EQ (rig.push (camera_frame (cam, 64, 48)), GST_FLOW_OK);
    g_usleep (2000);
  }
  std::printf ("[clamped writes] %u writes clamped; final mean %.3f, camera %d us %.1f dB\n",
      cam->ignored, rig.audit.last_mean, cam->exposure_us, cam->gain_db);
  EXPECT_GT (cam->ignored, 0u);
  EXPECT_EQ (rig.audit.problems, "");
  EXPECT_LE (cam->exposure_us, 2000);
  gst_object_unref (cam);
}

/* ---- caps, sizes and strides ---- */

/* GRAY8 ↔ GRAY16_LE (and new sizes) mid-stream: the next frame is metered
 * with the new layout, for every algorithm (each keeps per-size buffers). */
TEST (Caps, Gray8AndGray16AlternateMidStream)
{
  struct Step {
    const char *caps;
    guint value;    /* every sample */
    double mean;    /* expected */
  };
  const Step steps[] = {
    {"video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1", 100, 100 / 255.0},
    {"video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1", 40000, 40000 / 65535.0},
    {"video/x-raw,format=GRAY8,width=33,height=17,framerate=30/1", 200, 200 / 255.0},
    {"video/x-raw,format=GRAY16_LE,width=161,height=7,framerate=30/1", 1000, 1000 / 65535.0},
    {"video/x-raw,format=GRAY8,width=640,height=480,framerate=30/1", 30, 30 / 255.0},
    {"video/x-raw,format=GRAY16_LE,width=2,height=2,framerate=30/1", 65535, 1.0},
  };
  for (const char *algorithm : kAlgorithms) {
    SCOPED_TRACE (algorithm);
    Rig rig (algorithm);
    for (int round = 0; round < 2; round++)
      for (const Step &st : steps) {
        gst_harness_set_src_caps_str (rig.h, st.caps);
        for (int i = 0; i < 4; i++) {
          GstCaps *caps = gst_caps_from_string (st.caps);
          GstVideoInfo info;
          gst_video_info_from_caps (&info, caps);
          gst_caps_unref (caps);
          GstBuffer *b = gst_buffer_new_allocate (nullptr, GST_VIDEO_INFO_SIZE (&info), nullptr);
          GstMapInfo map;
          gst_buffer_map (b, &map, GST_MAP_WRITE);
          const gboolean g16 = GST_VIDEO_INFO_FORMAT (&info) == GST_VIDEO_FORMAT_GRAY16_LE;
          for (gsize k = 0; k < map.size; k += g16 ? 2 : 1) {
            map.data[k] = (guint8) (st.value & 0xff);
            if (g16)
              map.data[k + 1] = (guint8) (st.value >> 8);
          }
          gst_buffer_unmap (b, &map);
          ASSERT_EQ (rig.push (b), GST_FLOW_OK) << st.caps;
          EXPECT_NEAR (rig.audit.last_mean, st.mean, 1e-3) << st.caps << " frame " << i;
        }
      }
    EXPECT_EQ (rig.audit.problems, "");
    EXPECT_EQ (rig.errors, "");
  }
}

/* Odd widths and heights in every format family, from the smallest the
 * caps allow; and buffers with a video meta giving an odd offset and a
 * stride wider than the row. */
TEST (Caps, OddSizesAndStrides)
{
  const char *formats[] = {"GRAY8", "GRAY16_LE", "RGB", "BGRx", "I420", "NV12", "bayer:rggb"};
  const int sizes[][2] = {{2, 2}, {3, 2}, {2, 3}, {3, 3}, {5, 7}, {13, 3}, {7, 13}, {641, 479}};
  std::mt19937 rng (1);
  for (const char *algorithm : kAlgorithms) {
    SCOPED_TRACE (algorithm);
    Rig rig (algorithm);
    for (const char *format : formats) {
      for (const auto &sz : sizes) {
        gchar *caps = g_str_has_prefix (format, "bayer:") ?
            g_strdup_printf ("video/x-bayer,format=%s,width=%d,height=%d,framerate=30/1",
            format + 6, sz[0], sz[1]) :
            g_strdup_printf ("video/x-raw,format=%s,width=%d,height=%d,framerate=30/1", format,
            sz[0], sz[1]);
        gst_harness_set_src_caps_str (rig.h, caps);
        for (int i = 0; i < 3; i++)
          ASSERT_EQ (rig.push (frame_for_caps (caps, i == 1 ? Fill::Noise : Fill::Ramp, &rng)),
              GST_FLOW_OK) << caps;
        g_free (caps);
      }
    }
    /* A video meta wins over the caps: odd offset, stride of row + 13
     * bytes (GRAY16: + 14, samples stay 2-byte aligned). */
    for (const char *format : {"GRAY8", "GRAY16_LE"}) {
      const gboolean g16 = g_str_equal (format, "GRAY16_LE");
      for (const auto &sz : sizes) {
        gchar *caps = g_strdup_printf ("video/x-raw,format=%s,width=%d,height=%d,framerate=30/1",
            format, sz[0], sz[1]);
        gst_harness_set_src_caps_str (rig.h, caps);
        const gsize offset = g16 ? 6 : 7;
        const gint stride = sz[0] * (g16 ? 2 : 1) + (g16 ? 14 : 13);
        const gsize size = offset + (gsize) stride * sz[1];
        GstBuffer *b = gst_buffer_new_allocate (nullptr, size, nullptr);
        gst_buffer_memset (b, 0, 0x80, size);
        gsize offsets[GST_VIDEO_MAX_PLANES] = {offset};
        gint strides[GST_VIDEO_MAX_PLANES] = {stride};
        gst_buffer_add_video_meta_full (b, GST_VIDEO_FRAME_FLAG_NONE,
            g16 ? GST_VIDEO_FORMAT_GRAY16_LE : GST_VIDEO_FORMAT_GRAY8, sz[0], sz[1], 1, offsets,
            strides);
        ASSERT_EQ (rig.push (b), GST_FLOW_OK) << caps;
        /* 0x80 in every byte: GRAY8 128, GRAY16 0x8080. */
        EXPECT_NEAR (rig.audit.last_mean, g16 ? 0x8080 / 65535.0 : 128 / 255.0, 1e-3) << caps;
        g_free (caps);
      }
    }
    EXPECT_EQ (rig.audit.problems, "");
    EXPECT_EQ (rig.errors, "");
  }
}

/* A video meta whose stride is 0, negative, or whose rows run past the
 * memory: the frame passes through unmetered with a warning. */
TEST (Caps, BadVideoMetaPassesUnmetered)
{
  Rig rig ("mean");
  gst_harness_set_src_caps_str (rig.h, "video/x-raw,format=GRAY8,width=16,height=16,framerate=30/1");
  for (gint stride : {0, -16, 4096}) {
    GstBuffer *b = gst_buffer_new_allocate (nullptr, 256, nullptr);
    gst_buffer_memset (b, 0, 10, 256);
    gsize offsets[GST_VIDEO_MAX_PLANES] = {0};
    gint strides[GST_VIDEO_MAX_PLANES] = {stride};
    gst_buffer_add_video_meta_full (b, GST_VIDEO_FRAME_FLAG_NONE, GST_VIDEO_FORMAT_GRAY8, 16, 16,
        1, offsets, strides);
    EXPECT_EQ (rig.push (b), GST_FLOW_OK) << "stride " << stride;
  }
  EXPECT_NE (rig.warnings.find ("too small"), std::string::npos) << rig.warnings;
  EXPECT_EQ (rig.audit.problems, "");
}

/* 1×1 is below the caps' 2×2 minimum: refused at negotiation with a
 * warning that names what is metered, never a crash; 2×2 then works. */
TEST (Caps, OneByOneIsRefusedCleanly)
{
  for (const char *caps : {"video/x-raw,format=GRAY8,width=1,height=1,framerate=30/1",
           "video/x-raw,format=GRAY16_LE,width=1,height=1,framerate=30/1",
           "video/x-bayer,format=rggb,width=1,height=1,framerate=30/1"}) {
    Rig rig ("mean");
    gst_harness_set_src_caps_str (rig.h, caps);
    GstBuffer *b = gst_buffer_new_allocate (nullptr, 4, nullptr);
    gst_buffer_memset (b, 0, 0, 4);
    EXPECT_EQ (rig.push (b), GST_FLOW_NOT_NEGOTIATED) << caps;
    EXPECT_NE (rig.warnings.find ("cannot meter"), std::string::npos) << rig.warnings;
    gst_harness_set_src_caps_str (rig.h, "video/x-raw,format=GRAY8,width=2,height=2,framerate=30/1");
    std::mt19937 rng (2);
    EXPECT_EQ (rig.push (frame_for_caps ("video/x-raw,format=GRAY8,width=2,height=2", Fill::Noise,
                &rng)), GST_FLOW_OK);
    EXPECT_EQ (rig.audit.problems, "");
  }
}

/* Refused for their size (the format is fine): the warning says the size
 * and the sizes metered, not only the formats; a format not metered still
 * lists the formats. Each rig then streams 2×2, as after any refusal. */
TEST (Caps, SizeOutsideTheRangeIsNamedInTheRefusal)
{
  const struct {
    const char *caps;
    const char *words;
  } cases[] = {
    {"video/x-raw,format=GRAY8,width=1,height=1,framerate=30/1",
        "a 1x1 frame is outside the sizes metered, 2..32768 pixels"},
    {"video/x-raw,format=GRAY16_LE,width=32769,height=2,framerate=30/1",
        "a 32769x2 frame is outside the sizes metered, 2..32768 pixels"},
    {"video/x-bayer,format=rggb,width=2,height=40000,framerate=30/1",
        "a 2x40000 frame is outside the sizes metered"},
    {"video/x-raw,format=YUY2,width=64,height=48,framerate=30/1", "supported formats: GRAY8"},
  };
  for (const auto &c : cases) {
    Rig rig ("mean");
    gst_harness_set_src_caps_str (rig.h, c.caps);
    GstBuffer *b = gst_buffer_new_allocate (nullptr, 4, nullptr);
    gst_buffer_memset (b, 0, 0, 4);
    EXPECT_EQ (rig.push (b), GST_FLOW_NOT_NEGOTIATED) << c.caps;
    EXPECT_NE (rig.warnings.find (c.words), std::string::npos) << rig.warnings;
    if (std::string (c.caps).find ("YUY2") != std::string::npos) {
      EXPECT_EQ (rig.warnings.find ("sizes metered"), std::string::npos) << rig.warnings;
    }
    gst_harness_set_src_caps_str (rig.h, "video/x-raw,format=GRAY8,width=2,height=2,framerate=30/1");
    std::mt19937 rng (2);
    EXPECT_EQ (rig.push (frame_for_caps ("video/x-raw,format=GRAY8,width=2,height=2", Fill::Noise,
                &rng)), GST_FLOW_OK);
    EXPECT_EQ (rig.audit.problems, "");
  }
}

/* 8192×8192 (64 MiB GRAY8, 128 MiB GRAY16) for every algorithm: finite,
 * within limits, and in bounded time. */
TEST (Caps, VeryLargeFramesInBoundedTime)
{
  std::mt19937 rng (3);
  const char *caps8 = "video/x-raw,format=GRAY8,width=8192,height=8192,framerate=30/1";
  const char *caps16 = "video/x-raw,format=GRAY16_LE,width=8192,height=8192,framerate=30/1";
  GstBuffer *frames[] = {frame_for_caps (caps8, Fill::Noise, &rng),
    frame_for_caps (caps16, Fill::Ramp, &rng)};
  for (const char *algorithm : kAlgorithms) {
    SCOPED_TRACE (algorithm);
    Rig rig (algorithm);
    for (int f = 0; f < 2; f++) {
      gst_harness_set_src_caps_str (rig.h, f == 0 ? caps8 : caps16);
      double worst_s = 0;
      for (int i = 0; i < 3; i++) {
        const gint64 t0 = g_get_monotonic_time ();
        ASSERT_EQ (rig.push (gst_buffer_ref (frames[f])), GST_FLOW_OK);
        worst_s = std::fmax (worst_s, (g_get_monotonic_time () - t0) / 1e6);
      }
      std::printf ("[8192x8192 %s] %s: slowest frame %.2f s\n", f == 0 ? "GRAY8" : "GRAY16",
          algorithm, worst_s);
      /* Generous for a loaded CI machine; a frame normally takes well under 1 s. */
      EXPECT_LT (worst_s, 10.0);
    }
    EXPECT_EQ (rig.audit.problems, "");
  }
  for (GstBuffer *b : frames)
    gst_buffer_unref (b);
}

/* ---- degenerate content ---- */

/* All-black, all-white and noise-only frames, 8 and 16 bits (16-bit at 16
 * and at 10 significant bits), for every algorithm: nothing may be NaN or
 * inf, and every request stays within the limits. */
TEST (Content, BlackWhiteAndNoiseFramesForEveryAlgorithm)
{
  std::mt19937 rng (4);
  const Fill fills[] = {Fill::Black, Fill::White, Fill::Noise, Fill::DarkNoise};
  struct Format {
    const char *caps;
    guint bit_depth;
  };
  const Format formats[] = {
    {"video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1", 0},
    {"video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1", 16},
    {"video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1", 10},
  };
  for (const char *algorithm : kAlgorithms)
    for (const Format &fmt : formats)
      for (Fill fill : fills) {
        SCOPED_TRACE (std::string (algorithm) + " " + fmt.caps + " bit-depth " +
            std::to_string (fmt.bit_depth) + " " + fill_name (fill));
        Rig rig (algorithm);
        g_object_set (rig.h->element, "bit-depth", fmt.bit_depth, NULL);
        gst_harness_set_src_caps_str (rig.h, fmt.caps);
        const guint max16 = fmt.bit_depth ? (1u << fmt.bit_depth) - 1 : 65535;
        for (int i = 0; i < 30; i++)
          ASSERT_EQ (rig.push (frame_for_caps (fmt.caps, fill, &rng, max16)), GST_FLOW_OK);
        EXPECT_EQ (rig.audit.messages, 30);
        EXPECT_EQ (rig.audit.problems, "");
        EXPECT_EQ (rig.errors, "");
        if (fill == Fill::Black && g_str_equal (algorithm, "mean")) {
          /* A black frame asks for all the light there is. */
          EXPECT_NEAR (rig.audit.last_requested_exposure, kExposureMax, 1.0);
        }
      }
}

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
