/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "image_view_from_buffer.h"

#include <cstring>

using autoexposure::ImageView;
using autoexposure::PixelFormat;

namespace {

gboolean
packed_format (GstVideoFormat f, PixelFormat * out)
{
  switch (f) {
    case GST_VIDEO_FORMAT_GRAY8:
    case GST_VIDEO_FORMAT_I420:
    case GST_VIDEO_FORMAT_NV12:
      *out = PixelFormat::Gray8;
      return TRUE;
    case GST_VIDEO_FORMAT_GRAY16_LE:
      *out = PixelFormat::Gray16;
      return TRUE;
    case GST_VIDEO_FORMAT_RGB:
      *out = PixelFormat::Rgb24;
      return TRUE;
    case GST_VIDEO_FORMAT_BGR:
      *out = PixelFormat::Bgr24;
      return TRUE;
    case GST_VIDEO_FORMAT_RGBx:
      *out = PixelFormat::Rgbx32;
      return TRUE;
    case GST_VIDEO_FORMAT_BGRx:
      *out = PixelFormat::Bgrx32;
      return TRUE;
    case GST_VIDEO_FORMAT_xRGB:
      *out = PixelFormat::Xrgb32;
      return TRUE;
    case GST_VIDEO_FORMAT_xBGR:
      *out = PixelFormat::Xbgr32;
      return TRUE;
    default:
      return FALSE;
  }
}

}  // namespace

gboolean
ae_frame_layout_from_caps (const GstCaps * caps, AeFrameLayout * layout,
    std::string * error)
{
  if (caps == NULL || gst_caps_get_size (caps) != 1 || !gst_caps_is_fixed (caps)) {
    *error = "caps are not fixed";
    return FALSE;
  }
  const GstStructure *s = gst_caps_get_structure (caps, 0);
  AeFrameLayout l;

  if (gst_structure_has_name (s, "video/x-bayer")) {
    const gchar *fmt = gst_structure_get_string (s, "format");
    if (!gst_structure_get_int (s, "width", &l.width) ||
        !gst_structure_get_int (s, "height", &l.height) || fmt == NULL ||
        (strcmp (fmt, "bggr") && strcmp (fmt, "rggb") && strcmp (fmt, "grbg")
            && strcmp (fmt, "gbrg"))) {
      *error = "Bayer caps need width, height and an 8-bit format";
      return FALSE;
    }
    /* Caps from negotiation are within AE_SUPPORTED_CAPS; others may hold
     * any int, and the rounding below must not overflow. */
    if (l.width <= 0 || l.height <= 0 || l.width > G_MAXINT - 3) {
      *error = "Bayer caps need a width and height of at least 1";
      return FALSE;
    }
    l.format = PixelFormat::Bayer8;
    /* As bayer2rgb and the camera sources lay it out: rows 4-byte aligned. */
    l.stride = GST_ROUND_UP_4 (l.width);
    if (!gst_structure_get_fraction (s, "framerate", &l.fps_n, &l.fps_d)) {
      l.fps_n = 0;
      l.fps_d = 1;
    }
    *layout = l;
    return TRUE;
  }

  GstVideoInfo info;
  if (!gst_video_info_from_caps (&info, caps)) {
    *error = "caps are not a raw video format";
    return FALSE;
  }
  if (!packed_format (GST_VIDEO_INFO_FORMAT (&info), &l.format)) {
    *error = std::string ("format ") +
        gst_video_format_to_string (GST_VIDEO_INFO_FORMAT (&info)) + " is not metered";
    return FALSE;
  }
  l.width = GST_VIDEO_INFO_WIDTH (&info);
  l.height = GST_VIDEO_INFO_HEIGHT (&info);
  l.offset = GST_VIDEO_INFO_PLANE_OFFSET (&info, 0);
  l.stride = GST_VIDEO_INFO_PLANE_STRIDE (&info, 0);
  l.fps_n = GST_VIDEO_INFO_FPS_N (&info);
  l.fps_d = GST_VIDEO_INFO_FPS_D (&info);
  *layout = l;
  return TRUE;
}

gboolean
ae_plane_fits (gsize size, gsize offset, gint stride, gsize row_bytes, gint rows)
{
  if (stride <= 0 || rows <= 0 || row_bytes == 0 || offset > size)
    return FALSE;
  /* The last row only needs its pixels, not a whole stride. */
  gsize room = size - offset;
  if (row_bytes > room)
    return FALSE;
  room -= row_bytes;
  return (gsize) (rows - 1) <= room / (gsize) stride;
}

gboolean
ae_video_frame_plane_fits (const GstVideoFrame * frame, guint plane, gsize row_bytes)
{
  if (plane >= GST_VIDEO_FRAME_N_PLANES (frame))
    return FALSE;
  /* Without a meta every plane is in map[0]; with one, each has its own. */
  const GstMapInfo *m = frame->meta ? &frame->map[plane] : &frame->map[0];
  const guint8 *data = (const guint8 *) frame->data[plane];
  if (m->data == NULL || data < m->data)
    return FALSE;
  return ae_plane_fits (m->size, (gsize) (data - m->data), GST_VIDEO_FRAME_PLANE_STRIDE (frame,
          plane), row_bytes, GST_VIDEO_FRAME_COMP_HEIGHT (frame, plane));
}

ImageView
ae_image_view (const AeFrameLayout * layout, GstBuffer * buffer,
    const GstMapInfo * map, int bit_depth)
{
  gsize offset = layout->offset;
  gint stride = layout->stride;

  GstVideoMeta *vmeta = gst_buffer_get_video_meta (buffer);
  if (vmeta != NULL && layout->format != PixelFormat::Bayer8) {
    offset = vmeta->offset[0];
    stride = vmeta->stride[0];
  }

  ImageView v;
  v.format = layout->format;
  v.width = layout->width;
  v.height = layout->height;
  v.stride_bytes = stride;
  v.bit_depth = layout->format == PixelFormat::Gray16 ? bit_depth : 8;

  const gsize bpp = layout->format == PixelFormat::Gray16 ? 2 :
      layout->format == PixelFormat::Rgb24 || layout->format == PixelFormat::Bgr24 ? 3 :
      layout->format == PixelFormat::Gray8 || layout->format == PixelFormat::Bayer8 ? 1 : 4;
  if (layout->width <= 0 || !ae_plane_fits (map->size, offset, stride,
          bpp * (gsize) layout->width, layout->height))
    return ImageView ();
  v.data = map->data + offset;
  return v;
}
