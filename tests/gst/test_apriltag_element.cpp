/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Tests of the apriltag element: detections on photos with ground truth, the
 * ROI metas, the message and the upstream event agreeing, the event passing
 * queue ! videoconvert ! tee, properties, formats and strides. */
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <glib/gstdio.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gst/autoexposure/detection-event.h"

namespace {

struct Quad {
  int id = -1;
  double corners[8] = {};       /* x1 y1 … x4 y4 */
};

/* What one frame gave: the message's list, the ROI metas and the event. */
struct FrameResult {
  std::vector<Quad> message_tags;
  std::vector<GstStructure *> message_structs;
  std::vector<GstStructure *> roi_params;
  std::vector<std::array<guint, 4>> roi_boxes;    /* x y w h */
  bool have_message = false;
  bool have_event = false;
  GstAeDetections event = {};
  guint64 process_ns = 0;
  GstBuffer *out = nullptr;

  FrameResult() = default;
  FrameResult(const FrameResult &) = delete;
  FrameResult & operator= (const FrameResult &) = delete;
  ~FrameResult()
  {
    for (GstStructure *s : message_structs)
      gst_structure_free (s);
    for (GstStructure *s : roi_params)
      gst_structure_free (s);
    gst_ae_detections_clear (&event);
    if (out)
      gst_buffer_unref (out);
  }
};

std::string
shared_data (const std::string & sub)
{
  const char *root = g_getenv ("AE_SHARED_DATA");
  if (root == nullptr || *root == '\0')
    return "";
  const std::string dir = std::string (root) + "/" + sub;
  return g_file_test (dir.c_str (), G_FILE_TEST_IS_DIR) ? dir : "";
}

#define REQUIRE_DATA(var, sub) \
  const std::string var = shared_data (sub); \
  if (var.empty ()) \
    GTEST_SKIP () << "no " sub " under AE_SHARED_DATA (" \
                  << (g_getenv ("AE_SHARED_DATA") ? g_getenv ("AE_SHARED_DATA") : "unset") << ")"

std::vector<std::string>
files_with_suffix (const std::string & dir, const char *suffix)
{
  std::vector<std::string> out;
  GDir *d = g_dir_open (dir.c_str (), 0, nullptr);
  if (d == nullptr)
    return out;
  while (const gchar * name = g_dir_read_name (d))
    if (g_str_has_suffix (name, suffix))
      out.push_back (dir + "/" + name);
  g_dir_close (d);
  std::sort (out.begin (), out.end ());
  return out;
}

/* Ground truth lines: `id, (x1 y1), (x2 y2), (x3 y3), (x4 y4)`. */
std::vector<Quad>
read_ground_truth (const std::string & path)
{
  std::vector<Quad> out;
  std::ifstream in (path);
  std::string line;
  while (std::getline (in, line)) {
    Quad q;
    double *c = q.corners;
    if (std::sscanf (line.c_str (), "%d, (%lf %lf), (%lf %lf), (%lf %lf), (%lf %lf)", &q.id,
            &c[0], &c[1], &c[2], &c[3], &c[4], &c[5], &c[6], &c[7]) == 9)
      out.push_back (q);
  }
  return out;
}

cv::Mat
load_gray (const std::string & path)
{
  return cv::imread (path, cv::IMREAD_GRAYSCALE);
}

/* A GRAY8 buffer with rows @stride bytes apart; a GstVideoMeta says so when
 * @with_meta (otherwise the stride must be the default, width rounded to 4). */
GstBuffer *
gray_buffer (const cv::Mat & img, int stride, bool with_meta)
{
  const gsize size = (gsize) stride * img.rows;
  GstBuffer *b = gst_buffer_new_allocate (nullptr, size, nullptr);
  GstMapInfo map;
  gst_buffer_map (b, &map, GST_MAP_WRITE);
  memset (map.data, 0x55, size);
  for (int y = 0; y < img.rows; y++)
    memcpy (map.data + (gsize) y * stride, img.ptr (y), img.cols);
  gst_buffer_unmap (b, &map);
  if (with_meta) {
    gsize offset[GST_VIDEO_MAX_PLANES] = { 0 };
    gint strides[GST_VIDEO_MAX_PLANES] = { stride };
    gst_buffer_add_video_meta_full (b, GST_VIDEO_FRAME_FLAG_NONE, GST_VIDEO_FORMAT_GRAY8,
        img.cols, img.rows, 1, offset, strides);
  }
  GST_BUFFER_PTS (b) = 0;
  GST_BUFFER_DURATION (b) = GST_SECOND / 30;
  return b;
}

std::string
gray_caps (int width, int height)
{
  return "video/x-raw,format=GRAY8,width=" + std::to_string (width) + ",height=" +
      std::to_string (height) + ",framerate=30/1";
}

Quad
quad_from_structure (const GstStructure * s)
{
  Quad q;
  gst_structure_get_int (s, "id", &q.id);
  const GValue *corners = gst_structure_get_value (s, "corners");
  if (corners && GST_VALUE_HOLDS_ARRAY (corners) && gst_value_array_get_size (corners) == 8)
    for (guint i = 0; i < 8; i++)
      q.corners[i] = g_value_get_double (gst_value_array_get_value (corners, i));
  return q;
}

/* Harness around one apriltag element with a bus of its own. */
class Detector
{
public:
  explicit Detector (const std::string & caps)
  {
    h_ = gst_harness_new ("apriltag");
    bus_ = gst_bus_new ();
    gst_element_set_bus (h_->element, bus_);
    gst_harness_set_src_caps_str (h_, caps.c_str ());
  }
  ~Detector ()
  {
    drop_messages ();
    gst_element_set_bus (h_->element, nullptr);
    gst_object_unref (bus_);
    gst_harness_teardown (h_);
  }
  GstElement *element () { return h_->element; }
  GstHarness *harness () { return h_; }

  /* Pushes @buf (taken) and collects what the element made of it. */
  void run (GstBuffer * buf, FrameResult * r)
  {
    ASSERT_EQ (gst_harness_push (h_, buf), GST_FLOW_OK);
    r->out = gst_harness_pull (h_);
    ASSERT_NE (r->out, nullptr);
    gpointer state = nullptr;
    while (GstMeta * m = gst_buffer_iterate_meta_filtered (r->out, &state,
            GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE)) {
      auto *roi = (GstVideoRegionOfInterestMeta *) m;
      if (roi->roi_type != g_quark_from_string ("apriltag"))
        continue;
      GstStructure *p = gst_video_region_of_interest_meta_get_param (roi, "apriltag");
      r->roi_params.push_back (p ? gst_structure_copy (p) : gst_structure_new_empty ("none"));
      r->roi_boxes.push_back ({roi->x, roi->y, roi->w, roi->h});
    }
    while (GstMessage * m = gst_bus_pop (bus_)) {
      const GstStructure *s = gst_message_get_structure (m);
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT && gst_structure_has_name (s, "apriltag")) {
        r->have_message = true;
        gst_structure_get_uint64 (s, "process-time", &r->process_ns);
        const GValue *list = gst_structure_get_value (s, "detections");
        EXPECT_TRUE (list && GST_VALUE_HOLDS_LIST (list));
        for (guint i = 0; list && i < gst_value_list_get_size (list); i++) {
          const GstStructure *d = gst_value_get_structure (gst_value_list_get_value (list, i));
          r->message_structs.push_back (gst_structure_copy (d));
          r->message_tags.push_back (quad_from_structure (d));
        }
      } else if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING) {
        warnings_.push_back (gst_message_ref (m));
      }
      gst_message_unref (m);
    }
    while (GstEvent * e = gst_harness_try_pull_upstream_event (h_)) {
      if (gst_ae_event_is_detections (e)) {
        gchar *why = nullptr;
        gst_ae_detections_clear (&r->event);
        r->have_event = gst_ae_detections_event_parse (e, &r->event, &why);
        EXPECT_TRUE (r->have_event) << why;
        g_free (why);
      }
      gst_event_unref (e);
    }
  }

  std::string warnings_text ()
  {
    while (GstMessage * m = gst_bus_pop_filtered (bus_, GST_MESSAGE_WARNING))
      warnings_.push_back (m);
    std::string all;
    for (GstMessage *m : warnings_) {
      GError *err = nullptr;
      gst_message_parse_warning (m, &err, nullptr);
      all += std::string (err->message) + "\n";
      g_error_free (err);
      gst_message_unref (m);
    }
    warnings_.clear ();
    return all;
  }

private:
  void drop_messages ()
  {
    for (GstMessage *m : warnings_)
      gst_message_unref (m);
    warnings_.clear ();
  }
  GstHarness *h_ = nullptr;
  GstBus *bus_ = nullptr;
  std::vector<GstMessage *> warnings_;
};

/* Largest corner distance of @d from @g, corners taken in the same order. */
double
corner_error (const Quad & g, const Quad & d, int rotation = 0)
{
  double worst = 0;
  for (int k = 0; k < 4; k++) {
    const int j = (k + rotation) % 4;
    worst = std::max (worst, std::hypot (g.corners[2 * k] - d.corners[2 * j],
            g.corners[2 * k + 1] - d.corners[2 * j + 1]));
  }
  return worst;
}

double
median (std::vector<double> v)
{
  if (v.empty ())
    return 0;
  std::sort (v.begin (), v.end ());
  return v[v.size () / 2];
}

struct GroundTruthScore {
  int total = 0;
  int within_2px = 0;
  int within_2_5px = 0;
  int other_order_only = 0;     /* matched only with the corners rotated */
  double worst_within_2px = 0;
};

/* Matches every ground-truth tag to the detection of the same id with the
 * smallest corner error, corners in the order the ground truth gives them
 * (the library's own: counter-clockwise from the tag's (-1, 1) corner). */
GroundTruthScore
score_ground_truth (const std::string & dir, double decimate, gboolean refine_edges = TRUE)
{
  GroundTruthScore score;
  for (const std::string &path : files_with_suffix (dir, ".jpg")) {
    const cv::Mat img = load_gray (path);
    EXPECT_FALSE (img.empty ()) << path;
    const auto truth = read_ground_truth (path.substr (0, path.size () - 4) + ".txt");
    EXPECT_FALSE (truth.empty ());
    Detector det (gray_caps (img.cols, img.rows));
    g_object_set (det.element (), "decimate", decimate, "refine-edges", refine_edges, NULL);
    FrameResult r;
    det.run (gray_buffer (img, GST_ROUND_UP_4 (img.cols), false), &r);
    EXPECT_TRUE (r.have_message);
    for (const Quad &g : truth) {
      score.total++;
      double best = INFINITY, best_any_order = INFINITY;
      for (const Quad &d : r.message_tags) {
        if (d.id != g.id)
          continue;
        best = std::min (best, corner_error (g, d));
        for (int rot = 0; rot < 4; rot++)
          best_any_order = std::min (best_any_order, corner_error (g, d, rot));
      }
      if (best <= 2.0) {
        score.within_2px++;
        score.worst_within_2px = std::max (score.worst_within_2px, best);
      } else {
        gchar *name = g_path_get_basename (path.c_str ());
        std::printf ("  decimate %g: %s tag %d at (%.1f, %.1f): nearest corner error %.2f px\n",
            decimate, name, g.id, g.corners[0], g.corners[1], best);
        g_free (name);
      }
      if (best <= 2.5)
        score.within_2_5px++;
      if (best > 2.0 && best_any_order <= 2.0)
        score.other_order_only++;
    }
  }
  std::printf ("decimate %g, refine-edges %d: %d of %d within 2 px (worst %.3f px), %d within "
      "2.5 px, %d only in another corner order\n", decimate, refine_edges, score.within_2px,
      score.total,
      score.worst_within_2px, score.within_2_5px, score.other_order_only);
  return score;
}

/* Issue 4: ≥ 46 of the 47 ground-truth tags with corner error ≤ 2 px. With
 * Debian's 3.3 at full resolution that takes refine-edges=false: the edge
 * refinement moves one oblique tag's corner 2.35 px off and loses one 12-px
 * tag (47 of 47 without it, 45 with it). With the library defaults
 * (decimate 2) 34 are found: the small ones are lost in the decimated quad
 * search. The bounds below are what 3.3 achieves, so a regression shows. */
TEST (ApriltagPhotos, FindsTheGroundTruthTagsFullResolution)
{
  REQUIRE_DATA (dir, "apriltag/apriltag-test");
  ASSERT_EQ (files_with_suffix (dir, ".jpg").size (), 3u);
  const GroundTruthScore s = score_ground_truth (dir, 1.0, FALSE);
  EXPECT_EQ (s.total, 47);
  EXPECT_GE (s.within_2px, 46);
  EXPECT_EQ (s.other_order_only, 0);
  const GroundTruthScore refined = score_ground_truth (dir, 1.0, TRUE);
  EXPECT_GE (refined.within_2px, 45);
  EXPECT_GE (refined.within_2_5px, 46);
}

TEST (ApriltagPhotos, FindsTheLargerGroundTruthTagsWithDefaults)
{
  REQUIRE_DATA (dir, "apriltag/apriltag-test");
  const GroundTruthScore s = score_ground_truth (dir, 2.0);
  EXPECT_EQ (s.total, 47);
  EXPECT_GE (s.within_2px, 34);
  EXPECT_EQ (s.other_order_only, 0);
}

/* Median detector time over repeated frames, as the message reports it: the
 * photos at their own 799×533 and scaled to 1280×800. */
TEST (ApriltagPhotos, TimingOfTheDetector)
{
  REQUIRE_DATA (dir, "apriltag/apriltag-test");
  const auto images = files_with_suffix (dir, ".jpg");
  ASSERT_FALSE (images.empty ());
  for (const cv::Size size : {cv::Size (0, 0), cv::Size (1280, 800)}) {
    for (double decimate : {2.0, 1.0}) {
      std::vector<double> times_ms;
      int width = 0, height = 0;
      for (const std::string &path : images) {
        cv::Mat img = load_gray (path);
        if (size.width > 0)
          cv::resize (img, img, size, 0, 0, cv::INTER_LINEAR);
        width = img.cols;
        height = img.rows;
        Detector det (gray_caps (img.cols, img.rows));
        g_object_set (det.element (), "decimate", decimate, NULL);
        for (int i = 0; i < 6; i++) {
          FrameResult r;
          det.run (gray_buffer (img, GST_ROUND_UP_4 (img.cols), false), &r);
          if (i > 0)            /* the first frame builds the detector and its threads */
            times_ms.push_back (r.process_ns / 1e6);
        }
      }
      std::printf ("decimate %.0f, %dx%d: %.2f ms per frame (median of %zu)\n", decimate,
          width, height, median (times_ms), times_ms.size ());
      EXPECT_GT (median (times_ms), 0.0);
    }
  }
}

TEST (ApriltagPhotos, RoiMetasMessageAndEventAgree)
{
  REQUIRE_DATA (dir, "apriltag/apriltag-test");
  const auto images = files_with_suffix (dir, ".jpg");
  const cv::Mat img = load_gray (images.at (1));
  Detector det (gray_caps (img.cols, img.rows));
  FrameResult r;
  det.run (gray_buffer (img, GST_ROUND_UP_4 (img.cols), false), &r);
  ASSERT_TRUE (r.have_message);
  ASSERT_TRUE (r.have_event);
  ASSERT_GT (r.message_structs.size (), 10u);
  ASSERT_EQ (r.roi_params.size (), r.message_structs.size ());
  ASSERT_EQ (r.event.n_boxes, r.message_structs.size ());
  EXPECT_EQ (r.event.frame_width, (guint) img.cols);
  EXPECT_EQ (r.event.frame_height, (guint) img.rows);
  EXPECT_EQ (r.event.pts, 0u);
  for (size_t i = 0; i < r.message_structs.size (); i++) {
    EXPECT_TRUE (gst_structure_is_equal (r.roi_params[i], r.message_structs[i]))
        << gst_structure_to_string (r.roi_params[i]) << "\nvs\n"
        << gst_structure_to_string (r.message_structs[i]);
    const GstStructure *s = r.message_structs[i];
    EXPECT_STREQ (gst_structure_get_string (s, "family"), "tag36h11");
    gint hamming = -1;
    gdouble margin = -1;
    EXPECT_TRUE (gst_structure_get_int (s, "hamming", &hamming));
    EXPECT_TRUE (gst_structure_get_double (s, "decision-margin", &margin));
    EXPECT_GE (hamming, 0);
    EXPECT_GT (margin, 0);
    const Quad q = r.message_tags[i];
    double min_x = 1e9, min_y = 1e9, max_x = -1e9, max_y = -1e9;
    for (int k = 0; k < 4; k++) {
      min_x = std::min (min_x, q.corners[2 * k]);
      max_x = std::max (max_x, q.corners[2 * k]);
      min_y = std::min (min_y, q.corners[2 * k + 1]);
      max_y = std::max (max_y, q.corners[2 * k + 1]);
    }
    const auto &b = r.roi_boxes[i];
    EXPECT_EQ (b[0], (guint) std::max (0.0, std::floor (min_x)));
    EXPECT_EQ (b[1], (guint) std::max (0.0, std::floor (min_y)));
    EXPECT_EQ (b[0] + b[2], (guint) std::min ((double) img.cols, std::ceil (max_x)));
    EXPECT_EQ (b[1] + b[3], (guint) std::min ((double) img.rows, std::ceil (max_y)));
    const GstAeDetectionBox &e = r.event.boxes[i];
    EXPECT_EQ (e.id, q.id);
    for (int k = 0; k < 8; k++)
      EXPECT_DOUBLE_EQ (e.corners[k], q.corners[k]);
    EXPECT_NEAR (e.confidence, margin / (1 + margin), 1e-12);
  }
}

TEST (ApriltagFrames, NoTagsGiveAnEmptyListAndAnEventWithNoBoxes)
{
  Detector det (gray_caps (320, 240));
  cv::Mat flat (240, 320, CV_8UC1, cv::Scalar (128));
  FrameResult r;
  det.run (gray_buffer (flat, 320, false), &r);
  EXPECT_TRUE (r.have_message);
  EXPECT_TRUE (r.message_structs.empty ());
  EXPECT_TRUE (r.roi_params.empty ());
  ASSERT_TRUE (r.have_event);
  EXPECT_EQ (r.event.n_boxes, 0u);
  EXPECT_EQ (r.event.frame_width, 320u);
}

TEST (ApriltagFrames, SendDetectionsOffSendsNoEvent)
{
  Detector det (gray_caps (320, 240));
  g_object_set (det.element (), "send-detections", FALSE, NULL);
  cv::Mat flat (240, 320, CV_8UC1, cv::Scalar (128));
  FrameResult r;
  det.run (gray_buffer (flat, 320, false), &r);
  EXPECT_TRUE (r.have_message);
  EXPECT_FALSE (r.have_event);
}

TEST (ApriltagFrames, TinyFramesAreNotSearchedAndDoNotCrash)
{
  for (auto [w, h] : { std::pair {1, 1}, {7, 5}, {15, 16}, {17, 13}, {33, 2} }) {
    Detector det (gray_caps (w, h));
    cv::Mat m (h, w, CV_8UC1, cv::Scalar (0));
    FrameResult r;
    det.run (gray_buffer (m, GST_ROUND_UP_4 (w), false), &r);
    EXPECT_TRUE (r.have_message) << w << "x" << h;
    EXPECT_TRUE (r.message_tags.empty ());
  }
}

/* The same photo as contiguous GRAY8 — the reference for other layouts. */
class ApriltagLayouts : public ::testing::Test
{
protected:
  void SetUp () override
  {
    const std::string dir = shared_data ("apriltag/apriltag-test");
    if (dir.empty ())
      GTEST_SKIP () << "no apriltag/apriltag-test under AE_SHARED_DATA";
    const cv::Mat full = load_gray (files_with_suffix (dir, ".jpg").at (0));
    /* Odd width and height. */
    img_ = full (cv::Rect (0, 0, 797, 531)).clone ();
    Detector det (gray_caps (img_.cols, img_.rows));
    FrameResult r;
    det.run (gray_buffer (img_, GST_ROUND_UP_4 (img_.cols), false), &r);
    reference_ = r.message_tags;
    ASSERT_GT (reference_.size (), 5u);
  }
  void expect_same (const std::vector<Quad> &got)
  {
    ASSERT_EQ (got.size (), reference_.size ());
    for (size_t i = 0; i < got.size (); i++) {
      EXPECT_EQ (got[i].id, reference_[i].id);
      EXPECT_LT (corner_error (reference_[i], got[i]), 1e-9);
    }
  }
  cv::Mat img_;
  std::vector<Quad> reference_;
};

TEST_F (ApriltagLayouts, Gray8WithOddWidthAndAPaddedStride)
{
  Detector det (gray_caps (img_.cols, img_.rows));
  FrameResult r;
  det.run (gray_buffer (img_, img_.cols + 13, true), &r);
  expect_same (r.message_tags);
}

TEST_F (ApriltagLayouts, YPlaneOfI420AndNV12)
{
  for (const char *format : {"I420", "NV12", "Y444"}) {
    GstVideoInfo info;
    gst_video_info_set_format (&info, gst_video_format_from_string (format), img_.cols,
        img_.rows);
    GstBuffer *b = gst_buffer_new_allocate (nullptr, GST_VIDEO_INFO_SIZE (&info), nullptr);
    GstVideoFrame f;
    ASSERT_TRUE (gst_video_frame_map (&f, &info, b, GST_MAP_WRITE));
    for (guint p = 1; p < GST_VIDEO_FRAME_N_PLANES (&f); p++)
      memset (GST_VIDEO_FRAME_PLANE_DATA (&f, p), 7 * p + 100,
          GST_VIDEO_FRAME_PLANE_STRIDE (&f, p) * GST_VIDEO_FRAME_COMP_HEIGHT (&f, p));
    for (int y = 0; y < img_.rows; y++)
      memcpy ((guint8 *) GST_VIDEO_FRAME_PLANE_DATA (&f, 0) +
          y * GST_VIDEO_FRAME_PLANE_STRIDE (&f, 0), img_.ptr (y), img_.cols);
    gst_video_frame_unmap (&f);
    GstCaps *caps = gst_video_info_to_caps (&info);
    gchar *caps_str = gst_caps_to_string (caps);
    Detector det (caps_str);
    g_free (caps_str);
    gst_caps_unref (caps);
    FrameResult r;
    det.run (b, &r);
    SCOPED_TRACE (format);
    expect_same (r.message_tags);
  }
}

TEST_F (ApriltagLayouts, DrawChangesOnlyTheOutputAndOnlyWhenAsked)
{
  for (gboolean draw : {(gboolean) FALSE, (gboolean) TRUE}) {
    Detector det (gray_caps (img_.cols, img_.rows));
    g_object_set (det.element (), "draw", draw, NULL);
    GstBuffer *in = gray_buffer (img_, GST_ROUND_UP_4 (img_.cols), false);
    GstBuffer *kept = gst_buffer_ref (in);      /* shared: the element must not write into it */
    FrameResult r;
    det.run (in, &r);
    expect_same (r.message_tags);
    GstMapInfo a, b;
    gst_buffer_map (kept, &a, GST_MAP_READ);
    gst_buffer_map (r.out, &b, GST_MAP_READ);
    bool kept_intact = true;
    for (int y = 0; y < img_.rows && kept_intact; y++)
      kept_intact = memcmp (a.data + y * GST_ROUND_UP_4 (img_.cols), img_.ptr (y),
          img_.cols) == 0;
    EXPECT_TRUE (kept_intact) << "the input buffer was written to";
    const bool out_changed = a.size != b.size || memcmp (a.data, b.data, a.size) != 0;
    EXPECT_EQ (out_changed, (bool) draw);
    if (draw) {
      /* The first corner's black square. */
      const Quad &q = r.message_tags.at (0);
      const int x = (int) std::lround (q.corners[0]), y = (int) std::lround (q.corners[1]);
      EXPECT_EQ (b.data[y * GST_ROUND_UP_4 (img_.cols) + x], 0);
    }
    gst_buffer_unmap (kept, &a);
    gst_buffer_unmap (r.out, &b);
    gst_buffer_unref (kept);
  }
}

TEST_F (ApriltagLayouts, BlurWithoutDecimationLeavesTheFrameAlone)
{
  Detector det (gray_caps (img_.cols, img_.rows));
  g_object_set (det.element (), "decimate", 1.0, "blur", 0.8, NULL);
  GstBuffer *in = gray_buffer (img_, GST_ROUND_UP_4 (img_.cols), false);
  GstBuffer *kept = gst_buffer_ref (in);
  FrameResult r;
  det.run (in, &r);
  EXPECT_FALSE (r.message_tags.empty ());
  GstMapInfo a;
  gst_buffer_map (kept, &a, GST_MAP_READ);
  bool intact = true;
  for (int y = 0; y < img_.rows && intact; y++)
    intact = memcmp (a.data + y * GST_ROUND_UP_4 (img_.cols), img_.ptr (y), img_.cols) == 0;
  gst_buffer_unmap (kept, &a);
  gst_buffer_unref (kept);
  EXPECT_TRUE (intact);
}

TEST_F (ApriltagLayouts, PropertiesChangeWhilePlaying)
{
  Detector det (gray_caps (img_.cols, img_.rows));
  auto push = [&]() {
    FrameResult r;
    det.run (gray_buffer (img_, GST_ROUND_UP_4 (img_.cols), false), &r);
    return r.message_tags.size ();
  };
  EXPECT_EQ (push (), reference_.size ());
  gst_util_set_object_arg (G_OBJECT (det.element ()), "family", "tag25h9");
  EXPECT_EQ (push (), 0u);
  g_object_set (det.element (), "family", 0 /* tag36h11 */ , "min-margin", 255.0, NULL);
  EXPECT_EQ (push (), 0u);
  g_object_set (det.element (), "min-margin", 0.0, "threads", 2, "decimate", 1.5, NULL);
  EXPECT_GE (push (), reference_.size () - 1);
  g_object_set (det.element (), "threads", 1, "decimate", 2.0, NULL);
  EXPECT_EQ (push (), reference_.size ());
}

TEST_F (ApriltagLayouts, RestartsAfterStopWithTheSameResults)
{
  Detector det (gray_caps (img_.cols, img_.rows));
  for (int round = 0; round < 3; round++) {
    FrameResult r;
    det.run (gray_buffer (img_, GST_ROUND_UP_4 (img_.cols), false), &r);
    expect_same (r.message_tags);
    ASSERT_EQ (gst_element_set_state (det.element (), GST_STATE_NULL),
        GST_STATE_CHANGE_SUCCESS);
    ASSERT_NE (gst_element_set_state (det.element (), GST_STATE_PLAYING),
        GST_STATE_CHANGE_FAILURE);
    gst_harness_set_src_caps_str (det.harness (), gray_caps (img_.cols, img_.rows).c_str ());
  }
}

/* Properties set from another thread while frames stream: the detector is
 * rebuilt between frames, never under a detection. */
TEST_F (ApriltagLayouts, PropertiesSetFromAnotherThreadWhileStreaming)
{
  Detector det (gray_caps (img_.cols, img_.rows));
  std::atomic<bool> stop {false};
  GstElement *e = det.element ();
  std::thread setter ([&]() {
    const char *families[] = {"tag16h5", "tag36h11", "tag25h9"};
    for (int i = 0; !stop; i++) {
      gst_util_set_object_arg (G_OBJECT (e), "family", families[i % 3]);
      g_object_set (e, "decimate", (i % 2) ? 2.0 : 1.5, "threads", 1 + i % 3, "max-hamming",
          i % 3, "draw", (gboolean) (i % 2), NULL);
      g_usleep (500);
    }
  });
  for (int i = 0; i < 20; i++) {
    FrameResult r;
    det.run (gray_buffer (img_, GST_ROUND_UP_4 (img_.cols), false), &r);
    EXPECT_TRUE (r.have_message);
    EXPECT_EQ (r.roi_params.size (), r.message_structs.size ());
  }
  stop = true;
  setter.join ();
  /* Back to the defaults: the same tags as ever. */
  g_object_set (e, "family", 0, "decimate", 2.0, "threads", 1, "max-hamming", 2, "draw",
      FALSE, NULL);
  FrameResult r;
  det.run (gray_buffer (img_, GST_ROUND_UP_4 (img_.cols), false), &r);
  expect_same (r.message_tags);
}

TEST (ApriltagSwatbotics, EveryPhotoHasADetection)
{
  REQUIRE_DATA (dir, "apriltag/swatbotics");
  std::vector<std::string> images;
  for (const char *sub : {"/clipboard", "/hallway"})
    for (const char *ext : {".png", ".jpg"})
      for (const std::string &p : files_with_suffix (dir + sub, ext))
        images.push_back (p);
  ASSERT_GE (images.size (), 10u);
  for (const std::string &path : images) {
    const cv::Mat img = load_gray (path);
    ASSERT_FALSE (img.empty ()) << path;
    Detector det (gray_caps (img.cols, img.rows));
    FrameResult r;
    det.run (gray_buffer (img, GST_ROUND_UP_4 (img.cols), false), &r);
    EXPECT_GE (r.message_tags.size (), 1u) << path;
  }
}

/* ---- properties ------------------------------------------------------------- */

int glib_warnings = 0;

void
count_warning (const gchar *, GLogLevelFlags, const gchar *, gpointer)
{
  glib_warnings++;
}

TEST (ApriltagProperties, DefaultsAndRoundTrip)
{
  GstElement *e = gst_element_factory_make ("apriltag", nullptr);
  ASSERT_NE (e, nullptr);
  gint family = -1, threads = 0, max_hamming = 0;
  gdouble decimate = 0, blur = -1, min_margin = -1;
  gboolean refine = FALSE, draw = TRUE, send = FALSE;
  g_object_get (e, "family", &family, "decimate", &decimate, "blur", &blur, "threads",
      &threads, "refine-edges", &refine, "max-hamming", &max_hamming, "min-margin",
      &min_margin, "draw", &draw, "send-detections", &send, NULL);
  EXPECT_EQ (family, 0);
  EXPECT_DOUBLE_EQ (decimate, 2.0);
  EXPECT_DOUBLE_EQ (blur, 0.0);
  EXPECT_EQ (threads, 1);
  EXPECT_TRUE (refine);
  EXPECT_EQ (max_hamming, 2);
  EXPECT_DOUBLE_EQ (min_margin, 0.0);
  EXPECT_FALSE (draw);
  EXPECT_TRUE (send);

  /* Every family the library ships, by name as gst-launch gives it. */
  for (const char *name : {"tag36h11", "tag36h10", "tag25h9", "tag16h5", "tagCircle21h7",
          "tagCircle49h12", "tagCustom48h12", "tagStandard41h12", "tagStandard52h13"}) {
    gst_util_set_object_arg (G_OBJECT (e), "family", name);
    gint got = -1;
    g_object_get (e, "family", &got, NULL);
    GEnumClass *k = (GEnumClass *) g_type_class_ref (g_type_from_name ("GstApriltagFamily"));
    GEnumValue *ev = g_enum_get_value (k, got);
    ASSERT_NE (ev, nullptr);
    EXPECT_STREQ (ev->value_nick, name);
    g_type_class_unref (k);
  }

  g_object_set (e, "decimate", 1.5, "blur", -0.8, "threads", 4, "refine-edges", FALSE,
      "max-hamming", 1, "min-margin", 30.0, "draw", TRUE, "send-detections", FALSE, NULL);
  g_object_get (e, "decimate", &decimate, "blur", &blur, "threads", &threads, "refine-edges",
      &refine, "max-hamming", &max_hamming, "min-margin", &min_margin, "draw", &draw,
      "send-detections", &send, NULL);
  EXPECT_DOUBLE_EQ (decimate, 1.5);
  EXPECT_DOUBLE_EQ (blur, -0.8);
  EXPECT_EQ (threads, 4);
  EXPECT_FALSE (refine);
  EXPECT_EQ (max_hamming, 1);
  EXPECT_DOUBLE_EQ (min_margin, 30.0);
  EXPECT_TRUE (draw);
  EXPECT_FALSE (send);
  gst_object_unref (e);
}

TEST (ApriltagProperties, InvalidValuesAreRejectedWithAWarning)
{
  Detector det (gray_caps (64, 48));
  GstElement *e = det.element ();
  /* In range for GLib but not for the library: the element's own warning. */
  g_object_set (e, "decimate", 2.5, NULL);
  gdouble decimate = 0;
  g_object_get (e, "decimate", &decimate, NULL);
  EXPECT_DOUBLE_EQ (decimate, 2.0);
  EXPECT_NE (det.warnings_text ().find ("decimate"), std::string::npos);

  /* Out of the declared ranges: GLib refuses them with a warning. */
  const guint handler = g_log_set_handler ("GLib-GObject", G_LOG_LEVEL_WARNING, count_warning,
      nullptr);
  glib_warnings = 0;
  g_object_set (e, "threads", 0, NULL);
  g_object_set (e, "max-hamming", 4, NULL);
  g_object_set (e, "decimate", 9.0, NULL);
  g_object_set (e, "min-margin", -1.0, NULL);
  g_object_set (e, "family", 42, NULL);
  g_log_remove_handler ("GLib-GObject", handler);
  EXPECT_EQ (glib_warnings, 5);
  gint threads = 0, max_hamming = 0, family = -1;
  gdouble min_margin = -1;
  g_object_get (e, "threads", &threads, "max-hamming", &max_hamming, "decimate", &decimate,
      "min-margin", &min_margin, "family", &family, NULL);
  EXPECT_EQ (threads, 1);
  EXPECT_EQ (max_hamming, 2);
  EXPECT_DOUBLE_EQ (decimate, 2.0);
  EXPECT_DOUBLE_EQ (min_margin, 0.0);
  EXPECT_EQ (family, 0);
}

TEST (ApriltagProperties, RejectedBeforeThereIsABusArePostedAtStart)
{
  GstElement *e = gst_element_factory_make ("apriltag", nullptr);
  ASSERT_NE (e, nullptr);
  gst_object_ref_sink (e);
  g_object_set (e, "decimate", 3.3, NULL);
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (e, bus);
  gst_element_set_state (e, GST_STATE_PAUSED);
  GstMessage *m = gst_bus_pop_filtered (bus, GST_MESSAGE_WARNING);
  ASSERT_NE (m, nullptr);
  GError *err = nullptr;
  gst_message_parse_warning (m, &err, nullptr);
  EXPECT_NE (std::string (err->message).find ("decimate"), std::string::npos) << err->message;
  g_error_free (err);
  gst_message_unref (m);
  gst_element_set_state (e, GST_STATE_NULL);
  gst_element_set_bus (e, nullptr);
  gst_object_unref (bus);
  gst_object_unref (e);
}

TEST (ApriltagProperties, HugeDecodeTablesAreCappedWithAWarning)
{
  Detector det (gray_caps (64, 48));
  gst_util_set_object_arg (G_OBJECT (det.element ()), "family", "tagStandard52h13");
  cv::Mat flat (48, 64, CV_8UC1, cv::Scalar (128));
  FrameResult r;
  det.run (gray_buffer (flat, 64, false), &r);
  EXPECT_TRUE (r.have_message);
  const std::string w = det.warnings_text ();
  EXPECT_NE (w.find ("1 bit(s)"), std::string::npos) << w;
}

/* ---- upstream through queue ! videoconvert ! tee ---------------------------- */

struct Seen {
  GMutex lock;
  int events = 0;
  int boxes_total = 0;
  guint width = 0;
};

GstPadProbeReturn
on_upstream_event (GstPad *, GstPadProbeInfo * info, gpointer data)
{
  auto *seen = static_cast<Seen *> (data);
  GstEvent *e = GST_PAD_PROBE_INFO_EVENT (info);
  if (gst_ae_event_is_detections (e)) {
    GstAeDetections d = {};
    if (gst_ae_detections_event_parse (e, &d, nullptr)) {
      g_mutex_lock (&seen->lock);
      seen->events++;
      seen->boxes_total += d.n_boxes;
      seen->width = d.frame_width;
      g_mutex_unlock (&seen->lock);
    }
    gst_ae_detections_clear (&d);
  }
  return GST_PAD_PROBE_OK;
}

TEST (ApriltagPipeline, EventReachesUpstreamThroughQueueVideoconvertTee)
{
  REQUIRE_DATA (dir, "apriltag/apriltag-test");
  for (const char *f : {"appsrc", "identity", "queue", "videoconvert", "tee", "fakesink"})
    if (!gst_element_factory_find (f))
      GTEST_SKIP () << f << " not available (system plugins off the path?)";
  const cv::Mat bgr = cv::imread (files_with_suffix (dir, ".jpg").at (1), cv::IMREAD_COLOR);
  ASSERT_FALSE (bgr.empty ());
  GError *err = nullptr;
  const std::string caps = "video/x-raw,format=BGR,width=" + std::to_string (bgr.cols) +
      ",height=" + std::to_string (bgr.rows) + ",framerate=30/1";
  const std::string launch = "appsrc name=src format=time caps=" + caps +
      " ! identity name=up ! queue ! videoconvert ! tee name=t ! queue ! apriltag name=at"
      " ! fakesink  t. ! queue ! fakesink";
  GstElement *pipeline = gst_parse_launch (launch.c_str (), &err);
  ASSERT_NE (pipeline, nullptr) << (err ? err->message : "");
  GstElement *src = gst_bin_get_by_name (GST_BIN (pipeline), "src");
  GstElement *up = gst_bin_get_by_name (GST_BIN (pipeline), "up");
  GstPad *up_src = gst_element_get_static_pad (up, "src");
  Seen seen;
  g_mutex_init (&seen.lock);
  gst_pad_add_probe (up_src, GST_PAD_PROBE_TYPE_EVENT_UPSTREAM, on_upstream_event, &seen,
      nullptr);
  ASSERT_NE (gst_element_set_state (pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  const int frames = 3;
  for (int i = 0; i < frames; i++) {
    const gsize row = (gsize) bgr.cols * 3, stride = GST_ROUND_UP_4 (row);
    GstBuffer *b = gst_buffer_new_allocate (nullptr, stride * bgr.rows, nullptr);
    GstMapInfo map;
    gst_buffer_map (b, &map, GST_MAP_WRITE);
    for (int y = 0; y < bgr.rows; y++)
      memcpy (map.data + y * stride, bgr.ptr (y), row);
    gst_buffer_unmap (b, &map);
    GST_BUFFER_PTS (b) = i * GST_SECOND / 30;
    GST_BUFFER_DURATION (b) = GST_SECOND / 30;
    GstFlowReturn ret = GST_FLOW_ERROR;
    g_signal_emit_by_name (src, "push-buffer", b, &ret);
    EXPECT_EQ (ret, GST_FLOW_OK);
    gst_buffer_unref (b);
  }
  GstFlowReturn ret = GST_FLOW_ERROR;
  g_signal_emit_by_name (src, "end-of-stream", &ret);
  GstBus *bus = gst_element_get_bus (pipeline);
  int message_boxes = 0;
  bool eos = false;
  while (!eos) {
    GstMessage *m = gst_bus_timed_pop_filtered (bus, 30 * GST_SECOND, (GstMessageType)
        (GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    ASSERT_NE (m, nullptr) << "timed out";
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR) {
      GError *e = nullptr;
      gst_message_parse_error (m, &e, nullptr);
      ADD_FAILURE () << e->message;
      g_error_free (e);
      eos = true;
    } else if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_EOS) {
      eos = true;
    } else if (gst_structure_has_name (gst_message_get_structure (m), "apriltag")) {
      const GValue *list = gst_structure_get_value (gst_message_get_structure (m),
          "detections");
      message_boxes += gst_value_list_get_size (list);
    }
    gst_message_unref (m);
  }
  GstElement *at = gst_bin_get_by_name (GST_BIN (pipeline), "at");
  GstPad *at_sink = gst_element_get_static_pad (at, "sink");
  if (GstCaps * negotiated = gst_pad_get_current_caps (at_sink)) {
    gchar *text = gst_caps_to_string (negotiated);
    std::printf ("videoconvert gave apriltag %s\n", text);
    g_free (text);
    gst_caps_unref (negotiated);
  }
  gst_object_unref (at_sink);
  gst_object_unref (at);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  EXPECT_EQ (seen.events, frames);
  EXPECT_EQ (seen.boxes_total, message_boxes);
  EXPECT_GE (message_boxes, frames * 15);  /* 18 per frame in this photo */
  EXPECT_EQ (seen.width, (guint) bgr.cols);
  gst_object_unref (bus);
  gst_object_unref (up_src);
  gst_object_unref (up);
  gst_object_unref (src);
  gst_object_unref (pipeline);
  g_mutex_clear (&seen.lock);
}

/* The whole loop: autoexposure upstream of queue ! videoconvert ! tee takes
 * the boxes of frame k into the metering of frame k + 1. Frames are pushed one
 * at a time; the apriltag message comes after its event has been delivered. */
TEST (ApriltagPipeline, AutoexposureUpstreamMetersTheTags)
{
  REQUIRE_DATA (dir, "apriltag/apriltag-test");
  for (const char *f : {"appsrc", "queue", "videoconvert", "tee", "fakesink", "autoexposure"})
    if (!gst_element_factory_find (f))
      GTEST_SKIP () << f << " not available";
  const cv::Mat img = load_gray (files_with_suffix (dir, ".jpg").at (1));
  GError *err = nullptr;
  const std::string launch = "appsrc name=src format=time caps=" +
      gray_caps (img.cols, img.rows) + " ! autoexposure algorithm=off message-interval=1"
      " ! queue ! videoconvert ! tee name=t ! queue ! apriltag ! fakesink  t. ! queue ! fakesink";
  GstElement *pipeline = gst_parse_launch (launch.c_str (), &err);
  ASSERT_NE (pipeline, nullptr) << (err ? err->message : "");
  GstElement *src = gst_bin_get_by_name (GST_BIN (pipeline), "src");
  GstBus *bus = gst_element_get_bus (pipeline);
  ASSERT_NE (gst_element_set_state (pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  const int frames = 3;
  std::vector<guint> tags_found, targets_metered;
  for (int i = 0; i < frames; i++) {
    GstBuffer *b = gray_buffer (img, GST_ROUND_UP_4 (img.cols), false);
    GST_BUFFER_PTS (b) = i * GST_SECOND / 30;
    GstFlowReturn ret = GST_FLOW_ERROR;
    g_signal_emit_by_name (src, "push-buffer", b, &ret);
    gst_buffer_unref (b);
    ASSERT_EQ (ret, GST_FLOW_OK);
    /* Both messages of this frame, in whichever order they come. */
    bool have_tags = false, have_targets = false;
    while (!have_tags || !have_targets) {
      GstMessage *m = gst_bus_timed_pop_filtered (bus, 30 * GST_SECOND, (GstMessageType)
          (GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
      ASSERT_NE (m, nullptr) << "timed out at frame " << i;
      ASSERT_NE (GST_MESSAGE_TYPE (m), GST_MESSAGE_ERROR);
      const GstStructure *s = gst_message_get_structure (m);
      if (gst_structure_has_name (s, "apriltag")) {
        tags_found.push_back (gst_value_list_get_size (gst_structure_get_value (s,
                    "detections")));
        have_tags = true;
      } else if (gst_structure_has_name (s, "autoexposure")) {
        guint n = G_MAXUINT;
        EXPECT_TRUE (gst_structure_get_uint (s, "targets", &n));
        targets_metered.push_back (n);
        have_targets = true;
      }
      gst_message_unref (m);
    }
  }
  GstFlowReturn ret = GST_FLOW_ERROR;
  g_signal_emit_by_name (src, "end-of-stream", &ret);
  gst_element_set_state (pipeline, GST_STATE_NULL);
  ASSERT_EQ (tags_found.size (), (size_t) frames);
  EXPECT_EQ (targets_metered.at (0), 0u);       /* nothing seen before the first frame */
  for (int i = 1; i < frames; i++) {
    EXPECT_GT (tags_found[i - 1], 10u);
    EXPECT_EQ (targets_metered.at (i), tags_found[i - 1]) << "frame " << i;
  }
  gst_object_unref (bus);
  gst_object_unref (src);
  gst_object_unref (pipeline);
}

/* The simulated camera's tag, under autoexposure, is found where the
 * simulator says it is (corners in the same order). */
TEST (ApriltagPipeline, FindsTheSimulatedTagWhereTheSimulatorPutsIt)
{
  for (const char *f : {"hdrsimsrc", "autoexposure", "queue", "fakesink"})
    if (!gst_element_factory_find (f))
      GTEST_SKIP () << f << " not available";
  GstElement *sim = gst_element_factory_make ("hdrsimsrc", nullptr);
  const bool has_target = g_object_class_find_property (G_OBJECT_GET_CLASS (sim), "target");
  gst_object_unref (gst_object_ref_sink (sim));
  if (!has_target)
    GTEST_SKIP () << "hdrsimsrc has no target property";
  GError *err = nullptr;
  GstElement *pipeline = gst_parse_launch ("hdrsimsrc num-buffers=12 is-live=false "
      "target=tag,size=0.3 ! video/x-raw,format=GRAY8,width=640,height=480 ! autoexposure "
      "! queue ! apriltag ! fakesink", &err);
  ASSERT_NE (pipeline, nullptr) << (err ? err->message : "");
  GstBus *bus = gst_element_get_bus (pipeline);
  ASSERT_NE (gst_element_set_state (pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  std::vector<Quad> truth (12), found (12);
  bool eos = false;
  while (!eos) {
    GstMessage *m = gst_bus_timed_pop_filtered (bus, 60 * GST_SECOND, (GstMessageType)
        (GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    ASSERT_NE (m, nullptr) << "timed out";
    ASSERT_NE (GST_MESSAGE_TYPE (m), GST_MESSAGE_ERROR);
    eos = GST_MESSAGE_TYPE (m) == GST_MESSAGE_EOS;
    const GstStructure *s = gst_message_get_structure (m);
    guint64 frame = G_MAXUINT64;
    if (s && gst_structure_get_uint64 (s, "frame", &frame) && frame < truth.size ()) {
      if (gst_structure_has_name (s, "hdrsimsrc-target")) {
        truth[frame] = quad_from_structure (s);
        truth[frame].id = 0;
      } else if (gst_structure_has_name (s, "apriltag")) {
        const GValue *list = gst_structure_get_value (s, "detections");
        if (gst_value_list_get_size (list) == 1)
          found[frame] = quad_from_structure (gst_value_get_structure
              (gst_value_list_get_value (list, 0)));
      }
    }
    gst_message_unref (m);
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  int matched = 0;
  double worst = 0;
  for (size_t i = 0; i < truth.size (); i++) {
    if (found[i].id != 0)
      continue;
    const double e = corner_error (truth[i], found[i]);
    worst = std::max (worst, e);
    matched += e <= 1.5;
  }
  std::printf ("simulated tag found in %d of %zu frames, worst corner error %.2f px\n", matched,
      truth.size (), worst);
  EXPECT_GE (matched, 11);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
}

/* The loop closed in one gst-launch line: apriltag's boxes travel upstream to
 * autoexposure algorithm=detection-focus, which exposes for the dark tag. */
TEST (ApriltagPipeline, DetectionFocusClosesTheLoop)
{
  for (const char *f : {"hdrsimsrc", "autoexposure", "queue", "fakesink"})
    if (!gst_element_factory_find (f))
      GTEST_SKIP () << f << " not available";
  GError *err = nullptr;
  /* A shaded tag (white 0.04) below a window the sun rises behind by 8 stops:
   * the frame's mean soon is not the tag's. */
  /* Live, as a camera is: a non-live source would run the queue full, and the
   * boxes would come back older than detection-timeout and be dropped. */
  /* The detector must keep up with the live frames, or its boxes come back
   * too old: under ASan (full malloc stacks) it takes ~0.1 s a frame, so the
   * camera runs slower there; the scenario counts frames, not seconds. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  const char *framerate = "4/1";
#else
  const char *framerate = "30/1";
#endif
  const std::string launch = std::string ("hdrsimsrc num-buffers=60 is-live=true "
      "target=\"tag,x=0.24,y=0.62,size=0.15,irradiance=0.05\" "
      "illumination=\"sunrise,layer=daylight,frames=30,stops=8,start=5\" ! "
      "video/x-raw,format=GRAY8,width=640,height=480,framerate=") + framerate + " ! "
      "autoexposure algorithm=detection-focus target=0.4 ! queue ! apriltag ! fakesink";
  GstElement *pipeline = gst_parse_launch (launch.c_str (), &err);
  ASSERT_NE (pipeline, nullptr) << (err ? err->message : "");
  GstBus *bus = gst_element_get_bus (pipeline);
  ASSERT_NE (gst_element_set_state (pipeline, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
  guint frames_with_targets = 0, last_targets = 0;
  double last_metric = 0.0, last_mean = 0.0;
  bool eos = false;
  while (!eos) {
    GstMessage *m = gst_bus_timed_pop_filtered (bus, 60 * GST_SECOND, (GstMessageType)
        (GST_MESSAGE_EOS | GST_MESSAGE_ERROR | GST_MESSAGE_ELEMENT));
    ASSERT_NE (m, nullptr) << "timed out";
    ASSERT_NE (GST_MESSAGE_TYPE (m), GST_MESSAGE_ERROR);
    eos = GST_MESSAGE_TYPE (m) == GST_MESSAGE_EOS;
    const GstStructure *s = gst_message_get_structure (m);
    if (s && gst_structure_has_name (s, "autoexposure")) {
      gst_structure_get_uint (s, "targets", &last_targets);
      gst_structure_get_double (s, "metric", &last_metric);
      gst_structure_get_double (s, "mean", &last_mean);
      frames_with_targets += last_targets > 0;
    }
    gst_message_unref (m);
  }
  gst_element_set_state (pipeline, GST_STATE_NULL);
  std::printf ("detection-focus: targets in %u of 60 frames; last masked mean %.3f, frame "
      "mean %.3f\n", frames_with_targets, last_metric, last_mean);
  EXPECT_GE (frames_with_targets, 40u);
  EXPECT_EQ (last_targets, 1u);
  /* The tag's neighbourhood is at the target, the frame well above it. */
  EXPECT_NEAR (last_metric, 0.4, 0.4 * 0.1);
  EXPECT_GT (last_mean, last_metric);
  gst_object_unref (bus);
  gst_object_unref (pipeline);
}

}  // namespace

/* The pipeline test needs queue, tee, videoconvert and appsrc: the system
 * plugins join this build's plugin, in a registry of this test's own (the
 * other element tests keep theirs holding only this build). */
static void
add_system_plugins_to_environment ()
{
  const char *system_dir = g_getenv ("GST_PLUGIN_SYSTEM_DIR");
  if (system_dir != nullptr && *system_dir != '\0') {
    const char *path = g_getenv ("GST_PLUGIN_PATH_1_0");
    const std::string joined = path && *path ?
        std::string (path) + G_SEARCHPATH_SEPARATOR_S + system_dir : std::string (system_dir);
    g_setenv ("GST_PLUGIN_PATH_1_0", joined.c_str (), TRUE);
  }
  const char *registry = g_getenv ("GST_REGISTRY_1_0");
  if (registry != nullptr && g_str_has_suffix (registry, ".bin")) {
    std::string own (registry, strlen (registry) - 4);
    own += "-apriltag.bin";
    g_setenv ("GST_REGISTRY_1_0", own.c_str (), TRUE);
  }
}

int
main (int argc, char **argv)
{
  add_system_plugins_to_environment ();
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
