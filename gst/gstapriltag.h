/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>

G_BEGIN_DECLS

#define GST_TYPE_APRILTAG (gst_apriltag_get_type ())
G_DECLARE_FINAL_TYPE (GstApriltag, gst_apriltag, GST, APRILTAG, GstVideoFilter)

/* Values of the `family` property: every family libapriltag 3.3 ships. */
typedef enum {
  GST_APRILTAG_FAMILY_TAG36H11,
  GST_APRILTAG_FAMILY_TAG36H10,
  GST_APRILTAG_FAMILY_TAG25H9,
  GST_APRILTAG_FAMILY_TAG16H5,
  GST_APRILTAG_FAMILY_TAG_CIRCLE21H7,
  GST_APRILTAG_FAMILY_TAG_CIRCLE49H12,
  GST_APRILTAG_FAMILY_TAG_CUSTOM48H12,
  GST_APRILTAG_FAMILY_TAG_STANDARD41H12,
  GST_APRILTAG_FAMILY_TAG_STANDARD52H13,
} GstApriltagFamily;

#define GST_TYPE_APRILTAG_FAMILY (gst_apriltag_family_get_type ())
GType gst_apriltag_family_get_type (void);

GST_ELEMENT_REGISTER_DECLARE (apriltag);

G_END_DECLS
