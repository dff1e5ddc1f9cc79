/* SPDX-License-Identifier: LGPL-2.1-or-later */
#ifndef __GST_AE_DETECTION_EVENT_H__
#define __GST_AE_DETECTION_EVENT_H__

#include <gst/gst.h>

#include <gst/autoexposure/frame-settings-meta.h>

G_BEGIN_DECLS

/* Structure name of the custom upstream event a detector sends the boxes in. */
#define GST_AE_DETECTIONS_EVENT_NAME "autoexposure-detections"

/* More boxes than this in one event is taken as malformed. */
#define GST_AE_DETECTIONS_MAX_BOXES 256

/**
 * GstAeDetectionBox:
 * @corners: x1 y1 … x4 y4, pixels of the frame the detector saw (frame_width × frame_height)
 * @confidence: 0..1, larger is surer (apriltag: decision margin / (1 + decision margin))
 * @id: detector's identifier of the target (tag id), -1 when it has none
 *
 * One detected target: a quadrilateral in the detector's frame.
 */
typedef struct {
  gdouble corners[8];
  gdouble confidence;
  gint id;
} GstAeDetectionBox;

/**
 * GstAeDetections:
 * @pts: presentation time of the frame the boxes were found in (GST_CLOCK_TIME_NONE if unknown)
 * @running_time: its running time (GST_CLOCK_TIME_NONE if unknown)
 * @frame_width: width in pixels of the frame the corners refer to
 * @frame_height: its height
 * @n_boxes: number of entries in @boxes (0: the detector looked and found nothing)
 * @boxes: the boxes
 */
typedef struct {
  GstClockTime pts;
  GstClockTime running_time;
  guint frame_width;
  guint frame_height;
  guint n_boxes;
  GstAeDetectionBox *boxes;
} GstAeDetections;

/* A GST_EVENT_CUSTOM_UPSTREAM event carrying @detections (copied). NULL when
 * @detections is invalid (see gst_ae_detections_is_valid()). */
GST_AE_API GstEvent *gst_ae_detections_event_new (const GstAeDetections * detections);

/* TRUE when @event is an autoexposure-detections event (well-formed or not). */
GST_AE_API gboolean gst_ae_event_is_detections (GstEvent * event);

/* Parses @event into @detections (boxes newly allocated, free with
 * gst_ae_detections_clear()). FALSE, with @detections zeroed, when the event
 * is not a detections event or any field is missing, of the wrong type, NaN or
 * infinite, a box has a negative or zero size, lies wholly outside the frame,
 * or there are more than GST_AE_DETECTIONS_MAX_BOXES boxes. @error, when not
 * NULL, receives a newly allocated description of the first problem found. */
GST_AE_API gboolean gst_ae_detections_event_parse (GstEvent * event, GstAeDetections * detections,
    gchar ** error);

/* The same checks on a structure already in memory. */
GST_AE_API gboolean gst_ae_detections_is_valid (const GstAeDetections * detections, gchar ** error);

/* Frees the boxes and zeroes @detections. */
GST_AE_API void gst_ae_detections_clear (GstAeDetections * detections);

G_END_DECLS

#endif /* __GST_AE_DETECTION_EVENT_H__ */
