/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <string>

#include <gst/gst.h>
#include <gst/video/video.h>

#include "autoexposure/image_view.h"

/* The caps the autoexposure element meters, as a caps string. */
#define AE_SUPPORTED_CAPS \
  "video/x-raw, format = (string) { GRAY8, GRAY16_LE, I420, NV12, BGR, RGB, BGRx, RGBx, xRGB, xBGR }, " \
  "width = (int) [ 2, 32768 ], height = (int) [ 2, 32768 ], framerate = (fraction) [ 0/1, MAX ]; " \
  "video/x-bayer, format = (string) { bggr, rggb, grbg, gbrg }, " \
  "width = (int) [ 2, 32768 ], height = (int) [ 2, 32768 ], framerate = (fraction) [ 0/1, MAX ]"

/* Human-readable list for error messages. */
#define AE_SUPPORTED_FORMATS_TEXT \
  "GRAY8, GRAY16_LE, I420, NV12 (Y plane), BGR, RGB, BGRx, RGBx, xRGB, xBGR, 8-bit Bayer (bggr, rggb, grbg, gbrg)"

/* How to read luma out of a buffer of the negotiated caps. */
struct AeFrameLayout {
  autoexposure::PixelFormat format = autoexposure::PixelFormat::Gray8;
  int width = 0;
  int height = 0;
  gsize offset = 0;   /* of the plane metered (the Y plane for I420/NV12) */
  gint stride = 0;
  gint fps_n = 0;
  gint fps_d = 1;
};

/* FALSE with a reason in *error when @caps are not ones we meter. */
gboolean ae_frame_layout_from_caps (const GstCaps * caps, AeFrameLayout * layout,
    std::string * error);

/*
 * TRUE when @rows rows of @row_bytes bytes, the first at @offset and each
 * @stride bytes after the last, lie inside @size bytes of mapped memory.
 * Any values (a GstVideoMeta's come from anyone) give an answer, no overflow;
 * a stride of 0 or less is refused.
 */
gboolean ae_plane_fits (gsize size, gsize offset, gint stride, gsize row_bytes, gint rows);

/*
 * The same for @plane of a frame mapped by gst_video_frame_map(), whose
 * data pointer and stride come from a GstVideoMeta unchecked: TRUE when
 * the plane's rows of @row_bytes lie inside the memory mapped for it.
 */
gboolean ae_video_frame_plane_fits (const GstVideoFrame * frame, guint plane, gsize row_bytes);

/*
 * A view of the metered plane of mapped buffer memory; a GstVideoMeta on the
 * buffer (custom offset or stride) wins over the caps. @bit_depth is used for
 * GRAY16_LE. Returns an invalid view when the memory is too small.
 */
autoexposure::ImageView ae_image_view (const AeFrameLayout * layout, GstBuffer * buffer,
    const GstMapInfo * map, int bit_depth);
