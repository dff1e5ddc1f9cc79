/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Faults in a running pipeline, hdrsimsrc ! capsfilter ! autoexposure !
 * fakesink on simulated time: the source unlinked or replaced while
 * PLAYING, and every mutable property of autoexposure set from another
 * thread at 1 kHz (invalid values included) while frames flow. No crash, no
 * deadlock (every wait is bounded and a watchdog aborts a stuck state
 * change), and the 'autoexposure' messages stay finite.
 */
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gst/gst.h>
#include <gtest/gtest.h>
#include "system_plugins.h"

namespace {

constexpr const char *kCaps = "video/x-raw,format=GRAY8,width=160,height=120,framerate=30/1";

/* Aborts the process when a state change or a join has not come back in
 * time: a deadlock must fail the test, not hang CI. */
class Watchdog
{
public:
  Watchdog (const char *what, int seconds)
  {
    what_ = what;
    thread_ = std::thread ([this, seconds] {
      const gint64 until = g_get_monotonic_time () + (gint64) seconds * G_USEC_PER_SEC;
      while (!done_.load () && g_get_monotonic_time () < until)
        g_usleep (10000);
      if (!done_.load ()) {
        std::fprintf (stderr, "DEADLOCK: %s did not return within %d s\n", what_, seconds);
        std::fflush (stderr);
        std::abort ();
      }
    });
  }
  ~Watchdog ()
  {
    done_ = true;
    thread_.join ();
  }

private:
  const char *what_;
  std::atomic<bool> done_ {false};
  std::thread thread_;
};

/* Counts what the bus sees from its sync handler (the streaming threads),
 * so that nothing piles up on the bus during long runs. */
struct BusLog {
  std::atomic<int> ae_messages {0};
  std::atomic<int> warnings {0};
  std::atomic<int> errors {0};
  GMutex lock;
  std::string non_finite;  /* fields of 'autoexposure' messages that were NaN/inf */
  std::string error_text;
  std::string warning_text;  /* the first few */
  GstElement *ae = nullptr;

  BusLog () { g_mutex_init (&lock); }
  ~BusLog () { g_mutex_clear (&lock); }
};

GstBusSyncReply
on_bus (GstBus *, GstMessage * m, gpointer data)
{
  auto *log = static_cast<BusLog *> (data);
  switch (GST_MESSAGE_TYPE (m)) {
    case GST_MESSAGE_ELEMENT:{
      const GstStructure *s = gst_message_get_structure (m);
      if (!gst_structure_has_name (s, "autoexposure"))
        break;
      log->ae_messages++;
      for (int i = 0; i < gst_structure_n_fields (s); i++) {
        const char *name = gst_structure_nth_field_name (s, i);
        const GValue *v = gst_structure_get_value (s, name);
        if (G_VALUE_HOLDS_DOUBLE (v) && !std::isfinite (g_value_get_double (v))) {
          g_mutex_lock (&log->lock);
          if (log->non_finite.size () < 2000)
            log->non_finite += std::string (name) + " ";
          g_mutex_unlock (&log->lock);
        }
      }
      break;
    }
    case GST_MESSAGE_ERROR:
    case GST_MESSAGE_WARNING:{
      GError *err = nullptr;
      gchar *dbg = nullptr;
      const gboolean is_error = GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR;
      if (is_error)
        gst_message_parse_error (m, &err, &dbg);
      else
        gst_message_parse_warning (m, &err, &dbg);
      g_mutex_lock (&log->lock);
      std::string &text = is_error ? log->error_text : log->warning_text;
      if (text.size () < 2000)
        text += std::string (GST_OBJECT_NAME (GST_MESSAGE_SRC (m))) + ": " + err->message + "\n";
      g_mutex_unlock (&log->lock);
      (is_error ? log->errors : log->warnings)++;
      g_error_free (err);
      g_free (dbg);
      break;
    }
    default:
      break;
  }
  /* A sync handler that drops a message owns it. */
  gst_message_unref (m);
  return GST_BUS_DROP;
}

/* Polls @cond every millisecond for at most @seconds. */
template <typename F>
bool
wait_until (F cond, double seconds)
{
  const gint64 until = g_get_monotonic_time () + (gint64) (seconds * G_USEC_PER_SEC);
  while (!cond ()) {
    if (g_get_monotonic_time () > until)
      return false;
    g_usleep (1000);
  }
  return true;
}

struct Pipeline {
  GstElement *pipeline = nullptr;
  GstElement *src = nullptr;
  GstElement *filter = nullptr;
  GstElement *ae = nullptr;
  GstElement *sink = nullptr;
  BusLog log;

  Pipeline ()
  {
    pipeline = gst_pipeline_new (NULL);
    src = make_source ("camera");
    filter = gst_element_factory_make ("capsfilter", NULL);
    ae = gst_element_factory_make ("autoexposure", "ae");
    sink = gst_element_factory_make ("fakesink", NULL);
    if (!src || !filter || !ae || !sink)
      return;
    GstCaps *caps = gst_caps_from_string (kCaps);
    g_object_set (filter, "caps", caps, NULL);
    gst_caps_unref (caps);
    g_object_set (sink, "sync", FALSE, NULL);
    gst_bin_add_many (GST_BIN (pipeline), src, filter, ae, sink, NULL);
    gst_element_link_many (src, filter, ae, sink, NULL);
    log.ae = ae;
    GstBus *bus = gst_element_get_bus (pipeline);
    gst_bus_set_sync_handler (bus, on_bus, &log, NULL);
    gst_object_unref (bus);
  }
  ~Pipeline ()
  {
    {
      Watchdog w ("set_state(NULL) at teardown", 30);
      gst_element_set_state (pipeline, GST_STATE_NULL);
    }
    GstBus *bus = gst_element_get_bus (pipeline);
    gst_bus_set_sync_handler (bus, NULL, NULL, NULL);
    /* Queued messages hold their sources, which hold the bus: drop them. */
    gst_bus_set_flushing (bus, TRUE);
    gst_object_unref (bus);
    gst_object_unref (pipeline);
  }
  bool ok () const { return src && filter && ae && sink; }

  static GstElement *make_source (const char *name)
  {
    GstElement *s = gst_element_factory_make ("hdrsimsrc", name);
    if (s)
      g_object_set (s, "is-live", FALSE, "exposure", 500.0, NULL);
    return s;
  }
};

#define REQUIRE_ELEMENTS(p)                                                                  \
  do {                                                                                       \
    if (!(p).ok ())                                                                          \
      GTEST_SKIP () << "hdrsimsrc, capsfilter, autoexposure or fakesink missing (system "   \
          "plugins not found: GST_PLUGIN_SYSTEM_DIR)";                                       \
  } while (0)

}  // namespace

/* Unlinked while PLAYING: the source reports not-linked as an error, the
 * pipeline shuts down to NULL in bounded time. */
TEST (Source, UnlinkedWhilePlaying)
{
  Pipeline p;
  REQUIRE_ELEMENTS (p);
  ASSERT_NE (gst_element_set_state (p.pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  ASSERT_TRUE (wait_until ([&] { return p.log.ae_messages >= 20; }, 30)) << p.log.error_text;
  GstPad *srcpad = gst_element_get_static_pad (p.src, "src");
  GstPad *peer = gst_pad_get_peer (srcpad);
  ASSERT_TRUE (gst_pad_unlink (srcpad, peer));
  gst_object_unref (peer);
  gst_object_unref (srcpad);
  EXPECT_TRUE (wait_until ([&] { return p.log.errors > 0; }, 10))
      << "no error after the source was unlinked";
  g_mutex_lock (&p.log.lock);
  std::printf ("[unlinked] error: %s", p.log.error_text.c_str ());
  EXPECT_NE (p.log.error_text.find ("camera"), std::string::npos) << p.log.error_text;
  g_mutex_unlock (&p.log.lock);
  const int at_error = p.log.ae_messages;
  {
    Watchdog w ("set_state(NULL) after unlink", 20);
    EXPECT_EQ (gst_element_set_state (p.pipeline, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  }
  EXPECT_LE (p.log.ae_messages - at_error, 1);
  EXPECT_EQ (p.log.non_finite, "");
  /* And it starts again, linked anew. */
  ASSERT_TRUE (gst_element_link (p.src, p.filter));
  p.log.errors = 0;
  const int before = p.log.ae_messages;
  ASSERT_NE (gst_element_set_state (p.pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  EXPECT_TRUE (wait_until ([&] { return p.log.ae_messages >= before + 10; }, 30));
  EXPECT_EQ (p.log.errors, 0) << p.log.error_text;
}

namespace {

struct Swap {
  GMutex lock;
  GCond cond;
  bool blocked = false;
};

GstPadProbeReturn
on_blocked (GstPad *, GstPadProbeInfo *, gpointer data)
{
  auto *s = static_cast<Swap *> (data);
  g_mutex_lock (&s->lock);
  s->blocked = true;
  g_cond_signal (&s->cond);
  g_mutex_unlock (&s->lock);
  return GST_PAD_PROBE_OK;  /* stays blocked until the pad is flushed */
}

}  // namespace

/* Replaced while PLAYING: the old camera is blocked, unlinked, stopped and
 * removed, a new one linked in its place. Frames flow again without an
 * error, and autoexposure drives the new camera, not the removed one. */
TEST (Source, ReplacedWhilePlaying)
{
  Pipeline p;
  REQUIRE_ELEMENTS (p);
  GstElement *old_src = GST_ELEMENT (gst_object_ref (p.src));
  ASSERT_NE (gst_element_set_state (p.pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  ASSERT_TRUE (wait_until ([&] { return p.log.ae_messages >= 20; }, 30)) << p.log.error_text;
  double old_exposure = 500.0;
  EXPECT_TRUE (wait_until ([&] {
        g_object_get (old_src, "exposure", &old_exposure, NULL);
        return old_exposure != 500.0; }, 10)) << "the first camera was never driven";

  Swap swap;
  g_mutex_init (&swap.lock);
  g_cond_init (&swap.cond);
  GstPad *srcpad = gst_element_get_static_pad (old_src, "src");
  const gulong probe = gst_pad_add_probe (srcpad, GST_PAD_PROBE_TYPE_BLOCK_DOWNSTREAM,
      on_blocked, &swap, NULL);
  g_mutex_lock (&swap.lock);
  const gint64 until = g_get_monotonic_time () + 10 * G_USEC_PER_SEC;
  while (!swap.blocked && g_cond_wait_until (&swap.cond, &swap.lock, until)) {
  }
  const bool blocked = swap.blocked;
  g_mutex_unlock (&swap.lock);
  ASSERT_TRUE (blocked) << "the source never blocked";

  GstElement *new_src = Pipeline::make_source ("camera2");
  {
    Watchdog w ("replacing the source", 20);
    gst_element_unlink (old_src, p.filter);
    gst_element_set_state (old_src, GST_STATE_NULL);
    gst_pad_remove_probe (srcpad, probe);
    gst_bin_remove (GST_BIN (p.pipeline), old_src);
    gst_bin_add (GST_BIN (p.pipeline), new_src);
    ASSERT_TRUE (gst_element_link (new_src, p.filter));
    ASSERT_TRUE (gst_element_sync_state_with_parent (new_src));
  }
  gst_object_unref (srcpad);
  g_object_get (old_src, "exposure", &old_exposure, NULL);
  const int before = p.log.ae_messages;
  EXPECT_TRUE (wait_until ([&] { return p.log.ae_messages >= before + 40; }, 30))
      << "frames stopped after the source was replaced: " << p.log.error_text;
  EXPECT_EQ (p.log.errors, 0) << p.log.error_text;
  EXPECT_EQ (p.log.non_finite, "");

  double new_exposure = 500.0, old_now = 0;
  wait_until ([&] {
        g_object_get (new_src, "exposure", &new_exposure, NULL);
        return new_exposure != 500.0; }, 5);
  g_object_get (old_src, "exposure", &old_now, NULL);
  std::printf ("[replaced] new camera exposure %.1f us (started at 500), removed camera %.1f us "
      "(was %.1f at removal)\n", new_exposure, old_now, old_exposure);
  EXPECT_NE (new_exposure, 500.0) << "autoexposure does not drive the new camera";
  EXPECT_EQ (old_now, old_exposure) << "autoexposure still writes to the removed camera";

  /* Nor is it bound any more: a setting made by the application reaches
   * the new camera only. (GStreamer itself keeps references to a removed
   * element for a while, so its reference count proves nothing.) */
  gst_util_set_object_arg (G_OBJECT (p.ae), "algorithm", "off");  /* no request overwrites it */
  g_object_set (p.ae, "exposure", 1234.0, NULL);
  wait_until ([&] {
        g_object_get (new_src, "exposure", &new_exposure, NULL);
        return new_exposure == 1234.0; }, 2);
  g_object_get (old_src, "exposure", &old_now, NULL);
  EXPECT_EQ (old_now, old_exposure) << "the removed camera is still bound";
  EXPECT_EQ (new_exposure, 1234.0) << "the new camera is not bound";
  gst_object_unref (old_src);
  g_cond_clear (&swap.cond);
  g_mutex_clear (&swap.lock);
}

namespace {

/* One random write of a mutable (PLAYING) property of autoexposure; about a
 * third of them invalid by the element's own rules: inverted limits, a bad
 * roi, parameters or camera response. */
void
random_write (GstElement * ae, std::mt19937 & rng)
{
  std::uniform_real_distribution<double> u (0.0, 1.0);
  auto pick = [&] (std::initializer_list<double> v) {
    return *(v.begin () + (size_t) (u (rng) * v.size ()) % v.size ());
  };
  switch (rng () % 22) {
    case 0:{
      static const char *algos[] = {"mean", "detection-focus", "gamma-linear", "gamma-nonlinear",
        "gradient-ascent", "noise-aware", "particle-filter", "sweep", "off"};
      gst_util_set_object_arg (G_OBJECT (ae), "algorithm", algos[rng () % 9]);
      break;
    }
    case 1:
      g_object_set (ae, "exposure", pick ({100.0, 5000.0, 30000.0, 1e7}), NULL);
      break;
    case 2:
      g_object_set (ae, "gain", pick ({0.0, 6.0, 20.0, -50.0}), NULL);
      break;
    case 3:
      g_object_set (ae, "focus", pick ({0.0, 0.5, 1.0}), NULL);
      break;
    case 4:
      g_object_set (ae, "exposure-min", pick ({1.0, 100.0, 5000.0, 1e7}), NULL);
      break;
    case 5:
      g_object_set (ae, "exposure-max", pick ({50.0, 10000.0, 1e6, 0.01}), NULL);
      break;
    case 6:
      g_object_set (ae, "gain-min", pick ({0.0, 3.0, 30.0}), NULL);
      break;
    case 7:
      g_object_set (ae, "gain-max", pick ({0.0, 12.0, 24.0, -10.0}), NULL);
      break;
    case 8:
      g_object_set (ae, "focus-min", pick ({0.0, 0.3}), NULL);
      break;
    case 9:
      g_object_set (ae, "focus-max", pick ({1.0, 0.2}), NULL);
      break;
    case 10:
      g_object_set (ae, "flicker-period", pick ({0.0, 10000.0, 8333.0}), NULL);
      break;
    case 11:
      g_object_set (ae, "limit-to-frame-period", (gboolean) (rng () % 2), NULL);
      break;
    case 12:
      g_object_set (ae, "target", pick ({0.1, 0.4, 0.9, 0.0, 1.0}), NULL);
      break;
    case 13:
      g_object_set (ae, "metering", (gint) (rng () % 2), NULL);
      break;
    case 14:{
      static const char *rois[] = {"", "0.25,0.25,0.5,0.5", "0,0,1,1", "0.9,0.9,0.5,0.5",
        "garbage", "0.5,0.5,0,0", "nan,0,1,1"};
      g_object_set (ae, "roi", rois[rng () % 7], NULL);
      break;
    }
    case 15:
      g_object_set (ae, "control-delay", (guint) (1 + rng () % 16), NULL);
      break;
    case 16:
      g_object_set (ae, "message-interval", (guint) (rng () % 3), NULL);
      break;
    case 17:{
      static const char *params[] = {NULL, "mean,damping=0.5", "mean,dead-band=0.03",
        "mean,no-such-field=1", "mean,damping=nan", "mean,damping=abc", "x,y=1e308"};
      const char *text = params[rng () % 7];
      GstStructure *s = text ? gst_structure_from_string (text, NULL) : NULL;
      g_object_set (ae, "parameters", s, NULL);
      if (s)
        gst_structure_free (s);
      break;
    }
    case 18:
      g_object_set (ae, "bit-depth", (guint) (rng () % 17), NULL);
      break;
    case 19:{
      static const char *crfs[] = {"", "builtin:linear", "builtin:gamma", "builtin:srgb",
        "builtin:nonsense", "/nonexistent/response.crf"};
      g_object_set (ae, "crf-file", crfs[rng () % 6], NULL);
      break;
    }
    case 20:
      g_object_set (ae, "detection-timeout", (guint64) (rng () % 3) * GST_SECOND, NULL);
      break;
    default:{
      /* Reads race the writes too. */
      gchar *roi = NULL;
      GstStructure *params = NULL;
      double e = 0;
      g_object_get (ae, "roi", &roi, "parameters", &params, "exposure", &e, NULL);
      g_free (roi);
      if (params)
        gst_structure_free (params);
      break;
    }
  }
}

}  // namespace

/* Every mutable property from another thread at 1 kHz for 3 s while
 * streaming: frames keep flowing, no error, finite messages, and the
 * pipeline stops in bounded time. Values outside a pspec's range (NaN too)
 * GLib refuses itself; the invalid ones here are those only the element can
 * refuse. */
TEST (Properties, ChangedAt1kHzFromAnotherThreadWhileStreaming)
{
  Pipeline p;
  REQUIRE_ELEMENTS (p);
  ASSERT_NE (gst_element_set_state (p.pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  ASSERT_TRUE (wait_until ([&] { return p.log.ae_messages >= 5; }, 30)) << p.log.error_text;

  std::atomic<bool> stop {false};
  std::atomic<long> writes {0};
  std::thread writer ([&] {
    std::mt19937 rng (5);
    gint64 next = g_get_monotonic_time ();
    while (!stop.load ()) {
      random_write (p.ae, rng);
      writes++;
      next += 1000;  /* 1 kHz */
      const gint64 wait = next - g_get_monotonic_time ();
      if (wait > 0)
        g_usleep (wait);
    }
  });

  /* Frames must keep coming in every half second of the storm. Frames
   * are counted at the sink: message-interval may be 0 at times. */
  std::atomic<long> frames {0};
  GstPad *pad = gst_element_get_static_pad (p.sink, "sink");
  const gulong probe = gst_pad_add_probe (pad, GST_PAD_PROBE_TYPE_BUFFER,
      [] (GstPad *, GstPadProbeInfo *, gpointer d) {
        (*static_cast<std::atomic<long> *> (d))++;
        return GST_PAD_PROBE_OK;
      }, &frames, NULL);
  long stalls = 0;
  for (int i = 0; i < 6; i++) {
    const long before = frames.load ();
    g_usleep (500000);
    if (frames.load () == before)
      stalls++;
  }
  stop = true;
  {
    Watchdog w ("joining the property writer", 20);
    writer.join ();
  }
  gst_pad_remove_probe (pad, probe);
  gst_object_unref (pad);
  std::printf ("[1 kHz] %ld writes in 3 s, %ld frames, %d messages, %d warnings, %d errors\n",
      writes.load (), frames.load (), p.log.ae_messages.load (), p.log.warnings.load (),
      p.log.errors.load ());
  EXPECT_GE (writes.load (), 1500) << "the writer did not run at about 1 kHz";
  EXPECT_EQ (stalls, 0) << "the stream stalled during the storm";
  EXPECT_EQ (p.log.errors, 0) << p.log.error_text;
  g_mutex_lock (&p.log.lock);
  EXPECT_EQ (p.log.non_finite, "") << "non-finite fields in autoexposure messages";
  g_mutex_unlock (&p.log.lock);
  {
    Watchdog w ("set_state(NULL) after the storm", 20);
    EXPECT_EQ (gst_element_set_state (p.pipeline, GST_STATE_NULL), GST_STATE_CHANGE_SUCCESS);
  }
}


int
main (int argc, char **argv)
{
  add_system_plugins ();
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
