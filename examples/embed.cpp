/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * embed: an application that runs a pipeline with the autoexposure element
 * and prints what the element reports on the bus, one line per message.
 *
 *   embed                 runs "hdrsimsrc num-buffers=120 ! autoexposure ! fakesink"
 *   embed 'PIPELINE'      runs a gst-launch-1.0 style description instead, e.g.
 *   embed 'v4l2src ! videoconvert ! video/x-raw,format=I420 ! autoexposure target=0.4 ! fakesink'
 *
 * Run from a build tree with the plugin on the path:
 *   GST_PLUGIN_PATH=build/gst build/examples/embed
 *
 * Each `autoexposure` element message carries (see docs/elements.md): frame,
 * running-time, algorithm, exposure (µs) / gain (dB) / focus the frame was
 * taken with, requested-exposure / -gain / -focus, metric, mean, saturated,
 * state (searching, converged, locked, probing) and process-time (ns).
 * Ctrl-C sends EOS so the pipeline ends cleanly; a second Ctrl-C stops at
 * once. The exit status is 0 after EOS, 1 on an error.
 */
#include <glib-unix.h>
#include <gst/gst.h>

#include <csignal>

#define DEFAULT_PIPELINE "hdrsimsrc num-buffers=120 ! autoexposure ! fakesink"

struct App {
  GMainLoop *loop = nullptr;
  GstElement *pipeline = nullptr;
  int exit_status = 0;
  gboolean interrupted = FALSE;
};

/* One readable line from an `autoexposure` element message. */
static void
print_autoexposure (const GstStructure * s)
{
  guint64 frame = 0, process_ns = 0;
  gdouble exposure_us = 0, gain_db = 0, mean = 0;
  gst_structure_get_uint64 (s, "frame", &frame);
  gst_structure_get_double (s, "exposure", &exposure_us);
  gst_structure_get_double (s, "gain", &gain_db);
  gst_structure_get_double (s, "mean", &mean);
  gst_structure_get_uint64 (s, "process-time", &process_ns);
  const gchar *state = gst_structure_get_string (s, "state");

  g_print ("frame %5" G_GUINT64_FORMAT "  exposure %9.1f us  gain %5.2f dB  "
      "mean %.3f  %-9s  %7.1f us\n", frame, exposure_us, gain_db, mean,
      state ? state : "?", process_ns / 1000.0);
}

static gboolean
on_bus_message (GstBus * bus, GstMessage * msg, gpointer data)
{
  (void) bus;
  App *app = static_cast<App *> (data);

  switch (GST_MESSAGE_TYPE (msg)) {
    case GST_MESSAGE_ELEMENT:
      if (gst_message_has_name (msg, "autoexposure"))
        print_autoexposure (gst_message_get_structure (msg));
      break;
    case GST_MESSAGE_WARNING:{
      GError *err = nullptr;
      gst_message_parse_warning (msg, &err, nullptr);
      g_printerr ("warning from %s: %s\n", GST_OBJECT_NAME (GST_MESSAGE_SRC (msg)),
          err->message);
      g_error_free (err);
      break;
    }
    case GST_MESSAGE_ERROR:{
      GError *err = nullptr;
      gchar *debug = nullptr;
      gst_message_parse_error (msg, &err, &debug);
      g_printerr ("error from %s: %s\n", GST_OBJECT_NAME (GST_MESSAGE_SRC (msg)),
          err->message);
      if (debug)
        g_printerr ("  (%s)\n", debug);
      g_error_free (err);
      g_free (debug);
      app->exit_status = 1;
      g_main_loop_quit (app->loop);
      break;
    }
    case GST_MESSAGE_EOS:
      g_print ("end of stream\n");
      g_main_loop_quit (app->loop);
      break;
    default:
      break;
  }
  return G_SOURCE_CONTINUE;
}

/* Ctrl-C: let the stream end through EOS, so sinks finish cleanly; twice: stop now. */
static gboolean
on_sigint (gpointer data)
{
  App *app = static_cast<App *> (data);
  if (app->interrupted) {
    g_printerr ("interrupted again: stopping\n");
    g_main_loop_quit (app->loop);
  } else {
    g_printerr ("interrupted: sending EOS (Ctrl-C again to stop at once)\n");
    gst_element_send_event (app->pipeline, gst_event_new_eos ());
    app->interrupted = TRUE;
  }
  return G_SOURCE_CONTINUE;
}

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);

  const char *description = argc > 1 ? argv[1] : DEFAULT_PIPELINE;
  if (argc > 2) {
    g_printerr ("usage: %s ['PIPELINE DESCRIPTION']\n", argv[0]);
    return 2;
  }

  GError *err = nullptr;
  App app;
  app.pipeline = gst_parse_launch (description, &err);
  if (err != nullptr) {
    /* Like gst-launch-1.0, refuse a pipeline that was only partly built. */
    g_printerr ("cannot build \"%s\": %s\n", description, err->message);
    if (g_error_matches (err, GST_PARSE_ERROR, GST_PARSE_ERROR_NO_SUCH_ELEMENT))
      g_printerr ("(is GST_PLUGIN_PATH set to the directory of libgstautoexposure.so?)\n");
    g_error_free (err);
    if (app.pipeline)
      gst_object_unref (app.pipeline);
    return 1;
  }

  app.loop = g_main_loop_new (nullptr, FALSE);
  GstBus *bus = gst_element_get_bus (app.pipeline);
  gst_bus_add_watch (bus, on_bus_message, &app);
  gst_object_unref (bus);
  guint sigint_id = g_unix_signal_add (SIGINT, on_sigint, &app);

  g_print ("running: %s\n", description);
  if (gst_element_set_state (app.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    /* The reason, when there is one, is an error message on the bus. */
    bus = gst_element_get_bus (app.pipeline);
    GstMessage *msg = gst_bus_pop_filtered (bus, GST_MESSAGE_ERROR);
    if (msg) {
      on_bus_message (bus, msg, &app);
      gst_message_unref (msg);
    } else {
      g_printerr ("cannot start the pipeline\n");
    }
    gst_object_unref (bus);
    app.exit_status = 1;
  } else {
    g_main_loop_run (app.loop);
  }

  g_source_remove (sigint_id);
  gst_element_set_state (app.pipeline, GST_STATE_NULL);
  bus = gst_element_get_bus (app.pipeline);
  gst_bus_remove_watch (bus);
  gst_object_unref (bus);
  gst_object_unref (app.pipeline);
  g_main_loop_unref (app.loop);
  gst_deinit ();
  return app.exit_status;
}
