/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The camera's side of starting and stopping (GstHarness, TestCamera): a
 * camera whose write never returns must not hold the pipeline's shutdown;
 * a camera found by 'source-name' that is removed and replaced is let go
 * and the new one driven; the camera is left as it was found (auto modes,
 * and with restore-on-stop its settings); 'source-name' naming the element
 * itself says so on the bus.
 */
#include <cmath>
#include <cstdio>
#include <string>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include "test_camera_object.h"

namespace {

constexpr const char *kCaps = "video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1";

GstBuffer *
black_frame ()
{
  GstBuffer *b = gst_buffer_new_allocate (nullptr, 64 * 48, nullptr);
  gst_buffer_memset (b, 0, 0, 64 * 48);
  return b;
}

TestCamera *
new_camera (const char *name = nullptr)
{
  return TEST_CAMERA (gst_object_ref_sink (g_object_new (TEST_TYPE_CAMERA, "name", name,
              NULL)));
}

template <typename T> T
read_locked (TestCamera * cam, T TestCamera::*field)
{
  GST_OBJECT_LOCK (cam);
  const T v = cam->*field;
  GST_OBJECT_UNLOCK (cam);
  return v;
}

/* Waits up to @ms for @pred. */
template <typename P> bool
wait_until (P pred, int ms = 2000)
{
  for (int i = 0; i < ms; i++) {
    if (pred ())
      return true;
    g_usleep (1000);
  }
  return pred ();
}

void
clear_flag (gpointer flag, GObject *)
{
  g_atomic_int_set (static_cast<gint *> (flag), 0);
}

/* The warnings posted on @bus so far. */
std::string
warnings (GstBus * bus)
{
  std::string out;
  while (GstMessage * m = gst_bus_pop_filtered (bus, GST_MESSAGE_WARNING)) {
    GError *err = nullptr;
    gst_message_parse_warning (m, &err, nullptr);
    out += std::string (err->message) + "\n";
    g_error_free (err);
    gst_message_unref (m);
  }
  return out;
}

/* autoexposure in a harness, its bus kept; optionally inside @bin. */
struct Element {
  explicit Element (GstElement * bin = nullptr)
  {
    GstElement *ae = GST_ELEMENT (gst_object_ref_sink (gst_element_factory_make ("autoexposure",
                "ae")));
    if (bin)
      gst_bin_add (GST_BIN (bin), ae);
    h = gst_harness_new_with_element (ae, "sink", "src");
    gst_object_unref (ae);
    bus = gst_bus_new ();
    gst_element_set_bus (h->element, bus);
    gst_harness_set_src_caps_str (h, kCaps);
  }
  ~Element ()
  {
    /* Messages naming the element, left on the bus it holds, would keep
     * both alive. */
    gst_bus_set_flushing (bus, TRUE);
    if (h)
      gst_harness_teardown (h);
    gst_object_unref (bus);
  }
  void push (int n = 1)
  {
    for (int i = 0; i < n; i++) {
      ASSERT_EQ (gst_harness_push (h, black_frame ()), GST_FLOW_OK);
      gst_buffer_unref (gst_harness_pull (h));
      g_usleep (2000);
    }
  }
  GstHarness *h = nullptr;
  GstBus *bus = nullptr;
};

}  // namespace

/* A write that does not come back (a GigE camera unplugged mid-write, or a
 * write that blocks for 20 s): PLAYING→NULL within a second, the stuck
 * writer reported and left behind; once the camera answers it writes
 * nothing more and lets go of the element and the camera. */
TEST (CameraLifecycle, AStuckWriteDoesNotHoldTheShutdown)
{
  TestCamera *cam = new_camera ();
  Element e;
  g_object_set (e.h->element, "source", cam, NULL);
  GST_OBJECT_LOCK (cam);
  cam->block_writes = TRUE;
  GST_OBJECT_UNLOCK (cam);
  /* Black frames: the loop asks for more light, and that write blocks. */
  for (int i = 0; i < 40 && read_locked (cam, &TestCamera::blocked) == 0; i++)
    e.push ();
  ASSERT_EQ (read_locked (cam, &TestCamera::blocked), 1u) << "no write reached the camera";

  GstElement *ae = GST_ELEMENT (gst_object_ref (e.h->element));
  const gint64 t0 = g_get_monotonic_time ();
  gst_element_set_state (ae, GST_STATE_NULL);
  const double stop_s = (g_get_monotonic_time () - t0) / 1e6;
  std::printf ("[stuck write] PLAYING -> NULL in %.3f s with the write still blocked\n",
      stop_s);
  EXPECT_LT (stop_s, 1.0) << "the shutdown waited for the camera";
  const std::string w = warnings (e.bus);
  EXPECT_NE (w.find ("did not answer"), std::string::npos) << "not reported: " << w;

  /* The element, stopped, is alive only through the stuck writer (and the
   * messages on the bus, which name it). */
  gst_bus_set_flushing (e.bus, TRUE);
  gint alive = 1;  /* cleared by whichever thread finalizes the element */
  g_object_weak_ref (G_OBJECT (ae), clear_flag, &alive);
  gst_harness_teardown (e.h);
  e.h = nullptr;
  gst_object_unref (ae);
  EXPECT_EQ (g_atomic_int_get (&alive), 1) << "the element went away under its own writer";
  const guint writes = read_locked (cam, &TestCamera::writes);
  test_camera_release_writes (cam);
  EXPECT_TRUE (wait_until ([&] { return g_atomic_int_get (&alive) == 0; }))
      << "the abandoned writer never let go of the element";
  g_usleep (50000);
  EXPECT_EQ (read_locked (cam, &TestCamera::writes), writes + 1)
      << "the abandoned writer went on writing";
  EXPECT_TRUE (wait_until ([&] { return GST_OBJECT_REFCOUNT_VALUE (cam) == 1; }))
      << "references to the camera left: " << GST_OBJECT_REFCOUNT_VALUE (cam) - 1;
  if (g_atomic_int_get (&alive))  /* failed: its weak ref must not outlive `alive` */
    g_object_weak_unref (G_OBJECT (ae), clear_flag, &alive);
  gst_object_unref (cam);
}

/* The same element started again while the old writer is still stuck in
 * the first camera: the new camera is driven, the stuck one gets nothing
 * more when it comes back. */
TEST (CameraLifecycle, RestartWhileTheOldWriteIsStuck)
{
  TestCamera *stuck = new_camera ();
  TestCamera *fresh = new_camera ();
  Element e;
  g_object_set (e.h->element, "source", stuck, NULL);
  GST_OBJECT_LOCK (stuck);
  stuck->block_writes = TRUE;
  GST_OBJECT_UNLOCK (stuck);
  for (int i = 0; i < 40 && read_locked (stuck, &TestCamera::blocked) == 0; i++)
    e.push ();
  ASSERT_EQ (read_locked (stuck, &TestCamera::blocked), 1u);
  const gint64 t0 = g_get_monotonic_time ();
  gst_element_set_state (e.h->element, GST_STATE_NULL);
  EXPECT_LT ((g_get_monotonic_time () - t0) / 1e6, 1.0);

  g_object_set (e.h->element, "source", fresh, NULL);
  gst_element_set_state (e.h->element, GST_STATE_PLAYING);
  gst_harness_set_src_caps_str (e.h, kCaps);
  e.push (3);
  EXPECT_TRUE (wait_until ([&] { return !read_locked (fresh, &TestCamera::exposure_auto); }));
  e.push (3);
  EXPECT_TRUE (wait_until ([&] { return read_locked (fresh, &TestCamera::writes) > 0; }))
      << "the new camera is not driven";
  const guint stuck_writes = read_locked (stuck, &TestCamera::writes);
  test_camera_release_writes (stuck);
  e.push (10);
  g_usleep (50000);
  EXPECT_EQ (read_locked (stuck, &TestCamera::writes), stuck_writes + 1)
      << "the old writer wrote again once its camera came back";
  gst_object_unref (stuck);
  gst_object_unref (fresh);
}

/* source-name=cam: the camera removed while PLAYING is let go (and put
 * back as found); a new element named cam is driven. Before, the removed
 * camera kept being driven and referenced, and the new one never was. */
TEST (CameraLifecycle, ACameraReplacedUnderItsNameIsFollowed)
{
  GstElement *bin = GST_ELEMENT (gst_object_ref_sink (gst_bin_new ("pipe")));
  TestCamera *old_cam = new_camera ("cam");
  gst_bin_add (GST_BIN (bin), GST_ELEMENT (old_cam));
  Element e (bin);
  g_object_set (e.h->element, "source-name", "cam", NULL);
  e.push (3);
  ASSERT_TRUE (wait_until ([&] { return !read_locked (old_cam, &TestCamera::exposure_auto); }));
  e.push (6);
  ASSERT_TRUE (wait_until ([&] { return read_locked (old_cam, &TestCamera::writes) > 0; }));
  ASSERT_NE (read_locked (old_cam, &TestCamera::exposure_us), 1000);

  gst_bin_remove (GST_BIN (bin), GST_ELEMENT (old_cam));
  e.push (3);
  const std::string w = warnings (e.bus);
  EXPECT_NE (w.find ("No element named 'cam'"), std::string::npos) << w;
  /* Let go, and left as found. */
  EXPECT_TRUE (wait_until ([&] { return GST_OBJECT_REFCOUNT_VALUE (old_cam) == 1; }))
      << "references to the removed camera left: " << GST_OBJECT_REFCOUNT_VALUE (old_cam) - 1;
  EXPECT_EQ (read_locked (old_cam, &TestCamera::exposure_us), 1000);
  EXPECT_TRUE (read_locked (old_cam, &TestCamera::exposure_auto));
  const guint old_writes = read_locked (old_cam, &TestCamera::writes);
  e.push (5);
  EXPECT_EQ (warnings (e.bus), "") << "the missing camera is reported once";

  TestCamera *new_cam = new_camera ("cam");
  gst_bin_add (GST_BIN (bin), GST_ELEMENT (new_cam));
  e.push (3);
  EXPECT_TRUE (wait_until ([&] { return !read_locked (new_cam, &TestCamera::exposure_auto); }));
  e.push (6);
  EXPECT_TRUE (wait_until ([&] { return read_locked (new_cam, &TestCamera::writes) > 0; }))
      << "the camera added under the name is not driven";
  EXPECT_EQ (read_locked (old_cam, &TestCamera::writes), old_writes)
      << "the removed camera is still driven";
  std::printf ("[replaced camera] removed one: %u writes, back at %d us; new one: %u writes, "
      "at %d us\n", old_writes, read_locked (old_cam, &TestCamera::exposure_us),
      read_locked (new_cam, &TestCamera::writes), read_locked (new_cam,
          &TestCamera::exposure_us));
  gst_object_unref (old_cam);
  gst_object_unref (new_cam);
  /* The element goes with the bin. */
  gst_harness_teardown (e.h);
  e.h = nullptr;
  gst_object_unref (bin);
}

/* Stopping leaves the camera as it was found: its own auto mode back on,
 * and by default (restore-on-stop) its exposure and gain; without
 * restore-on-stop the last settings stay. */
TEST (CameraLifecycle, StoppingPutsTheCameraBackAsFound)
{
  for (const bool restore : { true, false }) {
    SCOPED_TRACE (restore ? "restore-on-stop default" : "restore-on-stop=false");
    TestCamera *cam = new_camera ();
    GST_OBJECT_LOCK (cam);
    cam->exposure_us = 1500;
    cam->gain_db = 2.0f;
    GST_OBJECT_UNLOCK (cam);
    Element e;
    gboolean dflt = FALSE;
    g_object_get (e.h->element, "restore-on-stop", &dflt, NULL);
    EXPECT_TRUE (dflt) << "restore-on-stop must default to on";
    g_object_set (e.h->element, "source", cam, NULL);
    if (!restore)
      g_object_set (e.h->element, "restore-on-stop", FALSE, NULL);
    e.push (2);
    ASSERT_TRUE (wait_until ([&] { return !read_locked (cam, &TestCamera::exposure_auto); }));
    e.push (12);
    ASSERT_TRUE (wait_until ([&] { return read_locked (cam, &TestCamera::exposure_us) != 1500; }));
    const int driven_us = read_locked (cam, &TestCamera::exposure_us);
    const float driven_db = read_locked (cam, &TestCamera::gain_db);
    gst_element_set_state (e.h->element, GST_STATE_NULL);
    EXPECT_TRUE (read_locked (cam, &TestCamera::exposure_auto))
        << "the camera's own auto-exposure is left off";
    if (restore) {
      EXPECT_EQ (read_locked (cam, &TestCamera::exposure_us), 1500);
      EXPECT_FLOAT_EQ (read_locked (cam, &TestCamera::gain_db), 2.0f);
    } else {
      EXPECT_EQ (read_locked (cam, &TestCamera::exposure_us), driven_us);
      EXPECT_FLOAT_EQ (read_locked (cam, &TestCamera::gain_db), driven_db);
    }
    gst_object_unref (cam);
  }
}

/* v4l2src cannot read its controls back: auto_exposure goes back to what
 * the user's extra-controls said, else to aperture priority (3). */
TEST (CameraLifecycle, V4l2AutoExposureIsPutBack)
{
  for (const int user_mode : { 0, 2 }) {
    SCOPED_TRACE (user_mode ? "user set auto_exposure=2" : "user set no auto_exposure");
    GstElement *v4l2 = GST_ELEMENT (gst_object_ref_sink (g_object_new (fake_v4l2src_get_type (),
                NULL)));
    GstStructure *user = gst_structure_new ("controls", "brightness", G_TYPE_INT, 7, NULL);
    if (user_mode)
      gst_structure_set (user, "auto_exposure", G_TYPE_INT, user_mode, NULL);
    g_object_set (v4l2, "extra-controls", user, NULL);
    gst_structure_free (user);
    Element e;
    g_object_set (e.h->element, "source", v4l2, NULL);
    e.push (1);
    ASSERT_TRUE (wait_until ([&] { return fake_v4l2src_control (v4l2, "auto_exposure") == 1; }));
    gst_element_set_state (e.h->element, GST_STATE_NULL);
    EXPECT_EQ (fake_v4l2src_control (v4l2, "auto_exposure"), user_mode ? user_mode : 3);
    EXPECT_EQ (fake_v4l2src_control (v4l2, "brightness"), 7);
    gst_object_unref (v4l2);
  }
}

/* source-name naming the element itself: a warning on the bus that says
 * so, nothing from GLib, frames pass. */
TEST (CameraLifecycle, SourceNameNamingItselfIsReported)
{
  GstElement *bin = GST_ELEMENT (gst_object_ref_sink (gst_bin_new ("pipe")));
  Element e (bin);
  g_object_set (e.h->element, "source-name", "ae", NULL);
  guint glib_messages = 0;
  const guint handler = g_log_set_handler ("GLib-GObject",
      (GLogLevelFlags) (G_LOG_LEVEL_WARNING | G_LOG_LEVEL_CRITICAL),
      [](const gchar *, GLogLevelFlags, const gchar *, gpointer n) {
        ++*static_cast<guint *> (n);
      }, &glib_messages);
  e.push (3);
  g_log_remove_handler ("GLib-GObject", handler);
  EXPECT_EQ (glib_messages, 0u);
  const std::string w = warnings (e.bus);
  EXPECT_NE (w.find ("names this autoexposure element itself"), std::string::npos) << w;
  gst_harness_teardown (e.h);
  e.h = nullptr;
  gst_object_unref (bin);
}

/* A source-name that is not UTF-8 is quoted as \xNN in the warning
 * (a GError message must be UTF-8). */
TEST (CameraLifecycle, SourceNameNotUtf8IsEscaped)
{
  GstElement *bin = GST_ELEMENT (gst_object_ref_sink (gst_bin_new ("pipe")));
  Element e (bin);
  g_object_set (e.h->element, "source-name", "cam\xff\xfe", NULL);
  e.push (1);
  const std::string w = warnings (e.bus);
  EXPECT_TRUE (g_utf8_validate (w.c_str (), -1, NULL)) << w;
  EXPECT_NE (w.find ("No element named 'cam\\xFF\\xFE'"), std::string::npos) << w;
  gst_harness_teardown (e.h);
  e.h = nullptr;
  gst_object_unref (bin);
}

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
