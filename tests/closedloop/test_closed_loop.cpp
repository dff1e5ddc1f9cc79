/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Closed loop hdrsimsrc → autoexposure (algorithm=mean) on the procedural
 * scene and on real HDR scenes: from 1/100× and 100× of the right exposure,
 * 8- and 16-bit, sensor latency 1 and 3 frames, the mean must come within
 * 5 % of the target in 30 frames and stay within 2 % afterwards.
 */
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

namespace {

constexpr double kTarget = 0.4;
constexpr int kFrames = 60;
constexpr int kConvergeWithin = 30;

struct Frame {
  double mean;
  double exposure_us;
  double gain_db;
};

struct Scene {
  const char *name;
  const char *relative_path;  /* under AE_SHARED_DATA; nullptr: builtin */
};

const Scene kScenes[] = {
  {"builtin", nullptr},
  {"Desk", "hdr/openexr/ScanLines/Desk.exr"},
  {"StillLife", "hdr/openexr/ScanLines/StillLife.exr"},
  {"bridge", "hdr/polyhaven/bridge.exr"},
};

/* The scene property for @s, or "" when its data is absent. */
std::string
scene_uri (const Scene & s, std::string * why)
{
  if (!s.relative_path)
    return "builtin:default";
  const char *data = g_getenv ("AE_SHARED_DATA");
  if (!data) {
    *why = "AE_SHARED_DATA is not set";
    return "";
  }
  std::string path = std::string (data) + "/" + s.relative_path;
  if (!g_file_test (path.c_str (), G_FILE_TEST_EXISTS)) {
    *why = path + " is absent (the shared data folder is not beside the project)";
    return "";
  }
  return path;
}

/* Runs the loop for @frames frames and returns what autoexposure saw. */
std::vector<Frame>
run_loop (const std::string & scene, bool sixteen_bit, unsigned delay, double start_ev_us,
    int frames, const char *response = "linear")
{
  /* Shutter first up to 10 ms, the rest as gain: a start the limits allow. */
  const double shutter = std::min (start_ev_us, 10000.0);
  const double gain_db = 20.0 * std::log10 (start_ev_us / shutter);
  gchar *desc = g_strdup_printf ("hdrsimsrc name=src scene=\"%s\" exposure=%f gain=%f "
      "control-delay=%u bit-depth=12 seed=7 num-buffers=%d response=%s ! "
      "autoexposure name=ae target=%f control-delay=%u gain-max=48 exposure-min=1 "
      "exposure-max=10000", scene.c_str (), shutter, gain_db, delay, frames, response, kTarget,
      delay);
  GstHarness *h = gst_harness_new_parse (desc);
  g_free (desc);
  gst_harness_use_systemclock (h);
  gchar *caps = g_strdup_printf ("video/x-raw,format=%s,width=320,height=240,framerate=100/1",
      sixteen_bit ? "GRAY16_LE" : "GRAY8");
  gst_harness_set_sink_caps_str (h, caps);
  g_free (caps);
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  gst_harness_play (h);

  std::vector<Frame> out;
  for (int i = 0; i < frames; i++) {
    GstBuffer *b = gst_harness_pull (h);
    if (!b)
      break;
    gst_buffer_unref (b);
  }
  while (GstMessage * m = gst_bus_pop (bus)) {
    const GstStructure *s = gst_message_get_structure (m);
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT && gst_structure_has_name (s, "autoexposure")) {
      Frame f;
      gst_structure_get_double (s, "mean", &f.mean);
      gst_structure_get_double (s, "exposure", &f.exposure_us);
      gst_structure_get_double (s, "gain", &f.gain_db);
      out.push_back (f);
    } else if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR) {
      GError *err = nullptr;
      gst_message_parse_error (m, &err, nullptr);
      ADD_FAILURE () << "pipeline error: " << err->message;
      g_error_free (err);
    }
    gst_message_unref (m);
  }
  gst_element_set_bus (h->element, nullptr);
  gst_object_unref (bus);
  gst_harness_teardown (h);
  return out;
}

double
exposure_value_us (const Frame & f)
{
  return f.exposure_us * std::pow (10.0, f.gain_db / 20.0);
}

struct Case {
  int scene;
  bool sixteen_bit;
  unsigned delay;
  double start_factor;
  const char *response = "linear";
};

std::string
case_name (const ::testing::TestParamInfo<Case> &info)
{
  const Case &c = info.param;
  return std::string (kScenes[c.scene].name) + (c.sixteen_bit ? "_16bit" : "_8bit") +
      "_delay" + std::to_string (c.delay) + (c.start_factor < 1 ? "_from_dark" : "_from_bright") +
      (std::string (c.response) == "linear" ? "" : std::string ("_") + c.response);
}

void
PrintTo (const Case & c, std::ostream * os)
{
  *os << kScenes[c.scene].name << (c.sixteen_bit ? " 16-bit" : " 8-bit") << " delay " << c.delay
      << " start ×" << c.start_factor << " response " << c.response;
}

class ClosedLoop : public ::testing::TestWithParam<Case>
{
};

/* The exposure value the loop settles at from the default start, per scene and response. */
double
right_exposure_value (int scene_index, const std::string & scene, const char *response)
{
  static std::map<std::pair<int, std::string>, double> cache;
  double &ev = cache[{scene_index, response}];
  if (ev == 0) {
    std::vector<Frame> f = run_loop (scene, false, 1, 10000.0, 80, response);
    if (f.empty ())
      return 0;
    ev = exposure_value_us (f.back ());
  }
  return ev;
}

TEST_P (ClosedLoop, ConvergesWithoutOscillation)
{
  const Case c = GetParam ();
  std::string why;
  const std::string scene = scene_uri (kScenes[c.scene], &why);
  if (scene.empty ())
    GTEST_SKIP () << why;

  const double right = right_exposure_value (c.scene, scene, c.response);
  ASSERT_GT (right, 0.0);
  std::vector<Frame> f = run_loop (scene, c.sixteen_bit, c.delay, right * c.start_factor,
      kFrames, c.response);
  ASSERT_EQ ((int) f.size (), kFrames);

  int converged = -1;
  for (int i = 0; i < kFrames; i++)
    if (std::fabs (f[i].mean / kTarget - 1.0) <= 0.05) {
      converged = i;
      break;
    }
  std::string trace;
  for (int i = 0; i < kFrames; i++)
    trace += std::to_string (i) + ": mean " + std::to_string (f[i].mean) + " ev " +
        std::to_string (exposure_value_us (f[i])) + "\n";
  ASSERT_GE (converged, 0) << "never converged\n" << trace;
  EXPECT_LE (converged, kConvergeWithin) << trace;

  /* No oscillation after convergence: the mean stays in the ±5 % band, it
   * never overshoots the settled value by more than 2 % of the target on
   * the far side from where it came, and from 10 frames on every frame is
   * within 2 % of the settled value. */
  std::vector<double> tail;
  for (int i = std::min (converged + 10, kFrames - 1); i < kFrames; i++)
    tail.push_back (f[i].mean);
  std::sort (tail.begin (), tail.end ());
  const double settled = tail[tail.size () / 2];
  const double approach_sign = f[0].mean < settled ? 1.0 : -1.0;
  double worst = 0;
  for (int i = converged; i < kFrames; i++) {
    EXPECT_LE (std::fabs (f[i].mean / kTarget - 1.0), 0.05) << "left the band at " << i
        << "\n" << trace;
    const double overshoot = approach_sign * (f[i].mean - settled) / kTarget;
    worst = std::max (worst, overshoot);
    if (i >= converged + 10)
      worst = std::max (worst, std::fabs (f[i].mean - settled) / kTarget);
  }
  EXPECT_LE (worst, 0.02) << trace;
  EXPECT_NEAR (settled, kTarget, 0.05 * kTarget) << trace;
  RecordProperty ("frames_to_converge", converged);
  RecordProperty ("oscillation_percent", std::to_string (100 * worst));
}

std::vector<Case>
all_cases ()
{
  std::vector<Case> v;
  for (int s = 0; s < (int) G_N_ELEMENTS (kScenes); s++)
    for (bool sixteen : { false, true })
      for (unsigned d : { 1u, 3u })
        for (double k : { 0.01, 100.0 })
          v.push_back ({s, sixteen, d, k});
  /* Gamma-encoded sensors: the controller measures the response slope. */
  for (int s : { 0, 1 })
    for (const char *r : { "gamma", "srgb" })
      for (double k : { 0.01, 100.0 })
        v.push_back ({s, false, 3, k, r});
  return v;
}

INSTANTIATE_TEST_SUITE_P (Scenes, ClosedLoop, ::testing::ValuesIn (all_cases ()), case_name);

}  // namespace

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
