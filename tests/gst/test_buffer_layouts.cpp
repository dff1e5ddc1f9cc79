/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Buffers whose GstVideoMeta does not fit their memory, into every element
 * that reads frames: each must warn once and pass the buffer on untouched,
 * never read outside it. apriltag used to hand such a layout to libapriltag
 * as it came (a stride of 4096 on a 64×48 frame crashed in
 * apriltag_detector_detect; smaller and negative strides read outside the
 * buffer without a sound). */
#include <cstring>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>

namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;

struct Layout {
  const char *name;
  gsize memory;   /* bytes actually allocated */
  gsize offset;   /* of the meta's plane 0 */
  gint stride;
};

/* Each too big for its memory, in a different way. */
const Layout kBadLayouts[] = {
  {"stride 4096", kWidth * kHeight, 0, 4096},
  {"stride 100000", kWidth * kHeight, 0, 100000},
  {"stride 80 on 64 wide, memory for 64", kWidth * kHeight, 0, 80},
  {"negative stride", kWidth * kHeight, 0, -kWidth},
  {"negative stride from the last row", kWidth * kHeight, kWidth * (kHeight - 1), -kWidth},
  {"offset beyond the memory", kWidth * kHeight, kWidth * kHeight + 1, kWidth},
  {"offset one row short", kWidth * kHeight, kWidth, kWidth},
  /* offset + the rows wraps round to 0: a sum, unchecked, says it fits. */
  {"offset that wraps round", kWidth * kHeight,
      G_MAXSIZE - (gsize) kWidth * (kHeight - 1) - kWidth + 1, kWidth},
};

/* A GRAY8 frame of exactly @l.memory bytes (ASan sees one byte past it),
 * carrying a video meta with @l's offset and stride. */
GstBuffer *
bad_buffer (const Layout & l)
{
  GstBuffer *b = gst_buffer_new_allocate (nullptr, l.memory, nullptr);
  GstMapInfo map;
  gst_buffer_map (b, &map, GST_MAP_WRITE);
  for (gsize i = 0; i < map.size; i++)
    map.data[i] = (guint8) (i * 7);
  gst_buffer_unmap (b, &map);
  gsize offset[GST_VIDEO_MAX_PLANES] = { l.offset };
  gint stride[GST_VIDEO_MAX_PLANES] = { l.stride };
  gst_buffer_add_video_meta_full (b, GST_VIDEO_FRAME_FLAG_NONE, GST_VIDEO_FORMAT_GRAY8,
      kWidth, kHeight, 1, offset, stride);
  GST_BUFFER_PTS (b) = 0;
  GST_BUFFER_DURATION (b) = GST_SECOND / 30;
  return b;
}

bool
same_bytes (GstBuffer * a, GstBuffer * b)
{
  GstMapInfo ma, mb;
  gst_buffer_map (a, &ma, GST_MAP_READ);
  gst_buffer_map (b, &mb, GST_MAP_READ);
  const bool same = ma.size == mb.size && memcmp (ma.data, mb.data, ma.size) == 0;
  gst_buffer_unmap (a, &ma);
  gst_buffer_unmap (b, &mb);
  return same;
}

/* Pushes three buffers of layout @l into @element and checks each comes out
 * with its bytes as they were and no detection on it, with one warning in
 * all that says they pass through. */
void
expect_passed_with_one_warning (const char *element, const Layout & l)
{
  GstElementFactory *f = gst_element_factory_find (element);
  if (!f)
    GTEST_SKIP () << element << " is not built";
  gst_object_unref (f);
  SCOPED_TRACE (std::string (element) + ", " + l.name);

  GstHarness *h = gst_harness_new (element);
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  gst_harness_set_src_caps_str (h, "video/x-raw,format=GRAY8,width=64,height=48,"
      "framerate=30/1");
  for (int i = 0; i < 3; i++) {
    GstBuffer *in = bad_buffer (l);
    GST_BUFFER_PTS (in) = i * GST_SECOND / 30;
    GstBuffer *copy = gst_buffer_copy_deep (in);
    ASSERT_EQ (gst_harness_push (h, in), GST_FLOW_OK);
    GstBuffer *out = gst_harness_pull (h);
    ASSERT_NE (out, nullptr);
    EXPECT_TRUE (same_bytes (out, copy));
    EXPECT_EQ (gst_buffer_get_meta (out, GST_VIDEO_REGION_OF_INTEREST_META_API_TYPE), nullptr);
    gst_buffer_unref (copy);
    gst_buffer_unref (out);
  }
  int passing = 0;
  std::string texts;
  while (GstMessage * m = gst_bus_pop (bus)) {
    if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING) {
      GError *err = nullptr;
      gst_message_parse_warning (m, &err, nullptr);
      texts += std::string (err->message) + "\n";
      if (strstr (err->message, "such buffers pass through"))
        passing++;
      g_error_free (err);
    }
    gst_message_unref (m);
  }
  EXPECT_EQ (passing, 1) << texts;
  gst_element_set_bus (h->element, nullptr);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}

class BadLayout : public ::testing::TestWithParam<Layout> {};

TEST_P (BadLayout, ApriltagPassesItUnsearched)
{
  expect_passed_with_one_warning ("apriltag", GetParam ());
}

TEST_P (BadLayout, ApriltagWithBlurAndDrawPassesItUnsearched)
{
  /* Drawing maps for writing; blur without decimation copies the plane. */
  GstElementFactory *f = gst_element_factory_find ("apriltag");
  if (!f)
    GTEST_SKIP () << "apriltag is not built";
  gst_object_unref (f);
  /* Set through the harness's element below: a fresh one per case. */
  const Layout l = GetParam ();
  GstHarness *h = gst_harness_new_parse ("apriltag decimate=1 blur=0.8 draw=true");
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  gst_harness_set_src_caps_str (h, "video/x-raw,format=GRAY8,width=64,height=48,"
      "framerate=30/1");
  GstBuffer *in = bad_buffer (l);
  GstBuffer *copy = gst_buffer_copy_deep (in);
  ASSERT_EQ (gst_harness_push (h, in), GST_FLOW_OK);
  GstBuffer *out = gst_harness_pull (h);
  ASSERT_NE (out, nullptr);
  EXPECT_TRUE (same_bytes (out, copy)) << l.name;
  gst_buffer_unref (copy);
  gst_buffer_unref (out);
  int warnings = 0;
  while (GstMessage * m = gst_bus_pop_filtered (bus, GST_MESSAGE_WARNING)) {
    warnings++;
    gst_message_unref (m);
  }
  EXPECT_GE (warnings, 1) << l.name;
  gst_element_set_bus (h->element, nullptr);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}

TEST_P (BadLayout, AutoexposurePassesItUnmetered)
{
  expect_passed_with_one_warning ("autoexposure", GetParam ());
}

/* A downstream pool whose buffers carry @layout's video meta: what
 * hdrsimsrc, which renders into downstream's buffers, is given. */
struct BadPool {
  GstBufferPool parent;
  Layout layout;
};
struct BadPoolClass {
  GstBufferPoolClass parent_class;
};
G_DEFINE_TYPE (BadPool, bad_pool, GST_TYPE_BUFFER_POOL)

GstFlowReturn
bad_pool_alloc (GstBufferPool * pool, GstBuffer ** buf, GstBufferPoolAcquireParams *)
{
  *buf = bad_buffer (((BadPool *) pool)->layout);
  return GST_FLOW_OK;
}

void
bad_pool_class_init (BadPoolClass * klass)
{
  GST_BUFFER_POOL_CLASS (klass)->alloc_buffer = bad_pool_alloc;
}

void
bad_pool_init (BadPool *)
{
}

GstPadProbeReturn
offer_bad_pool (GstPad *, GstPadProbeInfo * info, gpointer data)
{
  GstQuery *q = GST_PAD_PROBE_INFO_QUERY (info);
  if (GST_QUERY_TYPE (q) == GST_QUERY_ALLOCATION) {
    BadPool *pool = (BadPool *) g_object_new (bad_pool_get_type (), NULL);
    pool->layout = *(const Layout *) data;
    gst_query_add_allocation_pool (q, GST_BUFFER_POOL (pool), kWidth * kHeight, 0, 0);
    gst_query_add_allocation_meta (q, GST_VIDEO_META_API_TYPE, NULL);
    gst_object_unref (pool);
  }
  return GST_PAD_PROBE_OK;
}

TEST_P (BadLayout, HdrsimsrcRendersIntoBuffersOfItsOwn)
{
  GstElementFactory *f = gst_element_factory_find ("hdrsimsrc");
  if (!f)
    GTEST_SKIP () << "hdrsimsrc is not built";
  gst_object_unref (f);
  static Layout layout;
  layout = GetParam ();
  GstHarness *h = gst_harness_new ("hdrsimsrc");
  g_object_set (h->element, "is-live", FALSE, NULL);
  GstBus *bus = gst_bus_new ();
  gst_element_set_bus (h->element, bus);
  GstPad *src = gst_element_get_static_pad (h->element, "src");
  gst_pad_add_probe (src, GST_PAD_PROBE_TYPE_QUERY_DOWNSTREAM, offer_bad_pool, &layout, NULL);
  gst_object_unref (src);
  gst_harness_set_sink_caps_str (h, "video/x-raw,format=GRAY8,width=64,height=48,"
      "framerate=30/1");
  gst_harness_play (h);
  for (int i = 0; i < 3; i++) {
    GstBuffer *out = gst_harness_pull (h);
    ASSERT_NE (out, nullptr) << layout.name;
    /* Rendered into a buffer of the source's own, not the pool's. */
    EXPECT_EQ (gst_buffer_get_video_meta (out), nullptr) << layout.name;
    EXPECT_GE (gst_buffer_get_size (out), (gsize) kWidth * kHeight);
    gst_buffer_unref (out);
  }
  int warnings = 0, errors = 0;
  while (GstMessage * m = gst_bus_pop (bus)) {
    warnings += GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING;
    errors += GST_MESSAGE_TYPE (m) == GST_MESSAGE_ERROR;
    gst_message_unref (m);
  }
  EXPECT_EQ (warnings, 1) << layout.name;
  EXPECT_EQ (errors, 0) << layout.name;
  gst_element_set_bus (h->element, nullptr);
  gst_object_unref (bus);
  gst_harness_teardown (h);
}

INSTANTIATE_TEST_SUITE_P (Layouts, BadLayout, ::testing::ValuesIn (kBadLayouts),
    [](const ::testing::TestParamInfo<Layout> &p) {
      std::string n;
      for (const char *c = p.param.name; *c; c++)
        n += g_ascii_isalnum (*c) ? *c : '_';
      return n;
    });

/* The layouts that fit are still searched and metered: the check refuses
 * only what does not fit. */
TEST (GoodLayout, PaddedStrideAndOffsetAreRead)
{
  const gsize stride = 80, offset = 16;
  const Layout l = {"padded", offset + stride * (kHeight - 1) + kWidth, offset, (gint) stride};
  for (const char *element : {"apriltag", "autoexposure"}) {
    GstElementFactory *f = gst_element_factory_find (element);
    if (!f)
      continue;
    gst_object_unref (f);
    GstHarness *h = gst_harness_new (element);
    GstBus *bus = gst_bus_new ();
    gst_element_set_bus (h->element, bus);
    gst_harness_set_src_caps_str (h, "video/x-raw,format=GRAY8,width=64,height=48,"
        "framerate=30/1");
    ASSERT_EQ (gst_harness_push (h, bad_buffer (l)), GST_FLOW_OK);
    gst_buffer_unref (gst_harness_pull (h));
    bool passed_through = false, reported = false;
    while (GstMessage * m = gst_bus_pop (bus)) {
      if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_WARNING) {
        GError *err = nullptr;
        gst_message_parse_warning (m, &err, nullptr);
        passed_through = passed_through || strstr (err->message, "such buffers pass through");
        g_error_free (err);
      } else if (GST_MESSAGE_TYPE (m) == GST_MESSAGE_ELEMENT) {
        reported = true;
      }
      gst_message_unref (m);
    }
    EXPECT_FALSE (passed_through) << element;
    EXPECT_TRUE (reported) << element;
    gst_element_set_bus (h->element, nullptr);
    gst_object_unref (bus);
    gst_harness_teardown (h);
  }
}

}  // namespace

int
main (int argc, char **argv)
{
  gst_init (&argc, &argv);
  ::testing::InitGoogleTest (&argc, argv);
  return RUN_ALL_TESTS ();
}
