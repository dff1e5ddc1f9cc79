/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The autoexposure-detections upstream event. Layout of its structure:
 *
 *   autoexposure-detections, pts=(guint64), running-time=(guint64),
 *       frame-width=(uint), frame-height=(uint),
 *       boxes=(GstValueArray) < (GstStructure) box, id=(int),
 *           confidence=(double), corners=(GstValueArray)<8 doubles>, … >
 *
 * Everything a receiver reads goes through gst_ae_detections_event_parse(),
 * which rejects the whole event on the first bad field: a half-trusted box
 * list would silently meter the wrong part of the frame.
 */
#include "gst/autoexposure/detection-event.h"

#include <math.h>
#include <string.h>

#define BOX_STRUCTURE_NAME "box"

static gboolean
fail (gchar ** error, const gchar * format, ...) G_GNUC_PRINTF (2, 3);

static gboolean
fail (gchar ** error, const gchar * format, ...)
{
  if (error) {
    va_list args;

    va_start (args, format);
    *error = g_strdup_vprintf (format, args);
    va_end (args);
  }
  return FALSE;
}

static gboolean
box_is_valid (const GstAeDetectionBox * box, guint index, guint width, guint height,
    gchar ** error)
{
  gdouble min_x = G_MAXDOUBLE, max_x = -G_MAXDOUBLE;
  gdouble min_y = G_MAXDOUBLE, max_y = -G_MAXDOUBLE;
  guint i;

  for (i = 0; i < 8; i++) {
    if (!isfinite (box->corners[i]))
      return fail (error, "box %u: corner coordinate %u is not a finite number", index, i);
  }
  for (i = 0; i < 4; i++) {
    min_x = MIN (min_x, box->corners[2 * i]);
    max_x = MAX (max_x, box->corners[2 * i]);
    min_y = MIN (min_y, box->corners[2 * i + 1]);
    max_y = MAX (max_y, box->corners[2 * i + 1]);
  }
  if (!(max_x > min_x) || !(max_y > min_y))
    return fail (error, "box %u has no area (%g..%g × %g..%g)", index, min_x, max_x, min_y,
        max_y);
  if (max_x <= 0.0 || max_y <= 0.0 || min_x >= width || min_y >= height)
    return fail (error, "box %u lies wholly outside the %u×%u frame", index, width, height);
  if (!isfinite (box->confidence) || box->confidence < 0.0 || box->confidence > 1.0)
    return fail (error, "box %u: confidence %g is not within 0..1", index, box->confidence);
  return TRUE;
}

gboolean
gst_ae_detections_is_valid (const GstAeDetections * detections, gchar ** error)
{
  guint i;

  if (detections == NULL)
    return fail (error, "no detections");
  if (detections->frame_width == 0 || detections->frame_height == 0)
    return fail (error, "frame size %u×%u is empty", detections->frame_width,
        detections->frame_height);
  if (detections->n_boxes > GST_AE_DETECTIONS_MAX_BOXES)
    return fail (error, "%u boxes, more than the %u allowed", detections->n_boxes,
        GST_AE_DETECTIONS_MAX_BOXES);
  if (detections->n_boxes > 0 && detections->boxes == NULL)
    return fail (error, "%u boxes announced but none given", detections->n_boxes);
  for (i = 0; i < detections->n_boxes; i++) {
    if (!box_is_valid (&detections->boxes[i], i, detections->frame_width,
            detections->frame_height, error))
      return FALSE;
  }
  return TRUE;
}

GstEvent *
gst_ae_detections_event_new (const GstAeDetections * detections)
{
  GstStructure *s;
  GValue boxes = G_VALUE_INIT;
  guint i, c;

  if (!gst_ae_detections_is_valid (detections, NULL))
    return NULL;

  g_value_init (&boxes, GST_TYPE_ARRAY);
  for (i = 0; i < detections->n_boxes; i++) {
    const GstAeDetectionBox *box = &detections->boxes[i];
    GValue corners = G_VALUE_INIT;
    GValue box_value = G_VALUE_INIT;
    GstStructure *bs;

    g_value_init (&corners, GST_TYPE_ARRAY);
    for (c = 0; c < 8; c++) {
      GValue v = G_VALUE_INIT;

      g_value_init (&v, G_TYPE_DOUBLE);
      g_value_set_double (&v, box->corners[c]);
      gst_value_array_append_and_take_value (&corners, &v);
    }
    bs = gst_structure_new (BOX_STRUCTURE_NAME, "id", G_TYPE_INT, box->id,
        "confidence", G_TYPE_DOUBLE, box->confidence, NULL);
    gst_structure_take_value (bs, "corners", &corners);
    g_value_init (&box_value, GST_TYPE_STRUCTURE);
    gst_value_set_structure (&box_value, bs);
    gst_structure_free (bs);
    gst_value_array_append_and_take_value (&boxes, &box_value);
  }

  s = gst_structure_new (GST_AE_DETECTIONS_EVENT_NAME,
      "pts", G_TYPE_UINT64, (guint64) detections->pts,
      "running-time", G_TYPE_UINT64, (guint64) detections->running_time,
      "frame-width", G_TYPE_UINT, detections->frame_width,
      "frame-height", G_TYPE_UINT, detections->frame_height, NULL);
  gst_structure_take_value (s, "boxes", &boxes);
  return gst_event_new_custom (GST_EVENT_CUSTOM_UPSTREAM, s);
}

gboolean
gst_ae_event_is_detections (GstEvent * event)
{
  const GstStructure *s;

  if (event == NULL || GST_EVENT_TYPE (event) != GST_EVENT_CUSTOM_UPSTREAM)
    return FALSE;
  s = gst_event_get_structure (event);
  return s != NULL && gst_structure_has_name (s, GST_AE_DETECTIONS_EVENT_NAME);
}

/* A number field that may be given as any numeric type an application's
 * gst_structure_new_from_string() produces. */
static gboolean
value_to_double (const GValue * v, gdouble * out)
{
  if (v == NULL)
    return FALSE;
  if (G_VALUE_HOLDS_DOUBLE (v))
    *out = g_value_get_double (v);
  else if (G_VALUE_HOLDS_FLOAT (v))
    *out = g_value_get_float (v);
  else if (G_VALUE_HOLDS_INT (v))
    *out = g_value_get_int (v);
  else if (G_VALUE_HOLDS_UINT (v))
    *out = g_value_get_uint (v);
  else
    return FALSE;
  return TRUE;
}

static gboolean
parse_box (const GValue * value, guint index, GstAeDetectionBox * box, gchar ** error)
{
  const GstStructure *bs;
  const GValue *corners, *confidence;
  guint c;

  if (value == NULL || !GST_VALUE_HOLDS_STRUCTURE (value))
    return fail (error, "box %u is not a structure", index);
  bs = gst_value_get_structure (value);
  if (bs == NULL || !gst_structure_has_name (bs, BOX_STRUCTURE_NAME))
    return fail (error, "box %u is not a '" BOX_STRUCTURE_NAME "' structure", index);

  corners = gst_structure_get_value (bs, "corners");
  if (corners == NULL || !GST_VALUE_HOLDS_ARRAY (corners)
      || gst_value_array_get_size (corners) != 8)
    return fail (error, "box %u: 'corners' is not an array of 8 numbers", index);
  for (c = 0; c < 8; c++) {
    if (!value_to_double (gst_value_array_get_value (corners, c), &box->corners[c]))
      return fail (error, "box %u: corner coordinate %u is not a number", index, c);
  }

  confidence = gst_structure_get_value (bs, "confidence");
  if (confidence == NULL)
    box->confidence = 1.0;
  else if (!value_to_double (confidence, &box->confidence))
    return fail (error, "box %u: 'confidence' is not a number", index);

  if (!gst_structure_has_field (bs, "id"))
    box->id = -1;
  else if (!gst_structure_get_int (bs, "id", &box->id))
    return fail (error, "box %u: 'id' is not an integer", index);
  return TRUE;
}

static gboolean
get_clock_time (const GstStructure * s, const gchar * field, GstClockTime * out)
{
  guint64 t;

  if (!gst_structure_has_field (s, field)) {
    *out = GST_CLOCK_TIME_NONE;
    return TRUE;
  }
  if (!gst_structure_get_uint64 (s, field, &t))
    return FALSE;
  *out = t;
  return TRUE;
}

gboolean
gst_ae_detections_event_parse (GstEvent * event, GstAeDetections * detections,
    gchar ** error)
{
  const GstStructure *s;
  const GValue *boxes;
  GstAeDetections parsed = { GST_CLOCK_TIME_NONE, GST_CLOCK_TIME_NONE, 0, 0, 0, NULL };
  guint n, i;

  g_return_val_if_fail (detections != NULL, FALSE);
  memset (detections, 0, sizeof (*detections));
  if (error)
    *error = NULL;

  if (!gst_ae_event_is_detections (event))
    return fail (error, "not an " GST_AE_DETECTIONS_EVENT_NAME " event");
  s = gst_event_get_structure (event);

  if (!get_clock_time (s, "pts", &parsed.pts))
    return fail (error, "'pts' is not a guint64");
  if (!get_clock_time (s, "running-time", &parsed.running_time))
    return fail (error, "'running-time' is not a guint64");
  if (!gst_structure_get_uint (s, "frame-width", &parsed.frame_width)
      || !gst_structure_get_uint (s, "frame-height", &parsed.frame_height))
    return fail (error, "'frame-width' and 'frame-height' must be unsigned integers");

  boxes = gst_structure_get_value (s, "boxes");
  if (boxes == NULL || !GST_VALUE_HOLDS_ARRAY (boxes))
    return fail (error, "'boxes' is missing or not an array");
  n = gst_value_array_get_size (boxes);
  if (n > GST_AE_DETECTIONS_MAX_BOXES)
    return fail (error, "%u boxes, more than the %u allowed", n, GST_AE_DETECTIONS_MAX_BOXES);

  parsed.n_boxes = n;
  parsed.boxes = n ? g_new0 (GstAeDetectionBox, n) : NULL;
  for (i = 0; i < n; i++) {
    if (!parse_box (gst_value_array_get_value (boxes, i), i, &parsed.boxes[i], error)) {
      g_free (parsed.boxes);
      return FALSE;
    }
  }
  if (!gst_ae_detections_is_valid (&parsed, error)) {
    g_free (parsed.boxes);
    return FALSE;
  }
  *detections = parsed;
  return TRUE;
}

void
gst_ae_detections_clear (GstAeDetections * detections)
{
  if (detections == NULL)
    return;
  g_free (detections->boxes);
  memset (detections, 0, sizeof (*detections));
}
