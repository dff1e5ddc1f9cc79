/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * A slice of the lagging-camera matrix (test_loop_matrix, in the core)
 * through the element as users run it: hdrsimsrc with its setting latency
 * 1 or 3 frames, reporting its settings or not (report-settings), live or
 * racing ahead (is-live=false), once with writes landing a frame late at
 * random (delay-jitter=0.2) → autoexposure with its defaults (control-delay
 * 0: measured). mean must bring the mean within 5 % of the target in 30
 * frames (45 with jitter) and hold it; gamma-nonlinear and gradient-ascent
 * must end at the exposure the reporting, live camera of the same delay
 * ends at from the start the loop can know (within ×1.15), reached within
 * 30 frames (45) and held, or, where the method itself is slower than that
 * on the honest camera, no later than the honest camera plus the frames
 * measuring the delay takes (two steps, each waited for: 2 (delay + 1)).
 */
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

namespace {

constexpr double kTarget = 0.4;
constexpr int kFrames = 60;
/* The caps' 30/1: the longest exposure the loop allows. */
constexpr double kFramePeriodUs = 1e6 / 30.0;

struct Frame {
  double mean = 0.0;
  double exposure_us = 0.0;
  guint delay = 0;
  std::string source;
  gboolean settled = FALSE; /* the controller judged it */
};

struct Camera {
  unsigned delay;
  bool reports;
  bool live;
  double jitter;
};

std::string
camera_name (const Camera & c)
{
  return "delay " + std::to_string (c.delay) + (c.reports ? ", reporting" : ", not reporting") +
      (c.live ? ", live" : ", not live") + (c.jitter > 0 ? ", jitter 0.2" : "");
}

/* The frames autoexposure saw, with its defaults but @algorithm. */
std::vector<Frame>
run (const char *algorithm, const Camera & c, double start_us)
{
  gchar *desc = g_strdup_printf ("hdrsimsrc scene=builtin:default seed=7 exposure=%f "
      "control-delay=%u report-settings=%s is-live=%s delay-jitter=%f num-buffers=%d ! "
      "autoexposure name=ae algorithm=%s gain-max=0", start_us, c.delay,
      c.reports ? "true" : "false", c.live ? "true" : "false", c.jitter, kFrames, algorithm);
  GstHarness *h = gst_harness_new_parse (desc);
  g_free (desc);
  if (c.live)
    gst_harness_use_systemclock (h);
  gst_harness_set_sink_caps_str (h,
      "video/x-raw,format=GRAY8,width=320,height=240,framerate=30/1");
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  gst_harness_play (h);
  for (int i = 0; i < kFrames; i++) {
    GstBuffer *b = gst_harness_pull (h);
    if (!b)
      break;
    gst_buffer_unref (b);
  }
  std::vector<Frame> out;
  while (GstMessage * m = gst_bus_pop (bus)) {
    const GstStructure *s = gst_message_get_structure (m);
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT && gst_structure_has_name (s, "autoexposure")) {
      Frame f;
      gst_structure_get_double (s, "mean", &f.mean);
      gst_structure_get_double (s, "exposure", &f.exposure_us);
      gst_structure_get_uint (s, "control-delay", &f.delay);
      const gchar *src = gst_structure_get_string (s, "delay-source");
      f.source = src ? src : "";
      gst_structure_get_boolean (s, "settled", &f.settled);
      out.push_back (f);
    } else if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR) {
      GError *err = nullptr;
      gst_message_parse_error (m, &err, nullptr);
      ADD_FAILURE () << "pipeline error: " << err->message;
      g_error_free (err);
    }
    gst_message_unref (m);
  }
  gst_bus_set_flushing (bus, TRUE);
  gst_element_set_bus (h->element, nullptr);
  gst_object_unref (bus);
  gst_harness_teardown (h);
  return out;
}

std::string
trace (const std::vector<Frame> & f)
{
  std::string t;
  for (std::size_t i = 0; i < f.size (); i++) {
    char line[128];
    std::snprintf (line, sizeof (line), "%2zu: %9.1f µs mean %.3f delay %u %s\n", i,
        f[i].exposure_us, f[i].mean, f[i].delay, f[i].source.c_str ());
    t += line;
  }
  return t;
}

/* Frames from the first the controller ran on (the worker prepares the
 * camera first, in a frame or two, more on a loaded machine) until
 * @in_band holds to the end; −1: it never does. */
template <typename F>
int
settled_from (const std::vector<Frame> & f, F in_band)
{
  int first = 0;
  while (first < (int) f.size () && !f[first].settled)
    first++;
  int from = -1;
  for (int i = (int) f.size () - 1; i >= first && in_band (f[i]); i--)
    from = i - first;
  return from;
}

const Camera kCameras[] = {
  {1, true, true, 0.0}, {1, false, true, 0.0}, {3, false, true, 0.0},
  {1, true, false, 0.0}, {1, false, false, 0.0}, {3, false, false, 0.0},
  {2, false, true, 0.2},
};

TEST (ElementLaggingCamera, MeanSettlesWithTheDefaults)
{
  for (const Camera & c : kCameras)
    for (double start_us : { 100.0, 100000.0 }) {
      const std::vector<Frame> f = run ("mean", c, start_us);
      SCOPED_TRACE (camera_name (c) + " from " + std::to_string (start_us) + " µs");
      ASSERT_EQ ((int) f.size (), kFrames);
      const int from = settled_from (f, [] (const Frame & x) {
            return std::fabs (x.mean / kTarget - 1.0) <= 0.05;
          });
      EXPECT_GE (from, 0) << trace (f);
      EXPECT_LE (from, c.jitter > 0 ? 45 : 30) << trace (f);
      if (!c.reports) {
        EXPECT_EQ (f.back ().source, "measured") << trace (f);
      }
    }
}

/*
 * Cameras that do not report, or are not live, against the honest camera
 * of the same delay.
 */
TEST (ElementLaggingCamera, GradientMethodsEndWhereTheHonestCameraEnds)
{
  for (const char *algorithm : { "gamma-nonlinear", "gradient-ascent" })
    for (double start_us : { 300.0, 300000.0 }) {
      /* The honest camera of the same delay: reporting, live, no jitter,
       * from the start the loop can know. (The methods' own result depends
       * on the delay and the start: gamma-nonlinear from 0.3 ms ends at
       * 21.8 ms with delay 1, at 2.7 ms with 3; from 33.3 ms it stays
       * there.) Without a report the frames taken before the start, clamped
       * to the frame period, has landed cannot be judged: the method starts
       * from the clamped start, as it would on an honest camera there. */
      std::map<std::pair<unsigned, double>, double> reference_us;
      std::map<std::pair<unsigned, double>, int> honest_from; /* its own settling frame */
      auto known_start_us = [start_us] (const Camera & c) {
        return c.reports ? start_us : std::min (start_us, kFramePeriodUs);
      };
      for (const Camera & c : kCameras) {
        const auto key = std::make_pair (c.delay, known_start_us (c));
        if (reference_us.count (key))
          continue;
        const std::vector<Frame> honest = run (algorithm, {c.delay, true, true, 0.0}, key.second);
        ASSERT_EQ ((int) honest.size (), kFrames);
        const double end_us = honest.back ().exposure_us;
        reference_us[key] = end_us;
        honest_from[key] = settled_from (honest, [&] (const Frame & x) {
              return std::fabs (std::log (x.exposure_us / end_us)) <= std::log (1.15);
            });
      }
      for (const Camera & c : kCameras) {
        if (c.reports && c.live && c.jitter == 0.0)
          continue;  /* the reference itself */
        const auto key = std::make_pair (c.delay, known_start_us (c));
        const double reference = reference_us[key];
        const std::vector<Frame> f = run (algorithm, c, start_us);
        const std::string what = std::string (algorithm) + ", " + camera_name (c) + " from " +
            std::to_string (start_us) + " µs; the reporting, live camera of that delay from " +
            std::to_string (known_start_us (c)) + " µs ends at " + std::to_string (reference) +
            " µs from frame " + std::to_string (honest_from[key]);
        SCOPED_TRACE (what);
        ASSERT_EQ ((int) f.size (), kFrames);
        const int from = settled_from (f, [&] (const Frame & x) {
              return std::fabs (std::log (x.exposure_us / reference)) <= std::log (1.15);
            });
        const int measuring = c.reports ? 0 : 2 * ((int) c.delay + 1);
        const int allowed = std::max (c.jitter > 0 ? 45 : 30, honest_from[key] + measuring);
        EXPECT_TRUE (from >= 0 && from <= allowed)
            << "settled from frame " << from << ", allowed " << allowed << "\n" << trace (f);
      }
    }
}

}  // namespace

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
