/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-record: runs a gst-launch style pipeline to its end and writes every
 * `autoexposure` element message as a CSV row, and with --tags every
 * `apriltag` message as a row of another.
 *
 *   ae-record --csv FILE [--tags FILE] [--timeout SECONDS] PIPELINE-DESCRIPTION...
 *
 * --csv columns: frame, running_time_s, exposure_us, gain_db, focus, mean,
 * saturated, metric, state, requested_exposure_us, requested_gain_db,
 * process_time_us, element. --tags columns: frame, running_time_s,
 * detections, element, ids (space-separated, the message's order). element
 * is the posting element's name, which tells the branches of one pipeline
 * apart. Exits 1 on a pipeline error (printed), 2 on bad usage.
 */
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <gst/gst.h>

namespace {

void
usage ()
{
  std::fprintf (stderr,
      "usage: ae-record --csv FILE [--tags FILE] [--timeout SECONDS] PIPELINE-DESCRIPTION...\n"
      "Runs the pipeline until EOS and writes its autoexposure messages to the --csv FILE,\n"
      "its apriltag messages to the --tags FILE.\n");
}

double
field (const GstStructure * s, const char *name)
{
  gdouble v = 0;
  return gst_structure_get_double (s, name, &v) ? v : 0.0;
}

/* The element's name, quoted only if CSV needs it (gst names may hold commas). */
std::string
csv_name (const GstObject * src)
{
  const std::string name = src && GST_OBJECT_NAME (src) ? GST_OBJECT_NAME (src) : "";
  if (name.find_first_of (",\"\n") == std::string::npos)
    return name;
  std::string quoted = "\"";
  for (char c : name)
    quoted += c == '"' ? std::string ("\"\"") : std::string (1, c);
  return quoted + "\"";
}

void
write_row (FILE * out, const GstStructure * s, const std::string & element)
{
  guint64 frame = 0, rt = 0, ns = 0;
  gst_structure_get_uint64 (s, "frame", &frame);
  gst_structure_get_uint64 (s, "running-time", &rt);
  gst_structure_get_uint64 (s, "process-time", &ns);
  const gchar *state = gst_structure_get_string (s, "state");
  std::fprintf (out, "%" G_GUINT64_FORMAT ",%.6f,%.3f,%.3f,%.4f,%.6f,%.6f,%.6f,%s,%.3f,%.3f,%.1f,%s\n",
      frame, GST_CLOCK_TIME_IS_VALID (rt) ? rt / 1e9 : 0.0, field (s, "exposure"),
      field (s, "gain"), field (s, "focus"), field (s, "mean"), field (s, "saturated"),
      field (s, "metric"), state ? state : "", field (s, "requested-exposure"),
      field (s, "requested-gain"), ns / 1e3, element.c_str ());
}

/* One `apriltag` message: how many tags, and their ids. */
void
write_tags_row (FILE * out, const GstStructure * s, const std::string & element)
{
  guint64 frame = 0, rt = 0;
  gst_structure_get_uint64 (s, "frame", &frame);
  gst_structure_get_uint64 (s, "running-time", &rt);
  const GValue *list = gst_structure_get_value (s, "detections");
  const guint n = list && GST_VALUE_HOLDS_LIST (list) ? gst_value_list_get_size (list) : 0;
  std::string ids;
  for (guint i = 0; i < n; i++) {
    const GValue *v = gst_value_list_get_value (list, i);
    gint id = -1;
    if (GST_VALUE_HOLDS_STRUCTURE (v))
      gst_structure_get_int (gst_value_get_structure (v), "id", &id);
    ids += (i ? " " : "") + std::to_string (id);
  }
  std::fprintf (out, "%" G_GUINT64_FORMAT ",%.6f,%u,%s,%s\n", frame,
      GST_CLOCK_TIME_IS_VALID (rt) ? rt / 1e9 : 0.0, n, element.c_str (), ids.c_str ());
}

/* Opens FILE for writing and writes the header; nullptr (and a message) when it cannot. */
FILE *
open_csv (const char *path, const char *header)
{
  FILE *out = std::fopen (path, "w");
  if (!out) {
    std::fprintf (stderr, "ae-record: cannot write %s: %s\n", path, std::strerror (errno));
    return nullptr;
  }
  std::fprintf (out, "%s\n", header);
  return out;
}

}  // namespace

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  const char *csv = nullptr;
  const char *tags_csv = nullptr;
  double timeout_s = 600;
  int first = 1;
  while (first < argc && argv[first][0] == '-' && argv[first][1] == '-') {
    if (!std::strcmp (argv[first], "--csv") && first + 1 < argc) {
      csv = argv[first + 1];
      first += 2;
    } else if (!std::strcmp (argv[first], "--tags") && first + 1 < argc) {
      tags_csv = argv[first + 1];
      first += 2;
    } else if (!std::strcmp (argv[first], "--timeout") && first + 1 < argc) {
      timeout_s = g_ascii_strtod (argv[first + 1], NULL);
      first += 2;
    } else {
      usage ();
      return 2;
    }
  }
  if (!csv || first >= argc || timeout_s <= 0) {
    usage ();
    return 2;
  }

  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launchv ((const gchar **) &argv[first], &err);
  if (!pipeline) {
    std::fprintf (stderr, "ae-record: cannot build the pipeline: %s\n",
        err ? err->message : "unknown error");
    g_clear_error (&err);
    return 1;
  }
  if (err) {
    std::fprintf (stderr, "ae-record: warning: %s\n", err->message);
    g_clear_error (&err);
  }
  FILE *out = open_csv (csv, "frame,running_time_s,exposure_us,gain_db,focus,mean,saturated,"
      "metric,state,requested_exposure_us,requested_gain_db,process_time_us,element");
  FILE *tags_out = nullptr;
  if (out && tags_csv)
    tags_out = open_csv (tags_csv, "frame,running_time_s,detections,element,ids");
  if (!out || (tags_csv && !tags_out)) {
    if (out)
      std::fclose (out);
    gst_object_unref (pipeline);
    return 1;
  }

  int status = 0;
  GstBus *bus = gst_element_get_bus (pipeline);
  if (gst_element_set_state (pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE)
    status = 1;
  const gint64 deadline = g_get_monotonic_time () + (gint64) (timeout_s * 1e6);
  bool done = false;
  while (!done) {
    const gint64 left_us = deadline - g_get_monotonic_time ();
    if (left_us <= 0) {
      std::fprintf (stderr, "ae-record: timed out after %g s\n", timeout_s);
      status = 1;
      break;
    }
    GstMessage *m = gst_bus_timed_pop (bus, (GstClockTime) left_us * 1000);
    if (!m)
      continue;
    switch (GST_MESSAGE_TYPE (m)) {
      case GST_MESSAGE_ELEMENT:{
        const GstStructure *s = gst_message_get_structure (m);
        if (gst_structure_has_name (s, "autoexposure"))
          write_row (out, s, csv_name (GST_MESSAGE_SRC (m)));
        else if (tags_out && gst_structure_has_name (s, "apriltag"))
          write_tags_row (tags_out, s, csv_name (GST_MESSAGE_SRC (m)));
        break;
      }
      case GST_MESSAGE_WARNING:{
        gchar *dbg = nullptr;
        gst_message_parse_warning (m, &err, &dbg);
        std::fprintf (stderr, "ae-record: warning from %s: %s\n", GST_OBJECT_NAME (m->src),
            err->message);
        g_clear_error (&err);
        g_free (dbg);
        break;
      }
      case GST_MESSAGE_ERROR:{
        gchar *dbg = nullptr;
        gst_message_parse_error (m, &err, &dbg);
        std::fprintf (stderr, "ae-record: error from %s: %s\n%s\n", GST_OBJECT_NAME (m->src),
            err->message, dbg ? dbg : "");
        g_clear_error (&err);
        g_free (dbg);
        status = 1;
        done = true;
        break;
      }
      case GST_MESSAGE_EOS:
        done = true;
        break;
      default:
        break;
    }
    gst_message_unref (m);
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
  if (std::fclose (out) != 0)
    status = 1;
  if (tags_out && std::fclose (tags_out) != 0)
    status = 1;
  return status;
}
