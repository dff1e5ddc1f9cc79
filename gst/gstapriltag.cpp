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
#include <memory>
#include <string>
#include <vector>

#include <gst/video/video.h>
#include <gst/video/gstvideometa.h>

#include "autoexposure/tags/tag_detector.h"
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

namespace tags = autoexposure::tags;

#define APRILTAG_FORMATS "{ GRAY8, I420, YV12, NV12, NV21, Y41B, Y42B, Y444, NV16, NV61, " \
  "NV24, A420, YUV9, YVU9 }"

/* GstApriltagFamily's values are the indices of tags::tag_families(). */
static const tags::TagFamilyInfo &
family_info (GstApriltagFamily f)
{
  const std::vector<tags::TagFamilyInfo> &all = tags::tag_families ();
  return (gsize) f < all.size ()? all[f] : all[0];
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
  std::unique_ptr<tags::TagDetector> detector;
  GstApriltagFamily built_family = DEFAULT_FAMILY;
  int built_max_hamming = -1;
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
  static std::vector<GEnumValue> values;
  if (g_once_init_enter (&type)) {
    for (const tags::TagFamilyInfo &f : tags::tag_families ()) {
      GEnumValue v = {(gint) values.size (), f.description, f.name};
      values.push_back (v);
    }
    values.push_back ({0, NULL, NULL});
    GType t = g_enum_register_static ("GstApriltagFamily", values.data ());
    g_once_init_leave (&type, t);
  }
  return type;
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
      if (!tags::TagDetector::decimate_supported (d)) {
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

/* (Re)builds the detector when the family or max-hamming changed. Runs in the
 * streaming thread between two detects, from a snapshot of the properties:
 * the big families take seconds to build, too long to hold the object lock. */
static void
ensure_detector (GstApriltag * self, GstApriltagFamily family, int max_hamming)
{
  AtStream *st = self->stream;
  if (st->detector && st->built_family == family && st->built_max_hamming == max_hamming)
    return;
  st->detector.reset ();
  tags::TagDetectorOptions options;
  options.family = family_info (family).name;
  options.max_hamming = max_hamming;
  std::string error;
  const auto t0 = std::chrono::steady_clock::now ();
  st->detector = tags::TagDetector::create (options, &error);
  const auto t1 = std::chrono::steady_clock::now ();
  g_assert (st->detector);      /* every enum value is a family the library has */
  if (!st->detector->warning ().empty ())
    GST_ELEMENT_WARNING (self, LIBRARY, SETTINGS, ("%s", st->detector->warning ().c_str ()),
        ("budget %llu bytes", (unsigned long long) tags::TagDetector::kDecodeTableBudgetBytes));
  st->built_family = family;
  st->built_max_hamming = max_hamming;
  const int bits = st->detector->corrected_bits ();
  GST_INFO_OBJECT (self, "detector for %s, %d corrected bit(s), table %.1f MB, built in %.1f ms",
      options.family.c_str (), bits, st->detector->decode_table_bytes (bits) / 1e6,
      std::chrono::duration < double, std::milli > (t1 - t0).count ());
}

static gboolean
gst_apriltag_start (GstBaseTransform * trans)
{
  GstApriltag *self = GST_APRILTAG (trans);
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

using Tag = tags::TagDetection;

struct Plane {
  guint8 *data;
  int stride;
  int width;
  int height;
};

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
  tags::TagDetector & detector = *self->stream->detector;
  tags::TagDetectorOptions options = detector.options ();
  options.decimate = s.decimate;
  options.blur = s.blur;
  options.threads = s.threads;
  options.refine_edges = s.refine_edges;
  options.min_margin = s.min_margin;
  detector.tune (options);
  const cv::Mat plane (y.height, y.width, CV_8UC1, y.data, (size_t) y.stride);
  const auto t0 = std::chrono::steady_clock::now ();
  std::vector<Tag> found = detector.detect (plane);
  const auto t1 = std::chrono::steady_clock::now ();
  *process_ns = (guint64) std::chrono::duration_cast < std::chrono::nanoseconds >
      (t1 - t0).count ();
  return found;
}

static GstFlowReturn
process_frame (GstApriltag * self, GstBuffer * buf)
{
  GstVideoFilter *filter = GST_VIDEO_FILTER (self);
  AtStream *st = self->stream;
  const AtSnapshot s = snapshot (self);
  ensure_detector (self, s.family, s.max_hamming);
  const char *family = st->detector->family_name ();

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
      if (writable) {
        cv::Mat plane (y.height, y.width, CV_8UC1, y.data, (size_t) y.stride);
        for (const Tag &t : tags)
          tags::draw_tag_overlay (plane, t);
      }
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
