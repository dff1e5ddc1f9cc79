/* SPDX-License-Identifier: LGPL-2.1-or-later */
/**
 * SECTION:element-apriltag
 * @title: apriltag
 *
 * Finds AprilTags (AprilTag 3 library) in the luma of every frame. For each
 * tag it attaches a #GstVideoRegionOfInterestMeta (roi_type "apriltag", the
 * bounding box of the tag, and a param structure named "apriltag" with id,
 * family, hamming, decision-margin, center and corners). Every frame, found
 * tags or not, it posts an `apriltag` element message whose `detections`
 * field is a #GstValueList of those same structures, and sends the boxes
 * upstream in an `autoexposure-detections` event (see
 * <gst/autoexposure/detection-event.h>) so an `autoexposure` element
 * upstream can meter the tags.
 *
 * Only the Y plane is read (GRAY8 or planar/semi-planar 8-bit YUV). With
 * `draw`, each tag's outline, its first corner and its id are drawn into the
 * Y plane.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 hdrsimsrc ! autoexposure ! queue ! apriltag ! fakesink
 * gst-launch-1.0 v4l2src ! videoconvert ! apriltag family=tag25h9 draw=true ! videoconvert ! autovideosink
 * gst-launch-1.0 aravissrc do-timestamp=true ! video/x-raw,format=GRAY8 ! autoexposure ! queue ! apriltag decimate=2 threads=2 ! fakesink
 * ]|
 */
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include "gstapriltag.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include <gst/video/video.h>
#include <gst/video/gstvideometa.h>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include "gst/autoexposure/detection-event.h"
#include "image_view_from_buffer.h"
#include "settings_warnings.h"
#include "store_changed.h"

GST_DEBUG_CATEGORY (gst_apriltag_debug);
#define GST_CAT_DEFAULT gst_apriltag_debug

enum {
  PROP_0,
  PROP_FAMILY,
  PROP_DECIMATE,
  PROP_BLUR,
  PROP_THREADS,
  PROP_REFINE_EDGES,
  PROP_MAX_HAMMING,
  PROP_MIN_MARGIN,
  PROP_DRAW,
  PROP_SEND_DETECTIONS,
  N_PROPERTIES
};

static GParamSpec *properties[N_PROPERTIES];

#define DEFAULT_FAMILY GST_APRILTAG_FAMILY_TAG36H11
#define DEFAULT_DECIMATE 2.0
#define DEFAULT_BLUR 0.0
#define DEFAULT_THREADS 1
#define DEFAULT_REFINE_EDGES TRUE
#define DEFAULT_MAX_HAMMING 2
#define DEFAULT_MIN_MARGIN 0.0
#define DEFAULT_DRAW FALSE
#define DEFAULT_SEND_DETECTIONS TRUE

/* The library's hamming decode table holds 3 × (codes × bit combinations)
 * 16-byte entries and exits the process when calloc fails; two corrected bits
 * of the big families need 4.6–7.5 GB. Above this budget fewer bits are used. */
#define DECODE_TABLE_BUDGET_BYTES (256ull << 20)
#define DECODE_TABLE_ENTRY_BYTES 16ull

/* Below this (after decimation) no tag fits and the quad search is not
 * known to cope: such frames are not searched. */
#define MIN_SEARCH_SIDE_PX 8

#define APRILTAG_FORMATS "{ GRAY8, I420, YV12, NV12, NV21, Y41B, Y42B, Y444, NV16, NV61, " \
  "NV24, A420, YUV9, YVU9 }"

struct FamilyInfo {
  GstApriltagFamily value;
  const char *name;
  const char *description;
  apriltag_family_t *(*create) (void);
  void (*destroy) (apriltag_family_t *);
};

static const FamilyInfo kFamilies[] = {
  {GST_APRILTAG_FAMILY_TAG36H11, "tag36h11", "36h11: 587 codes, min. distance 11 (recommended)",
      tag36h11_create, tag36h11_destroy},
  {GST_APRILTAG_FAMILY_TAG36H10, "tag36h10", "36h10: 2320 codes, min. distance 10",
      tag36h10_create, tag36h10_destroy},
  {GST_APRILTAG_FAMILY_TAG25H9, "tag25h9", "25h9: 35 codes, min. distance 9",
      tag25h9_create, tag25h9_destroy},
  {GST_APRILTAG_FAMILY_TAG16H5, "tag16h5", "16h5: 30 codes, min. distance 5",
      tag16h5_create, tag16h5_destroy},
  {GST_APRILTAG_FAMILY_TAG_CIRCLE21H7, "tagCircle21h7", "Circle21h7: 38 codes, min. distance 7",
      tagCircle21h7_create, tagCircle21h7_destroy},
  {GST_APRILTAG_FAMILY_TAG_CIRCLE49H12, "tagCircle49h12",
      "Circle49h12: 65535 codes, min. distance 12", tagCircle49h12_create,
      tagCircle49h12_destroy},
  {GST_APRILTAG_FAMILY_TAG_CUSTOM48H12, "tagCustom48h12",
      "Custom48h12: 42211 codes, min. distance 12", tagCustom48h12_create,
      tagCustom48h12_destroy},
  {GST_APRILTAG_FAMILY_TAG_STANDARD41H12, "tagStandard41h12",
      "Standard41h12: 2115 codes, min. distance 12", tagStandard41h12_create,
      tagStandard41h12_destroy},
  {GST_APRILTAG_FAMILY_TAG_STANDARD52H13, "tagStandard52h13",
      "Standard52h13: 48714 codes, min. distance 13", tagStandard52h13_create,
      tagStandard52h13_destroy},
};

static const FamilyInfo &
family_info (GstApriltagFamily f)
{
  for (const FamilyInfo &i : kFamilies)
    if (i.value == f)
      return i;
  return kFamilies[0];
}

/* User-visible configuration, guarded by the object lock. */
struct AtConfig {
  GstApriltagFamily family = DEFAULT_FAMILY;
  double decimate = DEFAULT_DECIMATE;
  double blur = DEFAULT_BLUR;
  int threads = DEFAULT_THREADS;
  gboolean refine_edges = DEFAULT_REFINE_EDGES;
  int max_hamming = DEFAULT_MAX_HAMMING;
  double min_margin = DEFAULT_MIN_MARGIN;
  gboolean draw = DEFAULT_DRAW;
  gboolean send_detections = DEFAULT_SEND_DETECTIONS;
  SettingsWarnings settings_warnings;  /* rejected values, kept until there is a bus */
};

/* State of the streaming thread only; the detector is never touched elsewhere
 * (stop() runs after streaming has ended), so a detect is never disturbed. */
struct AtStream {
  apriltag_detector_t *td = nullptr;
  apriltag_family_t *tf = nullptr;
  GstApriltagFamily built_family = DEFAULT_FAMILY;
  int built_max_hamming = -1;
  int pool_threads = 1;  /* the thread count the detector's worker pool was started with */
  std::vector<guint8> scratch;  /* a copy of the Y plane when the library would write to it */
  guint64 frame = 0;
  gboolean warned_map = FALSE;
  gboolean warned_layout = FALSE;
  gboolean warned_draw = FALSE;
};

struct _GstApriltag {
  GstVideoFilter parent;
  AtConfig *config;
  AtStream *stream;
};

G_DEFINE_TYPE (GstApriltag, gst_apriltag, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE_WITH_CODE (apriltag, "apriltag", GST_RANK_NONE, GST_TYPE_APRILTAG,
    GST_DEBUG_CATEGORY_INIT (gst_apriltag_debug, "apriltag", 0, "AprilTag detector"));

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE ("sink",
    GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (APRILTAG_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE ("src",
    GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS (GST_VIDEO_CAPS_MAKE (APRILTAG_FORMATS)));

GType
gst_apriltag_family_get_type (void)
{
  static GType type = 0;
  static GEnumValue values[G_N_ELEMENTS (kFamilies) + 1];
  if (g_once_init_enter (&type)) {
    for (gsize i = 0; i < G_N_ELEMENTS (kFamilies); i++) {
      values[i].value = kFamilies[i].value;
      values[i].value_name = kFamilies[i].description;
      values[i].value_nick = kFamilies[i].name;
    }
    values[G_N_ELEMENTS (kFamilies)] = {0, NULL, NULL};
    GType t = g_enum_register_static ("GstApriltagFamily", values);
    g_once_init_leave (&type, t);
  }
  return type;
}

/* image_u8_decimate() samples every int(d)-th pixel but the corners are
 * scaled back by d itself, so only whole factors and its special 1.5 agree. */
static gboolean
decimate_supported (double d)
{
  return d == 1.5 || (d >= 1.0 && d == std::floor (d));
}

/* Bytes of the library's decode table for @bits corrected bits (mirrors
 * quick_decode_init() of AprilTag 3.3). */
static guint64
decode_table_bytes (const apriltag_family_t * tf, int bits)
{
  const guint64 n = tf->ncodes, b = tf->nbits;
  guint64 capacity = n;
  if (bits >= 1)
    capacity += n * b;
  if (bits >= 2)
    capacity += n * b * (b - 1);
  if (bits >= 3)
    capacity += n * b * (b - 1) * (b - 2);
  return 3 * capacity * DECODE_TABLE_ENTRY_BYTES;
}

static void
gst_apriltag_set_property (GObject * object, guint prop_id, const GValue * value,
    GParamSpec * pspec)
{
  GstApriltag *self = GST_APRILTAG (object);
  AtConfig *c = self->config;
  gboolean notify = FALSE;
  const char *rejected = NULL;
  std::string why;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_FAMILY:
      notify = store_changed (&c->family, (GstApriltagFamily) g_value_get_enum (value));
      break;
    case PROP_DECIMATE:{
      const double d = g_value_get_double (value);
      if (!decimate_supported (d)) {
        rejected = "decimate";
        gchar *text = g_strdup_printf ("the library decimates only by whole factors or by "
            "1.5, not by %g", d);
        why = text;
        g_free (text);
      } else {
        notify = store_changed (&c->decimate, d);
      }
      break;
    }
    case PROP_BLUR:
      notify = store_changed (&c->blur, g_value_get_double (value));
      break;
    case PROP_THREADS:
      notify = store_changed (&c->threads, g_value_get_int (value));
      break;
    case PROP_REFINE_EDGES:
      notify = store_changed (&c->refine_edges, g_value_get_boolean (value));
      break;
    case PROP_MAX_HAMMING:
      notify = store_changed (&c->max_hamming, g_value_get_int (value));
      break;
    case PROP_MIN_MARGIN:
      notify = store_changed (&c->min_margin, g_value_get_double (value));
      break;
    case PROP_DRAW:
      notify = store_changed (&c->draw, g_value_get_boolean (value));
      break;
    case PROP_SEND_DETECTIONS:
      notify = store_changed (&c->send_detections, g_value_get_boolean (value));
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);

  /* gst-launch sets properties before the element has a bus: the warning is
   * then kept and posted when the element starts (gst/settings_warnings.h). */
  if (rejected)
    c->settings_warnings.warn_rejected (GST_ELEMENT (self), GST_CAT_DEFAULT, rejected, why);
  if (notify)
    g_object_notify_by_pspec (object, pspec);
}

static void
gst_apriltag_get_property (GObject * object, guint prop_id, GValue * value, GParamSpec * pspec)
{
  GstApriltag *self = GST_APRILTAG (object);
  const AtConfig *c = self->config;

  GST_OBJECT_LOCK (self);
  switch (prop_id) {
    case PROP_FAMILY:
      g_value_set_enum (value, c->family);
      break;
    case PROP_DECIMATE:
      g_value_set_double (value, c->decimate);
      break;
    case PROP_BLUR:
      g_value_set_double (value, c->blur);
      break;
    case PROP_THREADS:
      g_value_set_int (value, c->threads);
      break;
    case PROP_REFINE_EDGES:
      g_value_set_boolean (value, c->refine_edges);
      break;
    case PROP_MAX_HAMMING:
      g_value_set_int (value, c->max_hamming);
      break;
    case PROP_MIN_MARGIN:
      g_value_set_double (value, c->min_margin);
      break;
    case PROP_DRAW:
      g_value_set_boolean (value, c->draw);
      break;
    case PROP_SEND_DETECTIONS:
      g_value_set_boolean (value, c->send_detections);
      break;
    default:
      G_OBJECT_WARN_INVALID_PROPERTY_ID (object, prop_id, pspec);
      break;
  }
  GST_OBJECT_UNLOCK (self);
}

static void
destroy_detector (AtStream * st)
{
  /* The detector frees the family's decode table; the family goes after it. */
  if (st->td)
    apriltag_detector_destroy (st->td);
  if (st->tf)
    family_info (st->built_family).destroy (st->tf);
  st->td = nullptr;
  st->tf = nullptr;
  st->built_max_hamming = -1;
  st->pool_threads = 1;
}

/* AprilTag 3.3's worker pool starts its threads without waiting for them,
 * and a worker that starts late, while the first detect is still adding
 * tasks, keeps a pointer into the task array that the next addition
 * reallocates: it then calls freed memory (seen when `threads` changed while
 * streaming on a loaded machine; fixed upstream after 3.3). So a new pool
 * first runs an 8×8 blank frame, whose every stage adds at most 8 tasks —
 * the array's first allocation, never moved — and later frames find its
 * workers parked, so the array grows while no worker reads it. */
static void
start_worker_pool (AtStream * st, int threads)
{
  apriltag_detector_t *td = st->td;
  td->nthreads = threads;
  if (threads > 1) {
    static guint8 blank[8 * 8];
    image_u8_t im = {8, 8, 8, blank};
    const float decimate = td->quad_decimate, sigma = td->quad_sigma;
    td->quad_decimate = 1.0f;
    td->quad_sigma = 0.0f;
    apriltag_detections_destroy (apriltag_detector_detect (td, &im));
    td->quad_decimate = decimate;
    td->quad_sigma = sigma;
  }
  st->pool_threads = threads;
}

/* (Re)builds the detector when the family or max-hamming changed. Runs in the
 * streaming thread between two detects, from a snapshot of the properties:
 * the big families take seconds to build, too long to hold the object lock. */
static void
ensure_detector (GstApriltag * self, GstApriltagFamily family, int max_hamming)
{
  AtStream *st = self->stream;
  if (st->td && st->built_family == family && st->built_max_hamming == max_hamming)
    return;
  destroy_detector (st);

  const FamilyInfo &info = family_info (family);
  st->tf = info.create ();
  int bits = max_hamming;
  while (bits > 0 && decode_table_bytes (st->tf, bits) > DECODE_TABLE_BUDGET_BYTES)
    bits--;
  if (bits != max_hamming)
    GST_ELEMENT_WARNING (self, LIBRARY, SETTINGS,
        ("max-hamming=%d for %s needs a %.1f GB decode table; %d bit(s) are corrected instead.",
            max_hamming, info.name, decode_table_bytes (st->tf, max_hamming) / 1e9, bits),
        ("budget %llu bytes", DECODE_TABLE_BUDGET_BYTES));
  const auto t0 = std::chrono::steady_clock::now ();
  st->td = apriltag_detector_create ();
  apriltag_detector_add_family_bits (st->td, st->tf, bits);
  const auto t1 = std::chrono::steady_clock::now ();
  st->built_family = family;
  st->built_max_hamming = max_hamming;
  GST_INFO_OBJECT (self, "detector for %s, %d corrected bit(s), table %.1f MB, built in %.1f ms",
      info.name, bits, decode_table_bytes (st->tf, bits) / 1e6,
      std::chrono::duration < double, std::milli > (t1 - t0).count ());
}

static gboolean
gst_apriltag_start (GstBaseTransform * trans)
{
  GstApriltag *self = GST_APRILTAG (trans);
  destroy_detector (self->stream);
  *self->stream = AtStream ();
  self->config->settings_warnings.post_pending (GST_ELEMENT (self));
  /* Built now (0.2–1 s) rather than on the first frame of a live stream. */
  GST_OBJECT_LOCK (self);
  const GstApriltagFamily family = self->config->family;
  const int max_hamming = self->config->max_hamming;
  GST_OBJECT_UNLOCK (self);
  ensure_detector (self, family, max_hamming);
  return TRUE;
}

static gboolean
gst_apriltag_stop (GstBaseTransform * trans)
{
  GstApriltag *self = GST_APRILTAG (trans);
  destroy_detector (self->stream);
  *self->stream = AtStream ();
  return TRUE;
}

static gboolean
gst_apriltag_set_info (GstVideoFilter * filter, GstCaps * incaps, GstVideoInfo * in_info,
    GstCaps * outcaps, GstVideoInfo * out_info)
{
  (void) filter;
  (void) incaps;
  (void) outcaps;
  (void) out_info;
  /* Every accepted format has 8-bit luma in plane 0. */
  return GST_VIDEO_INFO_COMP_DEPTH (in_info, 0) == 8
      && GST_VIDEO_INFO_COMP_PLANE (in_info, 0) == 0;
}

struct Tag {
  int id;
  int hamming;
  double decision_margin;
  double corners[8];            /* x1 y1 … x4 y4, pixels of the input frame */
  double center[2];
};

/* ---- drawing into the Y plane ------------------------------------------------ */

struct Plane {
  guint8 *data;
  int stride;
  int width;
  int height;
};

static void
plot (const Plane & p, int x, int y, guint8 v)
{
  if (x >= 0 && y >= 0 && x < p.width && y < p.height)
    p.data[(gsize) y * p.stride + x] = v;
}

static void
fill_rect (const Plane & p, int x0, int y0, int w, int h, guint8 v)
{
  for (int y = y0; y < y0 + h; y++)
    for (int x = x0; x < x0 + w; x++)
      plot (p, x, y, v);
}

/* A Bresenham line of @thickness × @thickness dots, centred on the path. */
static void
draw_line (const Plane & p, double fx0, double fy0, double fx1, double fy1, int thickness,
    guint8 v)
{
  const double limit = 1e6;     /* keeps the integer walk finite for wild corners */
  int x0 = (int) std::lround (std::clamp (fx0, -limit, limit));
  int y0 = (int) std::lround (std::clamp (fy0, -limit, limit));
  const int x1 = (int) std::lround (std::clamp (fx1, -limit, limit));
  const int y1 = (int) std::lround (std::clamp (fy1, -limit, limit));
  const int dx = std::abs (x1 - x0), sx = x0 < x1 ? 1 : -1;
  const int dy = -std::abs (y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  const int half = thickness / 2;
  for (;;) {
    fill_rect (p, x0 - half, y0 - half, thickness, thickness, v);
    if (x0 == x1 && y0 == y1)
      break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

/* 3×5 digits, rows top to bottom, 3 bits each (MSB = left). */
static const guint16 kDigits[10] = {
  0x7B6F, 0x2C97, 0x73E7, 0x73CF, 0x5BC9, 0x79CF, 0x79EF, 0x7249, 0x7BEF, 0x7BCF,
};

static void
draw_number (const Plane & p, int value, int cx, int cy)
{
  const std::string text = std::to_string (value);
  const int scale = 2, glyph_w = 3 * scale, glyph_h = 5 * scale, gap = scale;
  const int w = (int) text.size () * (glyph_w + gap) - gap;
  const int x0 = cx - w / 2, y0 = cy - glyph_h / 2;
  fill_rect (p, x0 - gap, y0 - gap, w + 2 * gap, glyph_h + 2 * gap, 0);
  for (size_t i = 0; i < text.size (); i++) {
    if (text[i] < '0' || text[i] > '9')
      continue;
    const guint16 bits = kDigits[text[i] - '0'];
    const int gx = x0 + (int) i * (glyph_w + gap);
    for (int r = 0; r < 5; r++)
      for (int c = 0; c < 3; c++)
        if (bits & (1u << (14 - (r * 3 + c))))
          fill_rect (p, gx + c * scale, y0 + r * scale, scale, scale, 255);
  }
}

static void
draw_tag (const Plane & p, const Tag & t)
{
  /* White on a black rim: visible on the tag's black border and on white. */
  for (guint8 v : {(guint8) 0, (guint8) 255})
    for (int i = 0; i < 4; i++) {
      const int j = (i + 1) % 4;
      draw_line (p, t.corners[2 * i], t.corners[2 * i + 1], t.corners[2 * j],
          t.corners[2 * j + 1], v == 0 ? 3 : 1, v);
    }
  /* The first corner, so the orientation shows: black in a white rim. */
  const int cx = (int) std::lround (t.corners[0]), cy = (int) std::lround (t.corners[1]);
  fill_rect (p, cx - 3, cy - 3, 7, 7, 255);
  fill_rect (p, cx - 2, cy - 2, 5, 5, 0);
  draw_number (p, t.id, (int) std::lround (t.center[0]), (int) std::lround (t.center[1]));
}

/* ---- output ------------------------------------------------------------------ */

static void
take_double_array (GstStructure * s, const char *field, const double *v, int n)
{
  GValue array = G_VALUE_INIT;
  g_value_init (&array, GST_TYPE_ARRAY);
  for (int i = 0; i < n; i++) {
    GValue d = G_VALUE_INIT;
    g_value_init (&d, G_TYPE_DOUBLE);
    g_value_set_double (&d, v[i]);
    gst_value_array_append_and_take_value (&array, &d);
  }
  gst_structure_take_value (s, field, &array);
}

/* The structure the ROI meta's param and the message's list entries share. */
static GstStructure *
tag_structure (const Tag & t, const char *family)
{
  GstStructure *s = gst_structure_new ("apriltag",
      "id", G_TYPE_INT, t.id,
      "family", G_TYPE_STRING, family,
      "hamming", G_TYPE_INT, t.hamming,
      "decision-margin", G_TYPE_DOUBLE, t.decision_margin, NULL);
  take_double_array (s, "center", t.center, 2);
  take_double_array (s, "corners", t.corners, 8);
  return s;
}

/* Bounding box of the quad in whole pixels, clipped to the frame. */
static void
tag_bounding_box (const Tag & t, int width, int height, guint * x, guint * y, guint * w,
    guint * h)
{
  double min_x = t.corners[0], max_x = t.corners[0];
  double min_y = t.corners[1], max_y = t.corners[1];
  for (int i = 1; i < 4; i++) {
    min_x = std::min (min_x, t.corners[2 * i]);
    max_x = std::max (max_x, t.corners[2 * i]);
    min_y = std::min (min_y, t.corners[2 * i + 1]);
    max_y = std::max (max_y, t.corners[2 * i + 1]);
  }
  const int x0 = (int) std::clamp (std::floor (min_x), 0.0, (double) width);
  const int y0 = (int) std::clamp (std::floor (min_y), 0.0, (double) height);
  const int x1 = (int) std::clamp (std::ceil (max_x), 0.0, (double) width);
  const int y1 = (int) std::clamp (std::ceil (max_y), 0.0, (double) height);
  *x = (guint) x0;
  *y = (guint) y0;
  *w = (guint) std::max (0, x1 - x0);
  *h = (guint) std::max (0, y1 - y0);
}

/* GST_CLOCK_TIME_NONE outside a TIME segment (the conversion would be a critical). */
static GstClockTime
running_time_of (GstBaseTransform * trans, GstClockTime pts)
{
  if (trans->segment.format != GST_FORMAT_TIME)
    return GST_CLOCK_TIME_NONE;
  return gst_segment_to_running_time (&trans->segment, GST_FORMAT_TIME, pts);
}

static void
post_message (GstApriltag * self, GstBuffer * buf, int width, int height, const char *family,
    const std::vector < Tag > &tags, guint64 process_ns)
{
  GstBaseTransform *trans = GST_BASE_TRANSFORM (self);
  const GstClockTime pts = GST_BUFFER_PTS (buf);
  const GstClockTime running_time = running_time_of (trans, pts);
  const GstClockTime stream_time = trans->segment.format == GST_FORMAT_TIME ?
      gst_segment_to_stream_time (&trans->segment, GST_FORMAT_TIME, pts) : GST_CLOCK_TIME_NONE;

  GstStructure *s = gst_structure_new ("apriltag",
      "timestamp", G_TYPE_UINT64, (guint64) pts,
      "stream-time", G_TYPE_UINT64, (guint64) stream_time,
      "running-time", G_TYPE_UINT64, (guint64) running_time,
      "duration", G_TYPE_UINT64, (guint64) GST_BUFFER_DURATION (buf),
      "frame", G_TYPE_UINT64, self->stream->frame,
      "width", G_TYPE_INT, width,
      "height", G_TYPE_INT, height,
      "family", G_TYPE_STRING, family,
      "process-time", G_TYPE_UINT64, process_ns, NULL);
  GValue list = G_VALUE_INIT;
  g_value_init (&list, GST_TYPE_LIST);
  for (const Tag &t : tags) {
    GValue v = G_VALUE_INIT;
    g_value_init (&v, GST_TYPE_STRUCTURE);
    GstStructure *d = tag_structure (t, family);
    gst_value_set_structure (&v, d);
    gst_structure_free (d);
    gst_value_list_append_and_take_value (&list, &v);
  }
  gst_structure_take_value (s, "detections", &list);
  gst_element_post_message (GST_ELEMENT (self), gst_message_new_element (GST_OBJECT (self), s));
}

static void
send_detections (GstApriltag * self, GstBuffer * buf, int width, int height,
    const std::vector < Tag > &tags)
{
  GstBaseTransform *trans = GST_BASE_TRANSFORM (self);
  std::vector<GstAeDetectionBox> boxes;
  const size_t n = std::min (tags.size (), (size_t) GST_AE_DETECTIONS_MAX_BOXES);
  boxes.reserve (n);
  for (size_t i = 0; i < n; i++) {
    GstAeDetectionBox b;
    std::copy (tags[i].corners, tags[i].corners + 8, b.corners);
    const double m = std::max (0.0, tags[i].decision_margin);
    b.confidence = m / (1.0 + m);
    b.id = tags[i].id;
    boxes.push_back (b);
  }
  GstAeDetections d;
  d.pts = GST_BUFFER_PTS (buf);
  d.running_time = running_time_of (trans, d.pts);
  d.frame_width = (guint) width;
  d.frame_height = (guint) height;
  d.n_boxes = (guint) boxes.size ();
  d.boxes = boxes.empty ()? nullptr : boxes.data ();
  GstEvent *event = gst_ae_detections_event_new (&d);
  if (event == NULL) {
    gchar *why = NULL;
    gst_ae_detections_is_valid (&d, &why);
    GST_DEBUG_OBJECT (self, "no detections event for this frame: %s", GST_STR_NULL (why));
    g_free (why);
    return;
  }
  if (!gst_pad_push_event (GST_BASE_TRANSFORM_SINK_PAD (trans), event))
    GST_LOG_OBJECT (self, "nobody upstream handled the detections event");
}

/* ---- streaming ---------------------------------------------------------------- */

struct AtSnapshot {
  GstApriltagFamily family;
  double decimate;
  double blur;
  int threads;
  gboolean refine_edges;
  int max_hamming;
  double min_margin;
  gboolean draw;
  gboolean send_detections;
};

static AtSnapshot
snapshot (GstApriltag * self)
{
  const AtConfig *c = self->config;
  GST_OBJECT_LOCK (self);
  AtSnapshot s = {c->family, c->decimate, c->blur, c->threads, c->refine_edges,
    c->max_hamming, c->min_margin, c->draw, c->send_detections
  };
  GST_OBJECT_UNLOCK (self);
  return s;
}

/* Runs the detector on the Y plane; corners in pixels of that plane. */
static std::vector<Tag>
detect (GstApriltag * self, const AtSnapshot & s, const Plane & y, guint64 * process_ns)
{
  AtStream *st = self->stream;
  std::vector<Tag> tags;
  *process_ns = 0;
  const double factor = s.decimate > 1.0 ? s.decimate : 1.0;
  if (y.width < MIN_SEARCH_SIDE_PX * factor || y.height < MIN_SEARCH_SIDE_PX * factor)
    return tags;

  apriltag_detector_t *td = st->td;
  if (s.threads != st->pool_threads)
    start_worker_pool (st, s.threads);
  td->quad_decimate = (float) s.decimate;
  td->quad_sigma = (float) s.blur;
  td->refine_edges = s.refine_edges;

  /* Without decimation the library blurs (or sharpens) the image it is given
   * in place; the frame must stay as it came, so it gets a copy. */
  guint8 *data = y.data;
  int stride = y.stride;
  if (s.decimate <= 1.0 && s.blur != 0.0) {
    st->scratch.resize ((size_t) y.width * y.height);
    for (int r = 0; r < y.height; r++)
      std::copy (y.data + (size_t) r * y.stride, y.data + (size_t) r * y.stride + y.width,
          st->scratch.data () + (size_t) r * y.width);
    data = st->scratch.data ();
    stride = y.width;
  }
  image_u8_t im = {y.width, y.height, stride, data};

  const auto t0 = std::chrono::steady_clock::now ();
  zarray_t *found = apriltag_detector_detect (td, &im);
  const auto t1 = std::chrono::steady_clock::now ();
  *process_ns = (guint64) std::chrono::duration_cast < std::chrono::nanoseconds >
      (t1 - t0).count ();

  const int n = zarray_size (found);
  tags.reserve (n);
  for (int i = 0; i < n; i++) {
    apriltag_detection_t *det;
    zarray_get (found, i, &det);
    if (det->decision_margin < s.min_margin)
      continue;
    Tag t;
    t.id = det->id;
    t.hamming = det->hamming;
    t.decision_margin = det->decision_margin;
    for (int k = 0; k < 4; k++) {
      t.corners[2 * k] = det->p[k][0];
      t.corners[2 * k + 1] = det->p[k][1];
    }
    t.center[0] = det->c[0];
    t.center[1] = det->c[1];
    tags.push_back (t);
  }
  apriltag_detections_destroy (found);
  return tags;
}

static GstFlowReturn
process_frame (GstApriltag * self, GstBuffer * buf)
{
  GstVideoFilter *filter = GST_VIDEO_FILTER (self);
  AtStream *st = self->stream;
  const AtSnapshot s = snapshot (self);
  ensure_detector (self, s.family, s.max_hamming);
  const char *family = st->tf->name;

  /* Only drawing needs write access; mapping for write would copy memory
   * shared with other branches (tee) for nothing. */
  GstVideoFrame frame;
  gboolean writable = FALSE;
  gboolean mapped = FALSE;
  if (s.draw) {
    writable = mapped = gst_video_frame_map (&frame, &filter->in_info, buf,
        (GstMapFlags) GST_MAP_READWRITE);
    if (!mapped && !st->warned_draw) {
      GST_ELEMENT_WARNING (self, STREAM, FAILED,
          ("The frames cannot be written to; tags are detected but not drawn."), (NULL));
      st->warned_draw = TRUE;
    }
  }
  if (!mapped)
    mapped = gst_video_frame_map (&frame, &filter->in_info, buf, GST_MAP_READ);
  const int width = GST_VIDEO_INFO_WIDTH (&filter->in_info);
  const int height = GST_VIDEO_INFO_HEIGHT (&filter->in_info);

  std::vector<Tag> tags;
  guint64 process_ns = 0;
  if (!mapped) {
    if (!st->warned_map)
      GST_ELEMENT_WARNING (self, STREAM, FORMAT,
          ("A buffer of %" G_GSIZE_FORMAT " bytes does not fit the negotiated caps; such "
              "buffers pass through unsearched.", gst_buffer_get_size (buf)), (NULL));
    st->warned_map = TRUE;
  } else {
    Plane y = {(guint8 *) GST_VIDEO_FRAME_PLANE_DATA (&frame, 0),
      GST_VIDEO_FRAME_PLANE_STRIDE (&frame, 0), GST_VIDEO_FRAME_COMP_WIDTH (&frame, 0),
      GST_VIDEO_FRAME_COMP_HEIGHT (&frame, 0)
    };
    /* gst_video_frame_map() takes a GstVideoMeta's stride and offset as
     * they come; libapriltag would read wherever they point. */
    if (!ae_video_frame_plane_fits (&frame, 0, (gsize) y.width)) {
      if (!st->warned_layout) {
        GstVideoMeta *vmeta = gst_buffer_get_video_meta (buf);
        GST_ELEMENT_WARNING (self, STREAM, FORMAT,
            ("A buffer's video meta (offset %" G_GSIZE_FORMAT ", stride %d) does not fit its "
                "%" G_GSIZE_FORMAT " bytes at %dx%d; such buffers pass through unsearched.",
                vmeta ? vmeta->offset[0] : (gsize) 0, y.stride, gst_buffer_get_size (buf),
                y.width, y.height), (NULL));
        st->warned_layout = TRUE;
      }
    } else {
      tags = detect (self, s, y, &process_ns);
      if (writable)
        for (const Tag &t : tags)
          draw_tag (y, t);
    }
    gst_video_frame_unmap (&frame);
  }

  for (size_t i = 0; i < tags.size (); i++) {
    guint x, y, w, h;
    tag_bounding_box (tags[i], width, height, &x, &y, &w, &h);
    GstVideoRegionOfInterestMeta *roi = gst_buffer_add_video_region_of_interest_meta (buf,
        "apriltag", x, y, w, h);
    if (roi == NULL)
      continue;
    roi->id = (gint) i;
    gst_video_region_of_interest_meta_add_param (roi, tag_structure (tags[i], family));
  }

  /* The event first: upstream elements store it while it is pushed, so an
   * application that sees the message knows the boxes have arrived. */
  if (s.send_detections)
    send_detections (self, buf, width, height, tags);
  post_message (self, buf, width, height, family, tags, process_ns);
  st->frame++;
  return GST_FLOW_OK;
}

static GstFlowReturn
gst_apriltag_transform_ip (GstBaseTransform * trans, GstBuffer * buf)
{
  GstApriltag *self = GST_APRILTAG (trans);
  if (!GST_VIDEO_FILTER (trans)->negotiated) {
    GST_ELEMENT_ERROR (self, CORE, NEGOTIATION, (NULL), ("unknown format"));
    return GST_FLOW_NOT_NEGOTIATED;
  }
  try {
    return process_frame (self, buf);
  }
  catch (const std::exception & e) {
    GST_ELEMENT_WARNING (self, LIBRARY, FAILED, ("Detection failed: %s", e.what ()), (NULL));
    self->stream->frame++;
    return GST_FLOW_OK;
  }
}

static void
gst_apriltag_finalize (GObject * object)
{
  GstApriltag *self = GST_APRILTAG (object);
  destroy_detector (self->stream);
  delete self->stream;
  delete self->config;
  G_OBJECT_CLASS (gst_apriltag_parent_class)->finalize (object);
}

static void
gst_apriltag_init (GstApriltag * self)
{
  self->config = new AtConfig ();
  self->stream = new AtStream ();
  gst_base_transform_set_in_place (GST_BASE_TRANSFORM (self), TRUE);
  gst_base_transform_set_passthrough (GST_BASE_TRANSFORM (self), FALSE);
}

static void
gst_apriltag_class_init (GstApriltagClass * klass)
{
  GObjectClass *gobject_class = G_OBJECT_CLASS (klass);
  GstElementClass *element_class = GST_ELEMENT_CLASS (klass);
  GstBaseTransformClass *trans_class = GST_BASE_TRANSFORM_CLASS (klass);
  GstVideoFilterClass *filter_class = GST_VIDEO_FILTER_CLASS (klass);
  const GParamFlags rw = (GParamFlags) (G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
      G_PARAM_EXPLICIT_NOTIFY | GST_PARAM_MUTABLE_PLAYING);

  gobject_class->set_property = gst_apriltag_set_property;
  gobject_class->get_property = gst_apriltag_get_property;
  gobject_class->finalize = gst_apriltag_finalize;

  /**
   * GstApriltag:family:
   *
   * The tag family searched for; a change rebuilds the detector before the
   * next frame.
   */
  properties[PROP_FAMILY] = g_param_spec_enum ("family", "Family",
      "Tag family to look for. A change rebuilds the detector before the next frame "
      "(0.2 s for tag36h11, up to 1 s for the families with thousands of codes)",
      GST_TYPE_APRILTAG_FAMILY, DEFAULT_FAMILY, rw);
  /**
   * GstApriltag:decimate:
   *
   * Decimation of the quad-search image: 1, 1.5 or a whole number; other
   * values are refused with a warning.
   */
  properties[PROP_DECIMATE] = g_param_spec_double ("decimate", "Decimate",
      "Find quads on an image decimated by this factor (1, 1.5 or a whole number): faster, "
      "fewer small tags; the decoding and the corners stay at full resolution",
      1.0, 8.0, DEFAULT_DECIMATE, rw);
  /**
   * GstApriltag:blur:
   *
   * Gaussian σ in pixels for the quad-search image; negative sharpens.
   */
  properties[PROP_BLUR] = g_param_spec_double ("blur", "Blur",
      "Standard deviation in pixels of the Gaussian blur applied to the quad-search image "
      "(helps with noise, e.g. 0.8); negative: sharpen; below 0.5 in magnitude: nothing",
      -10.0, 10.0, DEFAULT_BLUR, rw);
  /**
   * GstApriltag:threads:
   *
   * Worker threads of the detector.
   */
  properties[PROP_THREADS] = g_param_spec_int ("threads", "Threads",
      "Worker threads of the detector", 1, 64, DEFAULT_THREADS, rw);
  /**
   * GstApriltag:refine-edges:
   *
   * Snap quad edges to nearby gradients (with decimation).
   */
  properties[PROP_REFINE_EDGES] = g_param_spec_boolean ("refine-edges", "Refine edges",
      "Snap the quad edges to strong gradients nearby (useful with decimate > 1; cheap)",
      DEFAULT_REFINE_EDGES, rw);
  /**
   * GstApriltag:max-hamming:
   *
   * Most bit errors corrected; held to a 256 MiB decode table, with a warning.
   */
  properties[PROP_MAX_HAMMING] = g_param_spec_int ("max-hamming", "Max hamming",
      "Most bit errors corrected when decoding. More finds damaged tags but gives more false "
      "detections and a larger table; families with many codes are held to what fits in "
      "256 MiB (tagCircle49h12, tagCustom48h12, tagStandard52h13: 1), with a warning",
      0, 3, DEFAULT_MAX_HAMMING, rw);
  /**
   * GstApriltag:min-margin:
   *
   * Detections with a smaller decision margin are dropped everywhere.
   */
  properties[PROP_MIN_MARGIN] = g_param_spec_double ("min-margin", "Minimum decision margin",
      "Discard detections whose decision margin (mean distance of the data bits from the "
      "threshold, in grey levels) is below this", 0.0, 255.0, DEFAULT_MIN_MARGIN, rw);
  /**
   * GstApriltag:draw:
   *
   * Draw outlines, first corners and ids into the Y plane.
   */
  properties[PROP_DRAW] = g_param_spec_boolean ("draw", "Draw",
      "Draw each tag's outline (white), its first corner (black square) and its id into the "
      "luma of the frame", DEFAULT_DRAW, rw);
  /**
   * GstApriltag:send-detections:
   *
   * Send an autoexposure-detections event upstream after every frame.
   */
  properties[PROP_SEND_DETECTIONS] = g_param_spec_boolean ("send-detections",
      "Send detections",
      "After every frame, send the tags upstream in an autoexposure-detections event "
      "(also when none were found)", DEFAULT_SEND_DETECTIONS, rw);
  g_object_class_install_properties (gobject_class, N_PROPERTIES, properties);

  gst_element_class_set_static_metadata (element_class, "AprilTag detector",
      "Filter/Analyzer/Video",
      "Finds AprilTags, attaches them as region-of-interest metas, posts them in a message "
      "and sends them upstream to autoexposure", "autoexposure developers");
  gst_element_class_add_static_pad_template (element_class, &sink_template);
  gst_element_class_add_static_pad_template (element_class, &src_template);

  trans_class->start = GST_DEBUG_FUNCPTR (gst_apriltag_start);
  trans_class->stop = GST_DEBUG_FUNCPTR (gst_apriltag_stop);
  trans_class->transform_ip = GST_DEBUG_FUNCPTR (gst_apriltag_transform_ip);
  filter_class->set_info = GST_DEBUG_FUNCPTR (gst_apriltag_set_info);

  gst_type_mark_as_plugin_api (GST_TYPE_APRILTAG_FAMILY, (GstPluginAPIFlags) 0);
}
