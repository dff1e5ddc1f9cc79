/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* GstHarness tests of the autoexposure element: properties, caps, messages,
 * binding to a camera object, and bad input. */
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gst/check/gstharness.h>
#include <gst/controller/gstdirectcontrolbinding.h>
#include <gst/controller/gstinterpolationcontrolsource.h>
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include "gst/autoexposure/frame-settings-meta.h"
#include "test_camera_object.h"

namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;
const char *kGray8Caps = "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1";

class ElementTest : public ::testing::Test
{
protected:
  void SetUp () override
  {
    h_ = gst_harness_new ("autoexposure");
    ASSERT_NE (h_, nullptr);
    bus_ = gst_bus_new ();
    gst_element_set_bus (h_->element, bus_);
  }
  void TearDown () override
  {
    unref_all (queued_);
    /* Messages left on the bus hold the element, which holds the bus: drop
     * them, or neither is ever freed. */
    gst_bus_set_flushing (bus_, TRUE);
    gst_harness_teardown (h_);
    gst_object_unref (bus_);
  }

  /* Pending messages of @type; the others stay queued for later calls
   * (gst_bus_pop_filtered would drop them). */
  std::vector<GstMessage *> pop (GstMessageType type)
  {
    while (GstMessage * m = gst_bus_pop (bus_))
      queued_.push_back (m);
    std::vector<GstMessage *> out, keep;
    for (GstMessage *m : queued_)
      (GST_MESSAGE_TYPE (m) == type ? out : keep).push_back (m);
    queued_ = keep;
    return out;
  }
  static void unref_all (std::vector<GstMessage *> &v)
  {
    for (GstMessage *m : v)
      gst_message_unref (m);
    v.clear ();
  }
  std::vector<GstStructure *> ae_messages ()
  {
    std::vector<GstStructure *> out;
    for (GstMessage *m : pop (GST_MESSAGE_ELEMENT)) {
      const GstStructure *s = gst_message_get_structure (m);
      if (gst_structure_has_name (s, "autoexposure"))
        out.push_back (gst_structure_copy (s));
      gst_message_unref (m);
    }
    return out;
  }
  static void free_all (std::vector<GstStructure *> &v)
  {
    for (GstStructure *s : v)
      gst_structure_free (s);
    v.clear ();
  }
  std::string warnings_text ()
  {
    std::string all;
    auto w = pop (GST_MESSAGE_WARNING);
    for (GstMessage *m : w) {
      GError *err = nullptr;
      gchar *dbg = nullptr;
      gst_message_parse_warning (m, &err, &dbg);
      all += err->message;
      all += "\n";
      g_error_free (err);
      g_free (dbg);
    }
    unref_all (w);
    return all;
  }

  GstBuffer *uniform_frame (guint8 value)
  {
    GstBuffer *b = gst_buffer_new_allocate (nullptr, kWidth * kHeight, nullptr);
    gst_buffer_memset (b, 0, value, kWidth * kHeight);
    GST_BUFFER_PTS (b) = frames_pushed_ * GST_SECOND / 30;
    GST_BUFFER_DURATION (b) = GST_SECOND / 30;
    frames_pushed_++;
    return b;
  }

  /* Pixels of a linear camera: reflectance ramp 0.2..0.8 (mean 0.5) times
   * exposure value / 20000 µs, so the mean is 0.4 at 16000 µs and 0 dB. */
  GstBuffer *camera_frame (double exposure_us, double gain_db)
  {
    GstBuffer *b = uniform_frame (0);
    GstMapInfo map;
    gst_buffer_map (b, &map, GST_MAP_WRITE);
    const double k = exposure_us * std::pow (10.0, gain_db / 20.0) / 20000.0;
    for (int y = 0; y < kHeight; y++)
      for (int x = 0; x < kWidth; x++) {
        const double r = 0.2 + 0.6 * x / (kWidth - 1);
        map.data[y * kWidth + x] = (guint8) std::lround (std::fmin (r * k, 1.0) * 255.0);
      }
    gst_buffer_unmap (b, &map);
    return b;
  }

  GstHarness *h_ = nullptr;
  GstBus *bus_ = nullptr;
  guint64 frames_pushed_ = 0;
  std::vector<GstMessage *> queued_;
};

TEST_F (ElementTest, DefaultsAreDocumented)
{
  gchar *algorithm = nullptr, *exposure_property = nullptr, *roi = nullptr;
  gdouble target = 0, exposure_max = 0;
  guint delay = 0;
  g_object_get (h_->element, "target", &target, "control-delay", &delay,
      "exposure-property", &exposure_property, "roi", &roi, "exposure-max", &exposure_max,
      NULL);
  EXPECT_DOUBLE_EQ (target, 0.4);
  EXPECT_EQ (delay, 0u);  /* measured */
  EXPECT_STREQ (exposure_property, "exposure");
  EXPECT_STREQ (roi, "");
  EXPECT_DOUBLE_EQ (exposure_max, 1e6);
  g_free (algorithm);
  g_free (exposure_property);
  g_free (roi);

  /* Every property has a blurb a user can read in gst-inspect. */
  guint n = 0;
  GParamSpec **specs = g_object_class_list_properties (G_OBJECT_GET_CLASS (h_->element), &n);
  for (guint i = 0; i < n; i++) {
    if (specs[i]->owner_type != G_OBJECT_TYPE (h_->element))
      continue;
    const gchar *blurb = g_param_spec_get_blurb (specs[i]);
    ASSERT_NE (blurb, nullptr) << specs[i]->name;
    EXPECT_GT (strlen (blurb), 15u) << specs[i]->name;
  }
  g_free (specs);
}

TEST_F (ElementTest, RoiIsParsedAndBadRoiKeepsOldValue)
{
  g_object_set (h_->element, "roi", "0.25,0.25,0.5,0.5", NULL);
  gchar *roi = nullptr;
  g_object_get (h_->element, "roi", &roi, NULL);
  EXPECT_STREQ (roi, "0.25,0.25,0.5,0.5");
  g_free (roi);

  for (const char *bad : { "0.5,0.5,0.9,0.1", "1,2,3", "a,b,c,d", "0,0,-1,1", "nan,0,1,1" }) {
    g_object_set (h_->element, "roi", bad, NULL);
    g_object_get (h_->element, "roi", &roi, NULL);
    EXPECT_STREQ (roi, "0.25,0.25,0.5,0.5") << bad;
    g_free (roi);
    EXPECT_NE (warnings_text ().find ("roi"), std::string::npos) << bad;
  }
}

TEST_F (ElementTest, CrfFileIsLoadedOrRefused)
{
  gchar *crf = nullptr;
  g_object_set (h_->element, "crf-file", "builtin:gamma", NULL);
  g_object_get (h_->element, "crf-file", &crf, NULL);
  EXPECT_STREQ (crf, "builtin:gamma");
  g_free (crf);
  EXPECT_EQ (warnings_text (), "");

  /* A missing file and a malformed one are refused; the old value stays. */
  gchar *path = g_build_filename (g_get_tmp_dir (), "ae-test-bad-crf.txt", NULL);
  ASSERT_TRUE (g_file_set_contents (path, "not a response file\n", -1, NULL));
  for (const char *bad : { "/nonexistent/response.txt", (const char *) path, "builtin:nope" }) {
    g_object_set (h_->element, "crf-file", bad, NULL);
    g_object_get (h_->element, "crf-file", &crf, NULL);
    EXPECT_STREQ (crf, "builtin:gamma") << bad;
    g_free (crf);
    EXPECT_NE (warnings_text ().find ("crf-file"), std::string::npos) << bad;
  }
  g_unlink (path);
  g_free (path);
}

/* Bytes that are not UTF-8 in a string property are quoted as \xNN: a
 * GError message must be UTF-8 (Python's parse_warning raised on them). */
TEST_F (ElementTest, InvalidUtf8IsEscapedInTheWarning)
{
  for (const char *property : { "roi", "crf-file" }) {
    g_object_set (h_->element, property, "0.1,\xff\xfe,0.5,0.5", NULL);
    const std::string w = warnings_text ();
    EXPECT_NE (w.find (property), std::string::npos) << w;
    EXPECT_TRUE (g_utf8_validate (w.c_str (), -1, NULL)) << property << ": " << w;
    EXPECT_NE (w.find ("\\xFF\\xFE"), std::string::npos) << property << ": " << w;
  }
}

/* A crf-file that is a directory says so, not "empty file"; a FIFO is
 * refused without opening it (its open blocked until a writer came). */
TEST_F (ElementTest, CrfFileThatIsNotAFileSaysWhatItIs)
{
  gchar *dir = g_dir_make_tmp ("ae-crf-XXXXXX", NULL);
  ASSERT_TRUE (dir);
  g_object_set (h_->element, "crf-file", dir, NULL);
  std::string w = warnings_text ();
  EXPECT_NE (w.find ("is a directory"), std::string::npos) << w;

  gchar *fifo = g_build_filename (dir, "response.fifo", NULL);
  ASSERT_EQ (mkfifo (fifo, 0600), 0);
  std::atomic<bool> done {false};
  std::thread set ([&] {
    g_object_set (h_->element, "crf-file", fifo, NULL);
    done = true;
  });
  for (int i = 0; i < 200 && !done; i++)
    g_usleep (10000);
  const bool blocked = !done;
  if (blocked) {
    /* Let the blocked open return: a writer that leaves at once. */
    int fd = open (fifo, O_WRONLY | O_NONBLOCK);
    if (fd >= 0)
      close (fd);
  }
  set.join ();
  EXPECT_FALSE (blocked) << "set_property blocked for 2 s opening a FIFO";
  w = warnings_text ();
  EXPECT_NE (w.find ("is a FIFO"), std::string::npos) << w;
  g_unlink (fifo);
  g_rmdir (dir);
  g_free (fifo);
  g_free (dir);
}

TEST_F (ElementTest, InvertedLimitPairIsRejected)
{
  g_object_set (h_->element, "exposure-min", 100.0, "exposure-max", 5000.0, NULL);
  g_object_set (h_->element, "exposure-max", 50.0, NULL);
  gdouble max = 0;
  g_object_get (h_->element, "exposure-max", &max, NULL);
  EXPECT_DOUBLE_EQ (max, 5000.0);
  EXPECT_NE (warnings_text ().find ("exposure-max"), std::string::npos);

  g_object_set (h_->element, "gain-min", 30.0, NULL);   /* above gain-max 24 */
  gdouble gmin = 0;
  g_object_get (h_->element, "gain-min", &gmin, NULL);
  EXPECT_DOUBLE_EQ (gmin, 0.0);
  EXPECT_NE (warnings_text ().find ("gain"), std::string::npos);
}

TEST_F (ElementTest, ParametersAreValidated)
{
  GstStructure *good = gst_structure_from_string ("mean,damping=0.25,dead-band=0.02", NULL);
  g_object_set (h_->element, "parameters", good, NULL);
  GstStructure *got = nullptr;
  g_object_get (h_->element, "parameters", &got, NULL);
  ASSERT_NE (got, nullptr);
  EXPECT_TRUE (gst_structure_is_equal (got, good));
  gst_structure_free (got);
  EXPECT_EQ (warnings_text (), "");

  const char *bad[] = { "mean,damping=7.0", "mean,no-such-field=1", "mean,damping=(string)fast" };
  for (const char *b : bad) {
    GstStructure *s = gst_structure_from_string (b, NULL);
    ASSERT_NE (s, nullptr) << b;
    g_object_set (h_->element, "parameters", s, NULL);
    gst_structure_free (s);
    g_object_get (h_->element, "parameters", &got, NULL);
    EXPECT_TRUE (gst_structure_is_equal (got, good)) << b;
    gst_structure_free (got);
    std::string w = warnings_text ();
    EXPECT_NE (w.find ("parameters"), std::string::npos) << b;
  }
  /* The unknown field is named, with the known ones. */
  GstStructure *s = gst_structure_from_string ("mean,no-such-field=1", NULL);
  g_object_set (h_->element, "parameters", s, NULL);
  gst_structure_free (s);
  std::string w = warnings_text ();
  EXPECT_NE (w.find ("no-such-field"), std::string::npos);
  EXPECT_NE (w.find ("damping"), std::string::npos);
  gst_structure_free (good);
}

/* A switch takes true/false (typed or not) and, as before it was one, 0/1. */
TEST_F (ElementTest, SwitchParametersAreBooleans)
{
  const char *good[] = { "mean,fast-start=false", "mean,fast-start=true",
    "mean,fast-start=0", "mean,fast-start=1", "mean,fast-start=(boolean)false",
    "mean,fast-start=(string)false"
  };
  for (const char *g : good) {
    GstStructure *s = gst_structure_from_string (g, NULL);
    ASSERT_NE (s, nullptr) << g;
    g_object_set (h_->element, "parameters", s, NULL);
    GstStructure *got = nullptr;
    g_object_get (h_->element, "parameters", &got, NULL);
    ASSERT_NE (got, nullptr) << g;
    EXPECT_TRUE (gst_structure_is_equal (got, s)) << g;
    gst_structure_free (got);
    gst_structure_free (s);
    EXPECT_EQ (warnings_text (), "") << g;
  }

  GstStructure *kept = gst_structure_from_string ("mean,fast-start=false", NULL);
  g_object_set (h_->element, "parameters", kept, NULL);
  const char *bad[] = { "mean,fast-start=0.5", "mean,fast-start=2",
    "mean,fast-start=(string)maybe" };
  for (const char *b : bad) {
    GstStructure *s = gst_structure_from_string (b, NULL);
    ASSERT_NE (s, nullptr) << b;
    g_object_set (h_->element, "parameters", s, NULL);
    gst_structure_free (s);
    GstStructure *got = nullptr;
    g_object_get (h_->element, "parameters", &got, NULL);
    EXPECT_TRUE (gst_structure_is_equal (got, kept)) << b;
    gst_structure_free (got);
    std::string w = warnings_text ();
    EXPECT_NE (w.find ("fast-start"), std::string::npos) << b << ": " << w;
    EXPECT_NE (w.find ("boolean"), std::string::npos) << b << ": " << w;
  }
  gst_structure_free (kept);
}

TEST_F (ElementTest, UnsupportedCapsAreRefusedNamingTheFormats)
{
  gst_harness_set_src_caps_str (h_, "video/x-raw,format=YUY2,width=64,height=48,framerate=30/1");
  GstBuffer *b = gst_buffer_new_allocate (nullptr, 64 * 48 * 2, nullptr);
  EXPECT_EQ (gst_harness_push (h_, b), GST_FLOW_NOT_NEGOTIATED);
  std::string w = warnings_text ();
  EXPECT_NE (w.find ("GRAY8"), std::string::npos) << w;
  EXPECT_NE (w.find ("GRAY16_LE"), std::string::npos) << w;
  EXPECT_NE (w.find ("YUY2"), std::string::npos) << w;
}

TEST_F (ElementTest, ProbeBudgetDefaultRangeAndNaNRefused)
{
  gdouble budget = -1.0;
  g_object_get (h_->element, "probe-budget", &budget, NULL);
  EXPECT_DOUBLE_EQ (budget, 0.1);
  GParamSpecDouble *spec = G_PARAM_SPEC_DOUBLE (g_object_class_find_property (
          G_OBJECT_GET_CLASS (h_->element), "probe-budget"));
  EXPECT_EQ (spec->minimum, 0.0);
  EXPECT_EQ (spec->maximum, 1.0);
  EXPECT_TRUE (G_PARAM_SPEC (spec)->flags & GST_PARAM_MUTABLE_PLAYING);
  g_object_set (h_->element, "probe-budget", 0.25, NULL);
  g_object_set (h_->element, "probe-budget", NAN, NULL);
  g_object_get (h_->element, "probe-budget", &budget, NULL);
  EXPECT_DOUBLE_EQ (budget, 0.25) << "NaN must be refused, the old value kept";
}

TEST_F (ElementTest, MessagesCarryEveryField)
{
  g_object_set (h_->element, "algorithm", 8 /* off */ , NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  for (int i = 0; i < 3; i++) {
    ASSERT_EQ (gst_harness_push (h_, uniform_frame (51)), GST_FLOW_OK);
    gst_buffer_unref (gst_harness_pull (h_));
  }
  auto msgs = ae_messages ();
  ASSERT_EQ (msgs.size (), 3u);
  for (guint i = 0; i < msgs.size (); i++) {
    GstStructure *s = msgs[i];
    guint64 frame = 99, rt = 0, ns = 0;
    gdouble mean = -1, exposure = 0, gain = -1, focus = -1, metric = -1;
    EXPECT_TRUE (gst_structure_get_uint64 (s, "frame", &frame));
    EXPECT_EQ (frame, i);
    EXPECT_TRUE (gst_structure_get_uint64 (s, "running-time", &rt));
    EXPECT_EQ (rt, i * GST_SECOND / 30);
    EXPECT_TRUE (gst_structure_get_double (s, "mean", &mean));
    EXPECT_NEAR (mean, 51.0 / 255.0, 1e-9);
    EXPECT_TRUE (gst_structure_get_double (s, "exposure", &exposure));
    EXPECT_DOUBLE_EQ (exposure, 10000.0);
    EXPECT_TRUE (gst_structure_get_double (s, "gain", &gain));
    EXPECT_TRUE (gst_structure_get_double (s, "focus", &focus));
    EXPECT_TRUE (gst_structure_get_double (s, "metric", &metric));
    EXPECT_TRUE (gst_structure_get_uint64 (s, "process-time", &ns));
    EXPECT_GT (ns, 0u);
    EXPECT_STREQ (gst_structure_get_string (s, "algorithm"), "off");
    EXPECT_NE (gst_structure_get_string (s, "state"), nullptr);
    /* No meta and nothing requested yet: the delay is not measured. */
    guint delay = 99;
    EXPECT_TRUE (gst_structure_get_uint (s, "control-delay", &delay));
    EXPECT_EQ (delay, 0u);
    EXPECT_STREQ (gst_structure_get_string (s, "delay-source"), "measured");
    gboolean settled = TRUE;
    EXPECT_TRUE (gst_structure_get_boolean (s, "settled", &settled));
    EXPECT_FALSE (settled);  /* algorithm=off: no controller judges it */
    gdouble probe_share = -1.0;
    EXPECT_TRUE (gst_structure_get_double (s, "probe-share", &probe_share));
    EXPECT_EQ (probe_share, 0.0);
  }
  free_all (msgs);

  g_object_set (h_->element, "message-interval", 2u, NULL);
  for (int i = 0; i < 4; i++) {
    gst_harness_push (h_, uniform_frame (51));
    gst_buffer_unref (gst_harness_pull (h_));
  }
  msgs = ae_messages ();
  EXPECT_EQ (msgs.size (), 2u);  /* frames 4 and 6 */
  free_all (msgs);
}

/* Pushes one buffer of @caps filled by @fill and returns the metered mean. */
static double
mean_of_one_frame (const char *caps, gsize size, void (*fill) (guint8 *, gsize))
{
  GstHarness *h = gst_harness_new ("autoexposure");
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  g_object_set (h->element, "algorithm", 8 /* off */ , NULL);
  gst_harness_set_src_caps_str (h, caps);
  GstBuffer *b = gst_buffer_new_allocate (nullptr, size, nullptr);
  GstMapInfo map;
  gst_buffer_map (b, &map, GST_MAP_WRITE);
  fill (map.data, map.size);
  gst_buffer_unmap (b, &map);
  EXPECT_EQ (gst_harness_push (h, b), GST_FLOW_OK);
  gst_buffer_unref (gst_harness_pull (h));
  double mean = -1;
  while (GstMessage * m = gst_bus_pop (bus)) {
    const GstStructure *s = gst_message_get_structure (m);
    if (s && gst_structure_has_name (s, "autoexposure"))
      gst_structure_get_double (s, "mean", &mean);
    gst_message_unref (m);
  }
  gst_element_set_bus (h->element, NULL);
  gst_object_unref (bus);
  gst_harness_teardown (h);
  return mean;
}

TEST (ElementFormats, LumaOfEveryFormatFamily)
{
  /* I420 64×48: Y plane 3072 bytes of 100, chroma 2 × 768 of 255 that must
   * not be metered → 100/255. */
  EXPECT_NEAR (mean_of_one_frame ("video/x-raw,format=I420,width=64,height=48,framerate=30/1",
          64 * 48 * 3 / 2, [](guint8 * d, gsize n) {
            memset (d, 255, n);
            memset (d, 100, 64 * 48);
          }), 100.0 / 255.0, 1e-9);
  /* NV12: the same layout rule for the Y plane. */
  EXPECT_NEAR (mean_of_one_frame ("video/x-raw,format=NV12,width=64,height=48,framerate=30/1",
          64 * 48 * 3 / 2, [](guint8 * d, gsize n) {
            memset (d, 255, n);
            memset (d, 100, 64 * 48);
          }), 100.0 / 255.0, 1e-9);
  /* Bayer rggb 64×48: rows alternate 40 (R G R G) and 200 (G B G B) → each
   * 2×2 cell averages 120. */
  EXPECT_NEAR (mean_of_one_frame ("video/x-bayer,format=rggb,width=64,height=48,framerate=30/1",
          64 * 48, [](guint8 * d, gsize n) {
            for (gsize i = 0; i < n; i++)
              d[i] = ((i / 64) % 2) ? 200 : 40;
          }), 120.0 / 255.0, 1e-9);
  /* BGRx: B=0 G=255 R=0 → (150·255 + 128) >> 8 = 149. */
  EXPECT_NEAR (mean_of_one_frame ("video/x-raw,format=BGRx,width=64,height=48,framerate=30/1",
          64 * 48 * 4, [](guint8 * d, gsize n) {
            for (gsize i = 0; i < n; i += 4) {
              d[i] = 0;
              d[i + 1] = 255;
              d[i + 2] = 0;
              d[i + 3] = 77;
            }
          }), 149.0 / 255.0, 1e-9);
  /* GRAY16_LE without a meta or bit-depth: all 16 bits; 32768 → 32768/65535. */
  EXPECT_NEAR (mean_of_one_frame ("video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1",
          64 * 48 * 2, [](guint8 * d, gsize n) {
            for (gsize i = 0; i < n; i += 2) {
              d[i] = 0x00;
              d[i + 1] = 0x80;
            }
          }), 32768.0 / 65535.0, 1e-9);
}

TEST_F (ElementTest, EveryOutputBufferHasTheSettingsMeta)
{
  g_object_set (h_->element, "algorithm", 8 /* off */ , "exposure", 2500.0, "gain", 3.0, NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  gst_harness_push (h_, uniform_frame (10));
  GstBuffer *out = gst_harness_pull (h_);
  GstAeFrameSettingsMeta *m = gst_buffer_get_ae_frame_settings_meta (out);
  ASSERT_NE (m, nullptr);
  EXPECT_DOUBLE_EQ (m->exposure_us, 2500.0);
  EXPECT_DOUBLE_EQ (m->gain_db, 3.0);
  EXPECT_FALSE (m->flags & GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
  /* Pixels untouched. */
  GstMapInfo map;
  gst_buffer_map (out, &map, GST_MAP_READ);
  EXPECT_EQ (map.data[0], 10);
  EXPECT_EQ (map.data[kWidth * kHeight - 1], 10);
  gst_buffer_unmap (out, &map);
  gst_buffer_unref (out);
}

/* Every algorithm is implemented: particle-filter and sweep start like the others. */
TEST_F (ElementTest, FocusDrivingAlgorithmsStart)
{
  for (const char *name : {"particle-filter", "sweep"}) {
    GstElement *e = gst_element_factory_make ("autoexposure", NULL);
    ASSERT_NE (e, nullptr);
    gst_util_set_object_arg (G_OBJECT (e), "algorithm", name);
    GstBus *bus = gst_bus_new ();
    gst_element_set_bus (e, bus);
    EXPECT_NE (gst_element_set_state (e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE) << name;
    EXPECT_EQ (gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR), nullptr) << name;
    gst_element_set_state (e, GST_STATE_NULL);
    gst_element_set_bus (e, NULL);
    gst_object_unref (bus);
    gst_object_unref (e);
  }
}

TEST_F (ElementTest, ProbeFramesAndAutofocusDefaults)
{
  gint probe_frames = -1, autofocus = -1;
  g_object_get (h_->element, "probe-frames", &probe_frames, "autofocus", &autofocus, NULL);
  GEnumClass *pk = G_ENUM_CLASS (g_type_class_ref (G_PARAM_SPEC_VALUE_TYPE (
              g_object_class_find_property (G_OBJECT_GET_CLASS (h_->element), "probe-frames"))));
  EXPECT_STREQ (g_enum_get_value (pk, probe_frames)->value_nick, "mark");
  g_type_class_unref (pk);
  GEnumClass *ak = G_ENUM_CLASS (g_type_class_ref (G_PARAM_SPEC_VALUE_TYPE (
              g_object_class_find_property (G_OBJECT_GET_CLASS (h_->element), "autofocus"))));
  EXPECT_STREQ (g_enum_get_value (ak, autofocus)->value_nick, "none");
  g_type_class_unref (ak);
  /* The contrast AF's tunables are accepted next to the inner algorithm's. */
  gst_util_set_object_arg (G_OBJECT (h_->element), "autofocus", "contrast");
  gst_util_set_object_arg (G_OBJECT (h_->element), "parameters",
      "p,damping=0.5,af-min-step=0.02");
  GstStructure *params = nullptr;
  g_object_get (h_->element, "parameters", &params, NULL);
  ASSERT_NE (params, nullptr) << "rejected: " << warnings_text ();
  EXPECT_TRUE (gst_structure_has_field (params, "af-min-step"));
  gst_structure_free (params);
}

TEST_F (ElementTest, SourceWithoutExposureWarnsOnceAndPassesThrough)
{
  /* The harness' upstream has no exposure property, and nothing is set. */
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  for (int i = 0; i < 5; i++) {
    ASSERT_EQ (gst_harness_push (h_, uniform_frame (5)), GST_FLOW_OK);
    gst_buffer_unref (gst_harness_pull (h_));
  }
  auto w = pop (GST_MESSAGE_WARNING);
  EXPECT_EQ (w.size (), 1u);
  unref_all (w);
  auto msgs = ae_messages ();
  EXPECT_EQ (msgs.size (), 5u);
  free_all (msgs);
}

TEST_F (ElementTest, TruncatedBufferDoesNotCrash)
{
  g_object_set (h_->element, "algorithm", 8 /* off */ , NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  GstBuffer *small = gst_buffer_new_allocate (nullptr, 100, nullptr);
  EXPECT_EQ (gst_harness_push (h_, small), GST_FLOW_OK);
  gst_buffer_unref (gst_harness_pull (h_));
  ASSERT_EQ (gst_harness_push (h_, uniform_frame (5)), GST_FLOW_OK);
  gst_buffer_unref (gst_harness_pull (h_));
}

/* The camera's fields, read under its lock: the worker writes them. */
static gint
cam_exposure (TestCamera * cam)
{
  GST_OBJECT_LOCK (cam);
  gint v = cam->exposure_us;
  GST_OBJECT_UNLOCK (cam);
  return v;
}

static gboolean
cam_auto (TestCamera * cam)
{
  GST_OBJECT_LOCK (cam);
  gboolean v = cam->exposure_auto;
  GST_OBJECT_UNLOCK (cam);
  return v;
}

static guint
cam_writes (TestCamera * cam)
{
  GST_OBJECT_LOCK (cam);
  guint v = cam->writes;
  GST_OBJECT_UNLOCK (cam);
  return v;
}

/* Waits (bounded) until the worker has written @want to the camera. */
static gboolean
wait_for_exposure (TestCamera * cam, gint want)
{
  for (int i = 0; i < 500; i++) {
    GST_OBJECT_LOCK (cam);
    gint now = cam->exposure_us;
    GST_OBJECT_UNLOCK (cam);
    if (now == want)
      return TRUE;
    g_usleep (1000);
  }
  return FALSE;
}

TEST_F (ElementTest, DrivesABoundCameraObjectToTheTarget)
{
  TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
  gst_object_ref_sink (cam);
  g_object_set (h_->element, "source", cam, "control-delay", 1u, NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);

  double mean = 0;
  int converged_at = -1;
  for (int i = 0; i < 40; i++) {
    GST_OBJECT_LOCK (cam);
    const double e = cam->exposure_us, g = cam->gain_db;
    GST_OBJECT_UNLOCK (cam);
    ASSERT_EQ (gst_harness_push (h_, camera_frame (e, g)), GST_FLOW_OK);
    gst_buffer_unref (gst_harness_pull (h_));
    auto msgs = ae_messages ();
    ASSERT_EQ (msgs.size (), 1u);
    gdouble req = 0, taken = 0;
    gst_structure_get_double (msgs[0], "mean", &mean);
    gst_structure_get_double (msgs[0], "exposure", &taken);
    gst_structure_get_double (msgs[0], "requested-exposure", &req);
    free_all (msgs);
    if (converged_at < 0 && std::fabs (mean / 0.4 - 1) < 0.05)
      converged_at = i;
    /* Until the worker has read the camera nothing is requested. */
    if (req != taken) {
      ASSERT_TRUE (wait_for_exposure (cam, (gint) std::lround (req))) << "frame " << i;
    }
    if (i == 0) {
      /* The worker prepares the camera after the first frame. */
      for (int k = 0; k < 500 && cam_auto (cam); k++)
        g_usleep (1000);
      g_usleep (20000);
    }
  }
  EXPECT_GE (converged_at, 0);
  EXPECT_LE (converged_at, 15);
  EXPECT_NEAR (mean, 0.4, 0.02);
  EXPECT_FALSE (cam_auto (cam));  /* the camera's own AE was turned off */
  EXPECT_GT (cam_writes (cam), 1u);
  EXPECT_NEAR (cam_exposure (cam), 16000, 800);
  gst_object_unref (cam);
}

/* A GstController drives `target` over stream time (0.2, then 0.6 from
 * 2 s): each buffer sees the controlled value, and the loop, with every
 * other property at its default, brings the linear camera's mean to it. */
TEST_F (ElementTest, TargetFollowsAGstController)
{
  GParamSpec *p = g_object_class_find_property (G_OBJECT_GET_CLASS (h_->element), "target");
  ASSERT_TRUE (p->flags & GST_PARAM_CONTROLLABLE);
  TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
  gst_object_ref_sink (cam);
  g_object_set (h_->element, "source", cam, NULL);
  GstControlSource *cs = gst_interpolation_control_source_new ();
  g_object_set (cs, "mode", GST_INTERPOLATION_MODE_NONE, NULL);
  GstTimedValueControlSource *tv = GST_TIMED_VALUE_CONTROL_SOURCE (cs);
  gst_timed_value_control_source_set (tv, 0, 0.2);
  gst_timed_value_control_source_set (tv, 2 * GST_SECOND, 0.6);
  ASSERT_TRUE (gst_object_add_control_binding (GST_OBJECT (h_->element),
          gst_direct_control_binding_new_absolute (GST_OBJECT (h_->element), "target", cs)));
  gst_object_unref (cs);
  gst_harness_set_src_caps_str (h_, kGray8Caps);

  double last_means[2][5] = {};
  for (int i = 0; i < 120; i++) {
    const int phase = i < 60 ? 0 : 1;  /* frame 60 is at 2 s */
    GST_OBJECT_LOCK (cam);
    const double e = cam->exposure_us, g = cam->gain_db;
    GST_OBJECT_UNLOCK (cam);
    ASSERT_EQ (gst_harness_push (h_, camera_frame (e, g)), GST_FLOW_OK);
    gst_buffer_unref (gst_harness_pull (h_));
    double target = 0;
    g_object_get (h_->element, "target", &target, NULL);
    ASSERT_DOUBLE_EQ (target, phase ? 0.6 : 0.2) << "frame " << i;
    auto msgs = ae_messages ();
    ASSERT_EQ (msgs.size (), 1u);
    double mean = 0;
    gst_structure_get_double (msgs[0], "mean", &mean);
    free_all (msgs);
    const int k = i % 60;
    if (k >= 55)
      last_means[phase][k - 55] = mean;
    g_usleep (3000);  /* the worker writes */
  }
  for (int phase = 0; phase < 2; phase++)
    for (double m : last_means[phase])
      EXPECT_NEAR (m, phase ? 0.6 : 0.2, 0.03) << "phase " << phase;
  gst_object_unref (cam);
}

TEST_F (ElementTest, SourceMetaWinsOverTheRequestHistory)
{
  TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
  gst_object_ref_sink (cam);
  g_object_set (h_->element, "source", cam, "control-delay", 5u, NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  /* The frame says it was taken at 4000 µs: the element must report that. */
  GstBuffer *b = camera_frame (4000, 0);
  gst_buffer_add_ae_frame_settings_meta (b, 4000.0, 0.0, 0.0,
      GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
  gst_harness_push (h_, b);
  gst_buffer_unref (gst_harness_pull (h_));
  g_usleep (20000);
  b = camera_frame (4000, 0);
  gst_buffer_add_ae_frame_settings_meta (b, 4000.0, 0.0, 0.0,
      GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
  gst_harness_push (h_, b);
  gst_buffer_unref (gst_harness_pull (h_));
  auto msgs = ae_messages ();
  ASSERT_EQ (msgs.size (), 2u);
  gdouble exposure = 0, req = 0;
  gst_structure_get_double (msgs[1], "exposure", &exposure);
  gst_structure_get_double (msgs[1], "requested-exposure", &req);
  EXPECT_DOUBLE_EQ (exposure, 4000.0);
  /* mean 0.1 at 4000 µs on a linear camera: 4× more light reaches 0.4. */
  EXPECT_NEAR (req, 16000.0, 16000.0 * 0.03);
  free_all (msgs);
  gst_object_unref (cam);
}

TEST_F (ElementTest, ABlockingCameraNeverStallsTheStreamingThread)
{
  /* Every write to this camera blocks for 200 ms, as aravissrc's does while
   * it waits for a frame: pushing frames must not wait for it. */
  TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
  gst_object_ref_sink (cam);
  cam->write_delay_ms = 200;
  g_object_set (h_->element, "source", cam, NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  const gint64 t0 = g_get_monotonic_time ();
  for (int i = 0; i < 20; i++) {
    ASSERT_EQ (gst_harness_push (h_, uniform_frame ((guint8) (i * 10))), GST_FLOW_OK);
    gst_buffer_unref (gst_harness_pull (h_));
    g_usleep (2000);
  }
  const gint64 elapsed_us = g_get_monotonic_time () - t0;
  EXPECT_LT (elapsed_us, 150000) << "the streaming thread waited for the camera";
  /* The worker did get through, with the latest value. */
  for (int k = 0; k < 2000 && cam_writes (cam) == 0; k++)
    g_usleep (1000);
  EXPECT_GT (cam_writes (cam), 0u);
  gst_harness_teardown (h_);  /* joins the worker: must not hang */
  h_ = gst_harness_new ("autoexposure");
  gst_element_set_bus (h_->element, bus_);
  gst_object_unref (cam);
}

TEST_F (ElementTest, DrivesAChildOfAChildProxy)
{
  /* pylonsrc-style: the exposure lives on a child ("cam::exposure"). */
  GstElement *bin = gst_bin_new ("camera-bin");
  TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, "name", "cam", NULL));
  gst_bin_add (GST_BIN (bin), GST_ELEMENT (cam));
  gst_object_ref_sink (bin);
  g_object_set (h_->element, "source", bin, "exposure-property", "cam::exposure",
      "gain-property", "", NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  gst_harness_push (h_, uniform_frame (0));
  gst_buffer_unref (gst_harness_pull (h_));
  for (int k = 0; k < 500 && cam_auto (cam); k++)
    g_usleep (1000);
  g_usleep (20000);
  /* A black frame steps up by max-step (4): 1000 → 4000 µs. */
  gst_harness_push (h_, uniform_frame (0));
  gst_buffer_unref (gst_harness_pull (h_));
  EXPECT_TRUE (wait_for_exposure (cam, 4000));
  EXPECT_FALSE (cam_auto (cam));  /* turned off on the child */
  gst_object_unref (bin);
}

TEST_F (ElementTest, DrivesV4l2srcThroughExtraControls)
{
  GstElement *v4l2 = GST_ELEMENT (g_object_new (fake_v4l2src_get_type (), NULL));
  gst_object_ref_sink (v4l2);
  GstStructure *user = gst_structure_from_string ("controls,brightness=7", NULL);
  g_object_set (v4l2, "extra-controls", user, NULL);
  gst_structure_free (user);
  g_object_set (h_->element, "source", v4l2, "exposure", 3000.0, NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  gst_harness_push (h_, uniform_frame (0));
  gst_buffer_unref (gst_harness_pull (h_));
  g_usleep (30000);
  /* Black frame at the 3000 µs start: ×4 → 12000 µs = 120 units of 100 µs;
   * manual exposure mode set, the user's own control kept. The pushed
   * frames stay black whatever the exposure, so the loop takes each request
   * as there only after waiting for it (8 frames): a frame at a time until
   * the first request is seen, before a second (×4 again) could follow. */
  gint exposure = 0;
  for (int frame = 0; frame < 24 && exposure != 120; frame++) {
    gst_harness_push (h_, uniform_frame (0));
    gst_buffer_unref (gst_harness_pull (h_));
    for (int k = 0; k < 50 && exposure != 120; k++) {
      exposure = fake_v4l2src_control (v4l2, "exposure_time_absolute");
      g_usleep (1000);
    }
  }
  EXPECT_EQ (exposure, 120);
  EXPECT_EQ (fake_v4l2src_control (v4l2, "auto_exposure"), 1);
  EXPECT_EQ (fake_v4l2src_control (v4l2, "brightness"), 7);
  gst_object_unref (v4l2);
}

/* Gain and focus on v4l2src are V4L2 controls too (gain-property's
 * default "gain", focus-property=focus_absolute), in the controls' own
 * units (gain-units=auto is raw there), with their auto modes set to
 * manual while driven and put back on stop: without an open device, as the
 * user's extra-controls had them, else on. */
TEST_F (ElementTest, V4l2GainAndFocusAreControlsAndPutBack)
{
  GstElement *v4l2 = GST_ELEMENT (g_object_new (fake_v4l2src_get_type (), NULL));
  gst_object_ref_sink (v4l2);
  GstStructure *user = gst_structure_from_string ("controls,brightness=7,gain=2", NULL);
  g_object_set (v4l2, "extra-controls", user, NULL);
  gst_structure_free (user);
  g_object_set (h_->element, "source", v4l2, "algorithm", 8 /* off */, "exposure", 3000.0,
      "gain", 6.0, "focus", 40.0, "focus-property", "focus_absolute", NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  auto control = [&](const char *name) { return fake_v4l2src_control (v4l2, name); };
  for (int frame = 0; frame < 10 && control ("focus_absolute") != 40; frame++) {
    gst_harness_push (h_, uniform_frame (100));
    gst_buffer_unref (gst_harness_pull (h_));
    for (int k = 0; k < 50 && control ("focus_absolute") != 40; k++)
      g_usleep (1000);
  }
  EXPECT_EQ (control ("exposure_time_absolute"), 30);
  EXPECT_EQ (control ("gain"), 6);  /* raw: the number as it is */
  EXPECT_EQ (control ("focus_absolute"), 40);
  EXPECT_EQ (control ("auto_exposure"), 1);
  EXPECT_EQ (control ("gain_automatic"), 0);
  EXPECT_EQ (control ("focus_automatic_continuous"), 0);
  EXPECT_EQ (control ("brightness"), 7);

  gst_element_set_state (h_->element, GST_STATE_NULL);
  EXPECT_EQ (control ("auto_exposure"), 3);
  EXPECT_EQ (control ("gain_automatic"), 1);
  EXPECT_EQ (control ("focus_automatic_continuous"), 1);
  EXPECT_EQ (control ("gain"), 2) << "the user's gain, put back (restore-on-stop)";
  EXPECT_EQ (control ("brightness"), 7);
  gst_object_unref (v4l2);
}

/* gain-units=linear: the source's gain is a factor, 10^(dB/20); its range
 * is read back in dB. Next to it the default (auto: dB for this source). */
TEST_F (ElementTest, GainUnitsLinearWritesTheFactor)
{
  for (const bool linear : { false, true }) {
    SCOPED_TRACE (linear ? "gain-units=linear" : "default");
    TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
    gst_object_ref_sink (cam);
    GstElement *ae = gst_element_factory_make ("autoexposure", NULL);
    GstHarness *h = gst_harness_new_with_element (ae, "sink", "src");
    g_object_set (ae, "source", cam, "algorithm", 8 /* off */, "gain", 6.0206, NULL);
    if (linear)
      gst_util_set_object_arg (G_OBJECT (ae), "gain-units", "linear");
    gst_harness_set_src_caps_str (h, kGray8Caps);
    for (int i = 0; i < 3; i++) {
      gst_harness_push (h, uniform_frame (100));
      gst_buffer_unref (gst_harness_pull (h));
      g_usleep (20000);
    }
    GST_OBJECT_LOCK (cam);
    const float gain = cam->gain_db;
    GST_OBJECT_UNLOCK (cam);
    EXPECT_NEAR (gain, linear ? 2.0 : 6.0206, 1e-3);
    gst_harness_teardown (h);
    gst_object_unref (cam);
  }
}

TEST_F (ElementTest, ManualSettingsReachTheCameraWithAlgorithmOff)
{
  TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
  gst_object_ref_sink (cam);
  g_object_set (h_->element, "algorithm", 8 /* off */ , "source", cam, "exposure", 2500.0,
      NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  /* The first frame finds the camera, the next one after it is prepared
   * writes the start value. */
  gst_harness_push (h_, uniform_frame (0));
  gst_buffer_unref (gst_harness_pull (h_));
  for (int k = 0; k < 500 && cam_auto (cam); k++)
    g_usleep (1000);
  g_usleep (20000);
  gst_harness_push (h_, uniform_frame (0));
  gst_buffer_unref (gst_harness_pull (h_));
  EXPECT_TRUE (wait_for_exposure (cam, 2500));
  /* Later manual changes go straight through the binding. */
  g_object_set (h_->element, "exposure", 700.0, NULL);
  EXPECT_TRUE (wait_for_exposure (cam, 700));
  /* Nothing else moves it: black frames do not raise it. */
  for (int i = 0; i < 5; i++) {
    gst_harness_push (h_, uniform_frame (0));
    gst_buffer_unref (gst_harness_pull (h_));
  }
  g_usleep (20000);
  EXPECT_EQ (cam_exposure (cam), 700);
  gst_object_unref (cam);
}

TEST_F (ElementTest, PropertiesAndUpstreamEventsFromOtherThreadsWhileStreaming)
{
  /* An application retunes the element and a downstream element sends
   * events upstream, each from its own thread, while frames flow and the
   * worker drives the camera: nothing may crash, stall or race (this test
   * also runs under ThreadSanitizer). */
  TestCamera *cam = TEST_CAMERA (g_object_new (TEST_TYPE_CAMERA, NULL));
  gst_object_ref_sink (cam);
  g_object_set (h_->element, "source", cam, "control-delay", 1u, NULL);
  gst_harness_set_src_caps_str (h_, kGray8Caps);
  std::atomic<bool> stop{ false };
  std::atomic<int> rounds{ 0 }, events{ 0 };

  std::thread tuner ([&] {
    for (int i = 0; !stop; i++) {
      g_object_set (h_->element, "target", 0.3 + 0.01 * (i % 20),
          "message-interval", (guint) (1 + i % 3), "roi", (i % 2) ? "0.25,0.25,0.5,0.5" : "",
          "exposure-max", 20000.0 + 1000.0 * (i % 7), "metering", i % 2,
          "control-delay", (guint) (1 + i % 3), NULL);
      if (i % 10 == 0) {
        GstStructure *p = gst_structure_new ("mean", "damping", G_TYPE_DOUBLE,
            0.3 + 0.05 * (i % 5), NULL);
        g_object_set (h_->element, "parameters", p, NULL);
        gst_structure_free (p);
      }
      if (i % 25 == 0)
        g_object_set (h_->element, "crf-file", (i % 50) ? "builtin:gamma" : "builtin:linear",
            NULL);
      if (i % 40 == 0)
        g_object_set (h_->element, "algorithm", (i % 80) ? 8 /* off */ : 0 /* mean */, NULL);
      gdouble target = 0, exposure = 0;
      gchar *roi = nullptr;
      GstStructure *params = nullptr;
      g_object_get (h_->element, "target", &target, "exposure", &exposure, "roi", &roi,
          "parameters", &params, NULL);
      g_free (roi);
      if (params)
        gst_structure_free (params);
      rounds++;
      g_usleep (100);
    }
  });
  std::thread upstream ([&] {
    while (!stop) {
      gst_harness_push_upstream_event (h_, gst_event_new_custom (GST_EVENT_CUSTOM_UPSTREAM,
              gst_structure_new_empty ("ae-test-upstream")));
      events++;
      g_usleep (200);
    }
  });

  int pushed = 0;
  for (int i = 0; i < 300; i++) {
    GST_OBJECT_LOCK (cam);
    const double e = cam->exposure_us, g = cam->gain_db;
    GST_OBJECT_UNLOCK (cam);
    if (gst_harness_push (h_, camera_frame (e, g)) != GST_FLOW_OK)
      break;
    gst_buffer_unref (gst_harness_pull (h_));
    pushed++;
    g_usleep (100);
  }
  stop = true;
  tuner.join ();
  upstream.join ();
  EXPECT_EQ (pushed, 300);
  EXPECT_GT (rounds.load (), 0);
  EXPECT_GT (events.load (), 0);
  EXPECT_GT (cam_writes (cam), 0u);
  auto msgs = ae_messages ();
  EXPECT_GT (msgs.size (), 50u);
  free_all (msgs);
  gst_object_unref (cam);
}

TEST (ElementWarnings, RejectedBeforeThereIsABusArePostedAtStart)
{
  /* As gst-launch does: properties first, bus later. */
  GstElement *e = gst_element_factory_make ("autoexposure", NULL);
  ASSERT_NE (e, nullptr);
  gst_object_ref_sink (e);
  g_object_set (e, "roi", "0.5,0.5,0.9,0.9", NULL);
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (e, bus);
  EXPECT_EQ (gst_bus_pop_filtered (bus, GST_MESSAGE_WARNING), nullptr);
  gst_element_set_state (e, GST_STATE_PAUSED);
  GstMessage *m = gst_bus_pop_filtered (bus, GST_MESSAGE_WARNING);
  ASSERT_NE (m, nullptr);
  GError *err = nullptr;
  gst_message_parse_warning (m, &err, NULL);
  EXPECT_NE (std::string (err->message).find ("roi"), std::string::npos) << err->message;
  g_error_free (err);
  gst_message_unref (m);
  gst_element_set_state (e, GST_STATE_NULL);
  gst_element_set_bus (e, NULL);
  gst_object_unref (bus);
  gst_object_unref (e);
}

}  // namespace

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
