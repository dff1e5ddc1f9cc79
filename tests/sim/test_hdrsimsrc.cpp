/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* The hdrsimsrc element in a GstHarness: caps, meta, latency, properties. */
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "autoexposure/exposure_settings.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/paper_cases.h"
#include "gst/autoexposure/frame-settings-meta.h"
#include "stack_dir.h"

namespace sim = autoexposure::sim;

namespace {

class GstEnvironment : public ::testing::Environment
{
public:
	void SetUp() override { gst_init(nullptr, nullptr); }
};

[[maybe_unused]] ::testing::Environment *const gst_env =
	::testing::AddGlobalTestEnvironment(new GstEnvironment);

/* A non-live source as fast as the harness pulls: deterministic content. */
GstHarness *new_harness(const char *caps = nullptr, bool live = false)
{
	GstHarness *h = gst_harness_new("hdrsimsrc");
	g_object_set(h->element, "is-live", live ? TRUE : FALSE, NULL);
	if (caps)
		gst_harness_set_sink_caps_str(h, caps);
	return h;
}

double buffer_mean16(GstBuffer *buf)
{
	GstMapInfo map;
	if (!gst_buffer_map(buf, &map, GST_MAP_READ))
		return -1.0;
	double sum = 0.0;
	for (gsize i = 0; i + 1 < map.size; i += 2)
		sum += GST_READ_UINT16_LE(map.data + i);
	gst_buffer_unmap(buf, &map);
	return sum / (map.size / 2);
}

double buffer_mean(GstBuffer *buf)
{
	GstMapInfo map;
	if (!gst_buffer_map(buf, &map, GST_MAP_READ))
		return -1.0;
	double sum = 0.0;
	for (gsize i = 0; i < map.size; i++)
		sum += map.data[i];
	gst_buffer_unmap(buf, &map);
	return sum / map.size;
}

std::vector<guint8> buffer_bytes(GstBuffer *buf)
{
	GstMapInfo map;
	gst_buffer_map(buf, &map, GST_MAP_READ);
	std::vector<guint8> v(map.data, map.data + map.size);
	gst_buffer_unmap(buf, &map);
	return v;
}

GstStructure *negotiated_structure(GstHarness *h, GstCaps **caps)
{
	*caps = gst_pad_get_current_caps(h->sinkpad);
	return *caps ? gst_caps_get_structure(*caps, 0) : nullptr;
}

/* What an hdrsimsrc posts when it fails to start on @p scene: message and debug text. */
struct StartError {
	bool failed = false;
	std::string message, debug;
};

StartError start_error(const std::string &scene, const char *stack_mode = "nearest")
{
	GstElement *e = gst_element_factory_make("hdrsimsrc", nullptr);
	GstBus *bus = gst_bus_new();
	gst_element_set_bus(e, bus);
	gst_util_set_object_arg(G_OBJECT(e), "stack-mode", stack_mode);
	g_object_set(e, "scene", scene.c_str(), NULL);
	StartError r;
	r.failed = gst_element_set_state(e, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE;
	if (GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
		GError *err = nullptr;
		gchar *debug = nullptr;
		gst_message_parse_error(msg, &err, &debug);
		r.message = err->message;
		r.debug = debug ? debug : "";
		g_error_free(err);
		g_free(debug);
		gst_message_unref(msg);
	}
	gst_element_set_state(e, GST_STATE_NULL);
	gst_element_set_bus(e, nullptr);
	gst_object_unref(bus);
	gst_object_unref(e);
	return r;
}

} /* namespace */

TEST(HdrSimSrc, FixatesToDefaults)
{
	GstHarness *h = new_harness();
	gst_harness_play(h);
	GstBuffer *buf = gst_harness_pull(h);
	ASSERT_TRUE(buf);

	GstCaps *caps;
	GstStructure *s = negotiated_structure(h, &caps);
	ASSERT_TRUE(s);
	int w = 0, hgt = 0, n = 0, d = 0;
	EXPECT_STREQ(gst_structure_get_string(s, "format"), "GRAY8");
	EXPECT_TRUE(gst_structure_get_int(s, "width", &w));
	EXPECT_TRUE(gst_structure_get_int(s, "height", &hgt));
	EXPECT_TRUE(gst_structure_get_fraction(s, "framerate", &n, &d));
	EXPECT_EQ(w, 640);
	EXPECT_EQ(hgt, 480);
	EXPECT_EQ(n, 30);
	EXPECT_EQ(d, 1);
	EXPECT_EQ(gst_buffer_get_size(buf), 640u * 480u);
	EXPECT_EQ(GST_BUFFER_PTS(buf), 0u);
	EXPECT_EQ(GST_BUFFER_DURATION(buf), GST_SECOND / 30);

	gst_caps_unref(caps);
	gst_buffer_unref(buf);
	gst_harness_teardown(h);
}

TEST(HdrSimSrc, MetaOnEveryBuffer)
{
	GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1");
	g_object_set(h->element, "exposure", 5000.0, "gain", 3.0, "focus", 0.25, NULL);
	gst_harness_play(h);
	for (int i = 0; i < 20; i++) {
		GstBuffer *buf = gst_harness_pull(h);
		ASSERT_TRUE(buf);
		GstAeFrameSettingsMeta *meta = gst_buffer_get_ae_frame_settings_meta(buf);
		ASSERT_TRUE(meta) << "buffer " << i;
		EXPECT_DOUBLE_EQ(meta->exposure_us, 5000.0);
		EXPECT_DOUBLE_EQ(meta->gain_db, 3.0);
		EXPECT_DOUBLE_EQ(meta->focus, 0.25);
		EXPECT_TRUE(meta->flags & GST_AE_FRAME_SETTINGS_FLAG_FROM_SOURCE);
		EXPECT_EQ(meta->bit_depth, 8u) << "GRAY8";
		EXPECT_EQ(GST_BUFFER_OFFSET(buf), guint64(i));
		EXPECT_EQ(GST_BUFFER_PTS(buf), gst_util_uint64_scale(i, GST_SECOND, 30));
		gst_buffer_unref(buf);
	}
	gst_harness_teardown(h);
}

/*
 * Live, on the harness's test clock: each frame waits for the clock, so the
 * test decides exactly what is written between frames. An exposure written
 * after frame k has been received appears in frame k + control-delay.
 */
TEST(HdrSimSrc, ExposureTakesEffectAfterControlDelay)
{
	for (guint delay : { 1u, 2u, 4u }) {
		GstHarness *h = new_harness("video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1", true);
		gst_harness_use_testclock(h);
		/* Short exposures and 16 bits: nothing clips, the mean is linear in exposure. */
		g_object_set(h->element, "control-delay", delay, "exposure", 200.0, "bit-depth", 16, NULL);
		gst_harness_play(h);

		const int k = 3;
		std::vector<double> exposure, mean;
		for (int i = 0; i < 12; i++) {
			ASSERT_TRUE(gst_harness_crank_single_clock_wait(h)) << "frame " << i;
			GstBuffer *buf = gst_harness_pull(h);
			ASSERT_TRUE(buf);
			GstAeFrameSettingsMeta *meta = gst_buffer_get_ae_frame_settings_meta(buf);
			ASSERT_TRUE(meta);
			exposure.push_back(meta->exposure_us);
			mean.push_back(buffer_mean16(buf));
			gst_buffer_unref(buf);
			if (i == k)
				g_object_set(h->element, "exposure", 50.0, NULL);
		}
		for (int i = 0; i < 12; i++) {
			const double expected = i < k + int(delay) ? 200.0 : 50.0;
			EXPECT_DOUBLE_EQ(exposure[i], expected) << "delay " << delay << ", frame " << i;
		}
		/* The pixels agree with the meta: a quarter of the light. */
		EXPECT_NEAR(mean[k + delay] / mean[k + delay - 1], 0.25, 0.02) << "delay " << delay;
		gst_harness_teardown(h);
	}
}

TEST(HdrSimSrc, LiveLatencyIsOneFrame)
{
	GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=64,height=48,framerate=25/1", true);
	gst_harness_use_testclock(h);
	gst_harness_play(h);
	ASSERT_TRUE(gst_harness_crank_single_clock_wait(h));
	gst_buffer_unref(gst_harness_pull(h));

	GstQuery *q = gst_query_new_latency();
	ASSERT_TRUE(gst_pad_peer_query(h->sinkpad, q));
	gboolean live = FALSE;
	GstClockTime min = 0, max = 0;
	gst_query_parse_latency(q, &live, &min, &max);
	EXPECT_TRUE(live);
	EXPECT_EQ(min, GST_SECOND / 25);
	EXPECT_EQ(max, GST_SECOND / 25);
	gst_query_unref(q);
	gst_harness_teardown(h);
}

TEST(HdrSimSrc, SameSeedSameFrames)
{
	const char *caps = "video/x-raw,format=GRAY16_LE,width=80,height=60,framerate=30/1";
	GstHarness *a = new_harness(caps), *b = new_harness(caps), *c = new_harness(caps);
	g_object_set(a->element, "seed", 11u, NULL);
	g_object_set(b->element, "seed", 11u, NULL);
	g_object_set(c->element, "seed", 12u, NULL);
	gst_harness_play(a);
	gst_harness_play(b);
	gst_harness_play(c);
	for (int i = 0; i < 3; i++) {
		GstBuffer *ba = gst_harness_pull(a), *bb = gst_harness_pull(b), *bc = gst_harness_pull(c);
		EXPECT_EQ(buffer_bytes(ba), buffer_bytes(bb)) << "frame " << i;
		EXPECT_NE(buffer_bytes(ba), buffer_bytes(bc)) << "frame " << i;
		gst_buffer_unref(ba);
		gst_buffer_unref(bb);
		gst_buffer_unref(bc);
	}
	gst_harness_teardown(a);
	gst_harness_teardown(b);
	gst_harness_teardown(c);
}

TEST(HdrSimSrc, Gray16UsesBitDepth)
{
	GstHarness *h = new_harness("video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1");
	g_object_set(h->element, "bit-depth", 10, "exposure", 1e7, NULL);
	gst_harness_play(h);
	GstBuffer *buf = gst_harness_pull(h);
	GstMapInfo map;
	ASSERT_TRUE(gst_buffer_map(buf, &map, GST_MAP_READ));
	ASSERT_EQ(map.size, 64u * 48u * 2u);
	guint max_v = 0;
	for (gsize i = 0; i < map.size; i += 2)
		max_v = std::max<guint>(max_v, GST_READ_UINT16_LE(map.data + i));
	EXPECT_EQ(max_v, 1023u);
	/* The meta tells consumers how many bits are significant. */
	GstAeFrameSettingsMeta *meta = gst_buffer_get_ae_frame_settings_meta(buf);
	ASSERT_TRUE(meta);
	EXPECT_EQ(meta->bit_depth, 10u);
	gst_buffer_unmap(buf, &map);
	gst_buffer_unref(buf);
	gst_harness_teardown(h);
}

TEST(HdrSimSrc, BgrOutput)
{
	GstHarness *h = new_harness("video/x-raw,format=BGR,width=64,height=48,framerate=30/1");
	gst_harness_play(h);
	GstBuffer *buf = gst_harness_pull(h);
	ASSERT_TRUE(buf);
	/* Rows of 192 bytes, already a multiple of 4. */
	EXPECT_EQ(gst_buffer_get_size(buf), 64u * 48u * 3u);
	gst_buffer_unref(buf);
	gst_harness_teardown(h);
}

static void count_notify(GObject *, GParamSpec *, gpointer data)
{
	++*static_cast<int *>(data);
}

TEST(HdrSimSrc, BadScriptsKeepTheOldValue)
{
	GstElement *e = gst_element_factory_make("hdrsimsrc", nullptr);
	ASSERT_TRUE(e);
	int notified = 0;
	g_signal_connect(e, "notify::illumination", G_CALLBACK(count_notify), &notified);

	g_object_set(e, "illumination", "step,layer=lamp,frame=10,factor=0", NULL);
	EXPECT_EQ(notified, 1);
	g_object_set(e, "illumination", "step,layer=lamp,frame=ten", NULL);
	g_object_set(e, "illumination", "nonsense", NULL);
	EXPECT_EQ(notified, 1);
	gchar *value = nullptr;
	g_object_get(e, "illumination", &value, NULL);
	EXPECT_STREQ(value, "step,layer=lamp,frame=10,factor=0");
	g_free(value);

	g_object_set(e, "motion", "pan,speed=3", NULL);
	g_object_set(e, "motion", "pan,speed=fast", NULL);
	g_object_get(e, "motion", &value, NULL);
	EXPECT_STREQ(value, "pan,speed=3");
	g_free(value);

	/* Only changes notify. */
	int exposure_notified = 0;
	g_signal_connect(e, "notify::exposure", G_CALLBACK(count_notify), &exposure_notified);
	g_object_set(e, "exposure", 500.0, NULL);
	g_object_set(e, "exposure", 500.0, NULL);
	EXPECT_EQ(exposure_notified, 1);
	gst_object_unref(e);
}

/* A target is drawn and each frame's ground truth posted; a bad one keeps the old. */
/* ground-truth-lines=true: every frame posts the room's edges, the same as
 * FrameRenderer::ground_truth_lines() (what ae-bench's line measure uses);
 * false (default): none. */
TEST(HdrSimSrc, GroundTruthLinesArePostedWhenAsked)
{
	for (gboolean on : {gboolean(FALSE), gboolean(TRUE)}) {
		GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=320,height=240");
		GstBus *bus = gst_bus_new();
		gst_element_set_bus(h->element, bus);
		g_object_set(h->element, "case", "test-focus", "ground-truth-lines", on, NULL);
		gst_harness_play(h);
		for (int i = 0; i < 3; i++)
			gst_buffer_unref(gst_harness_pull(h));
		GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT);
		if (!on) {
			EXPECT_EQ(m, nullptr) << "posted without ground-truth-lines";
		} else {
			ASSERT_NE(m, nullptr);
			const GstStructure *s = gst_message_get_structure(m);
			ASSERT_TRUE(gst_structure_has_name(s, "hdrsimsrc-lines"));
			guint64 frame = 99;
			guint count = 0;
			ASSERT_TRUE(gst_structure_get_uint64(s, "frame", &frame));
			ASSERT_TRUE(gst_structure_get_uint(s, "count", &count));
			const GValue *lines = gst_structure_get_value(s, "lines");
			ASSERT_NE(lines, nullptr);
			ASSERT_EQ(gst_value_array_get_size(lines), 4u * count);

			std::string error;
			std::unique_ptr<sim::FrameRenderer> r = sim::make_paper_case_renderer(
				*sim::find_paper_case("test-focus"),
				{sim::OutputFormat::Gray8, 320, 240}, &error);
			ASSERT_TRUE(r) << error;
			const sim::LineSegments truth = r->ground_truth_lines(frame);
			ASSERT_GT(truth.size(), 20u);
			ASSERT_EQ(count, truth.size());
			for (guint i = 0; i < count; i++) {
				const sim::LineSegment &t = truth[i];
				const double want[4] = {t.x0_px, t.y0_px, t.x1_px, t.y1_px};
				for (int k = 0; k < 4; k++)
					EXPECT_DOUBLE_EQ(g_value_get_double(gst_value_array_get_value(
								 lines, 4 * i + k)),
							 want[k]);
			}
		}
		if (m)
			gst_message_unref(m);
		gst_element_set_bus(h->element, nullptr);
		gst_object_unref(bus);
		gst_harness_teardown(h);
	}
}

TEST(HdrSimSrc, TargetIsDrawnWithItsGroundTruth)
{
	GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=320,height=240");
	GstBus *bus = gst_bus_new();
	gst_element_set_bus(h->element, bus);
	g_object_set(h->element, "target", "tag,id=3,size=0.5", NULL);
	g_object_set(h->element, "target", "tag,id=999999", NULL); /* tag36h11 has 587 ids */
	g_object_set(h->element, "target", "tag,size=big", NULL);
	gchar *value = nullptr;
	g_object_get(h->element, "target", &value, NULL);
	EXPECT_STREQ(value, "tag,id=3,size=0.5");
	g_free(value);

	gst_harness_play(h);
	GstBuffer *with_tag = gst_harness_pull(h);
	ASSERT_NE(with_tag, nullptr);
	GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT);
	ASSERT_NE(m, nullptr);
	const GstStructure *s = gst_message_get_structure(m);
	ASSERT_TRUE(gst_structure_has_name(s, "hdrsimsrc-target"));
	const GValue *corners = gst_structure_get_value(s, "corners");
	ASSERT_NE(corners, nullptr);
	ASSERT_EQ(gst_value_array_get_size(corners), 8u);
	/* side 120 px, outline 12 px in: x from 112 to 208 about the centre 160. */
	EXPECT_NEAR(g_value_get_double(gst_value_array_get_value(corners, 0)), 112.0, 1e-6);
	EXPECT_NEAR(g_value_get_double(gst_value_array_get_value(corners, 2)), 208.0, 1e-6);
	gst_message_unref(m);

	/* Without a target the messages stop: from some frame on (the harness'
	 * thread renders ahead of the change) no frame has one. */
	gst_buffer_unref(with_tag);
	g_object_set(h->element, "target", "none", NULL);
	std::vector<guint64> with_truth;
	std::vector<guint64> frames;
	for (int i = 0; i < 40; i++) {
		GstBuffer *b = gst_harness_pull(h);
		frames.push_back(GST_BUFFER_OFFSET(b));
		gst_buffer_unref(b);
	}
	while ((m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT))) {
		guint64 frame = 0;
		gst_structure_get_uint64(gst_message_get_structure(m), "frame", &frame);
		with_truth.push_back(frame);
		gst_message_unref(m);
	}
	/* Messages are for consecutive frames up to the change (maybe none: the
	 * change can land right after frame 0), none after. */
	const guint64 last_with =
		with_truth.empty() ? 0 : *std::max_element(with_truth.begin(), with_truth.end());
	EXPECT_LT(last_with, frames.back()) << "the target was never removed";
	EXPECT_EQ(with_truth.size(), last_with);
	gst_element_set_bus(h->element, nullptr);
	gst_object_unref(bus);
	gst_harness_teardown(h);
}

TEST(HdrSimSrc, MissingSceneFileIsAnErrorNamingIt)
{
	const std::string path = "/nonexistent-dir/no-such-scene.exr";
	const StartError e = start_error(path);
	EXPECT_TRUE(e.failed);
	EXPECT_NE(e.message.find(path), std::string::npos) << e.message;
	EXPECT_NE(e.debug.find(path), std::string::npos) << e.debug;
}

/* autoexposure writes and reads the settings from its own thread while frames flow. */
TEST(HdrSimSrc, SettingsWrittenFromAnotherThread)
{
	GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=64,height=48,framerate=30/1");
	gst_harness_play(h);
	std::atomic<bool> stop{ false };
	std::thread writer([&] {
		double e = 100.0;
		while (!stop) {
			g_object_set(h->element, "exposure", e, "gain", e / 1000.0, "focus", 0.3, NULL);
			double back = 0.0;
			g_object_get(h->element, "exposure", &back, NULL);
			e = e > 20000.0 ? 100.0 : e * 1.1;
		}
	});
	for (int i = 0; i < 200; i++) {
		GstBuffer *buf = gst_harness_pull(h);
		ASSERT_TRUE(buf);
		GstAeFrameSettingsMeta *meta = gst_buffer_get_ae_frame_settings_meta(buf);
		ASSERT_TRUE(meta);
		EXPECT_GE(meta->exposure_us, 1.0);
		EXPECT_LE(meta->exposure_us, 1e5);
		gst_buffer_unref(buf);
	}
	stop = true;
	writer.join();
	gst_harness_teardown(h);
}

TEST(HdrSimSrc, RendersARealExrScene)
{
	const char *data = std::getenv("AE_SHARED_DATA");
	if (!data)
		GTEST_SKIP() << "AE_SHARED_DATA is not set: no real HDR scenes to test with";
	const std::string path = std::string(data) + "/hdr/openexr/ScanLines/Desk.exr";
	if (access(path.c_str(), R_OK) != 0)
		GTEST_SKIP() << path << " is not there (the shared data set is optional)";

	GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=320,height=240,framerate=30/1");
	g_object_set(h->element, "scene", path.c_str(), NULL);
	gst_harness_play(h);
	GstBuffer *buf = gst_harness_pull(h);
	ASSERT_TRUE(buf);
	/* Normalised to mid grey: the median lands near 18 % of the range. */
	const double mean = buffer_mean(buf);
	EXPECT_GT(mean, 20.0);
	EXPECT_LT(mean, 200.0);
	gst_buffer_unref(buf);
	gst_harness_teardown(h);
}

/* Both stack modes stream; nearest gives the stack's own pixels, merge renders them. */
TEST(HdrSimSrc, StackScenesInBothModes)
{
	stack_test::TempDir dir;
	const std::vector<double> t = stack_test::wide_exposures_us();
	std::string error;
	ASSERT_TRUE(stack_test::render_stack(dir.path(), "builtin:default", t,
					     autoexposure::sim::OutputFormat::Gray8, 160, 120,
					     autoexposure::sim::ResponseCurve::Linear, 0, &error))
		<< error;
	const std::string scene = "stack:" + dir.path();
	const cv::Mat real = cv::imread(dir / "image05.png", cv::IMREAD_UNCHANGED); /* 3000 µs */
	ASSERT_FALSE(real.empty());

	for (const char *mode : {"nearest", "merge"}) {
		GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=160,height=120,framerate=30/1");
		gst_util_set_object_arg(G_OBJECT(h->element), "stack-mode", mode);
		g_object_set(h->element, "scene", scene.c_str(), "exposure", 2900.0, NULL);
		gst_harness_play(h);
		for (int i = 0; i < 3; i++) {
			GstBuffer *buf = gst_harness_pull(h);
			ASSERT_TRUE(buf) << mode;
			const std::vector<guint8> px = buffer_bytes(buf);
			ASSERT_EQ(px.size(), 160u * 120u);
			const cv::Mat frame(120, 160, CV_8UC1, const_cast<guint8 *>(px.data()));
			const double diff = cv::norm(frame, real, cv::NORM_L1) / px.size();
			if (std::string(mode) == "nearest")
				EXPECT_EQ(diff, 0.0) << "nearest returns the 3000 us image as it is";
			else
				EXPECT_LT(diff, 3.0) << "merge renders close to it (noise, merge error)";
			EXPECT_GT(buffer_mean(buf), 5.0) << mode;
			gst_buffer_unref(buf);
		}
		gst_harness_teardown(h);
	}
}

TEST(HdrSimSrc, BadStacksFailToStartWithAMessage)
{
	auto reason = [](const std::string &scene, const char *mode = "nearest") {
		const StartError e = start_error(scene, mode);
		EXPECT_TRUE(e.failed) << scene;
		EXPECT_NE(e.message.find("Could not load scene"), std::string::npos) << e.message;
		return e.debug;
	};
	stack_test::TempDir empty;
	EXPECT_NE(reason("stack:" + empty.path()).find("empty folder"), std::string::npos);

	stack_test::TempDir dir;
	ASSERT_TRUE(cv::imwrite(dir / "a.png", cv::Mat(24, 32, CV_8UC1, cv::Scalar(9))));
	std::ofstream(dir / "exposures.txt") << "a.png 0.001\na.png 0.002 x\n";
	EXPECT_NE(reason("stack:" + dir.path()).find("exposures.txt:2:"), std::string::npos);

	/* A single image: nearest is fine, merge cannot recover a response. */
	std::ofstream(dir / "exposures.txt") << "a.png 0.001\n";
	EXPECT_FALSE(start_error("stack:" + dir.path()).failed);
	EXPECT_NE(reason("stack:" + dir.path(), "merge").find("crf-file"), std::string::npos);
	EXPECT_NE(reason("stack-seq:" + dir.path()).find("no numbered sub-folders"),
		  std::string::npos);
}

namespace {

double buffer_gradient16(GstBuffer *buf, int width)
{
	GstMapInfo map;
	if (!gst_buffer_map(buf, &map, GST_MAP_READ))
		return -1.0;
	double sum = 0.0;
	const gsize n = map.size / 2;
	for (gsize i = 1; i < n; i++)
		if (i % width)
			sum += std::abs(GST_READ_UINT16_LE(map.data + 2 * i) -
					GST_READ_UINT16_LE(map.data + 2 * (i - 1)));
	gst_buffer_unmap(buf, &map);
	return sum;
}

std::string string_property(GstElement *e, const char *name)
{
	gchar *v = nullptr;
	g_object_get(e, name, &v, NULL);
	std::string s = v ? v : "";
	g_free(v);
	return s;
}

} /* namespace */

/* Focus has the same latency as exposure: the meta and the blur change together. */
TEST(HdrSimSrc, FocusTakesEffectAfterControlDelay)
{
	for (guint delay : { 1u, 3u }) {
		GstHarness *h = new_harness("video/x-raw,format=GRAY16_LE,width=160,height=120,framerate=30/1", true);
		gst_harness_use_testclock(h);
		g_object_set(h->element, "control-delay", delay, "exposure", 2000.0, "bit-depth", 16,
			     "focus", 0.5, NULL);
		gst_harness_play(h);
		const int k = 2;
		std::vector<double> focus, gradient;
		for (int i = 0; i < 9; i++) {
			ASSERT_TRUE(gst_harness_crank_single_clock_wait(h)) << "frame " << i;
			GstBuffer *buf = gst_harness_pull(h);
			ASSERT_TRUE(buf);
			GstAeFrameSettingsMeta *meta = gst_buffer_get_ae_frame_settings_meta(buf);
			ASSERT_TRUE(meta);
			focus.push_back(meta->focus);
			gradient.push_back(buffer_gradient16(buf, 160));
			gst_buffer_unref(buf);
			if (i == k)
				g_object_set(h->element, "focus", 0.0, NULL);
		}
		for (int i = 0; i < 9; i++)
			EXPECT_DOUBLE_EQ(focus[i], i < k + int(delay) ? 0.5 : 0.0)
				<< "delay " << delay << ", frame " << i;
		/* The image blurs exactly when the meta says the focus moved. */
		EXPECT_GT(gradient[k + delay - 1], 1.3 * gradient[k + delay]) << "delay " << delay;
		EXPECT_NEAR(gradient[k + delay - 2] / gradient[k + delay - 1], 1.0, 0.1) << "delay " << delay;
		gst_harness_teardown(h);
	}
}

/* case= sets the scenario's properties; an unknown case changes nothing. */
TEST(HdrSimSrc, CaseSetsTheScenario)
{
	GstElement *e = gst_element_factory_make("hdrsimsrc", nullptr);
	ASSERT_TRUE(e);
	g_object_set(e, "case", "test-focus+test-exposure", NULL);
	EXPECT_EQ(string_property(e, "case"), "test-focus+test-exposure");
	EXPECT_EQ(string_property(e, "scene"), "builtin:default");
	EXPECT_EQ(string_property(e, "illumination"), "square,layer=lamp,period=50");
	EXPECT_EQ(string_property(e, "object").compare(0, 4, "box,"), 0);
	EXPECT_EQ(string_property(e, "motion"), "none");
	gint n = 0;
	g_object_get(e, "num-buffers", &n, NULL);
	EXPECT_EQ(n, 100);

	g_object_set(e, "case", "pan-tilt", NULL);
	EXPECT_EQ(string_property(e, "object"), "none");
	EXPECT_EQ(string_property(e, "motion").compare(0, 4, "pan,"), 0);
	g_object_set(e, "case", "tilt-pan", NULL);
	EXPECT_EQ(string_property(e, "case"), "pan-tilt");
	EXPECT_EQ(string_property(e, "motion").compare(0, 4, "pan,"), 0);

	g_object_set(e, "object", "box,from=-1", NULL);
	EXPECT_EQ(string_property(e, "object"), "none") << "a bad object keeps the old";
	gst_object_unref(e);
}

/* gst-launch sets properties before the element has a bus: the warnings
 * about rejected values are kept and posted when it starts, none lost. */
TEST(HdrSimSrc, ValuesRejectedBeforeThereIsABusAreWarnedAtStart)
{
	GstElement *e = gst_element_factory_make("hdrsimsrc", nullptr);
	ASSERT_TRUE(e);
	g_object_set(e, "case", "tilt-pan", "object", "box,from=-1", NULL);
	GstBus *bus = gst_bus_new();
	gst_element_set_bus(e, bus);
	EXPECT_EQ(gst_bus_peek(bus), nullptr) << "posted before start";
	EXPECT_NE(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
	std::string warnings;
	while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
		GError *w = nullptr;
		gst_message_parse_warning(m, &w, nullptr);
		warnings += std::string(w->message) + "\n";
		g_error_free(w);
		gst_message_unref(m);
	}
	EXPECT_NE(warnings.find("Unknown case \"tilt-pan\""), std::string::npos) << warnings;
	EXPECT_NE(warnings.find("Invalid object \"box,from=-1\""), std::string::npos) << warnings;
	gst_element_set_state(e, GST_STATE_NULL);
	/* Posted once: a second start has nothing left to post. */
	gst_bus_set_flushing(bus, TRUE);
	gst_bus_set_flushing(bus, FALSE);
	EXPECT_NE(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
	EXPECT_EQ(gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING), nullptr);
	gst_element_set_state(e, GST_STATE_NULL);
	/* The queued messages hold the element, which holds the bus. */
	gst_bus_set_flushing(bus, TRUE);
	gst_element_set_bus(e, nullptr);
	gst_object_unref(bus);
	gst_object_unref(e);
}

/* A case runs for its 100 frames; the box is drawn. */
TEST(HdrSimSrc, CaseRunsItsFrames)
{
	GstHarness *h = new_harness("video/x-raw,format=GRAY8,width=160,height=120,framerate=30/1");
	g_object_set(h->element, "case", "test-focus", NULL);
	gst_harness_play(h);
	int frames = 0;
	for (; frames < 100; frames++) {
		GstBuffer *buf = gst_harness_pull(h);
		if (!buf)
			break;
		gst_buffer_unref(buf);
	}
	/* Then end of stream, and no more buffers. */
	bool eos = false;
	while (GstEvent *ev = gst_harness_pull_event(h)) {
		eos = GST_EVENT_TYPE(ev) == GST_EVENT_EOS;
		gst_event_unref(ev);
		if (eos)
			break;
	}
	EXPECT_TRUE(eos);
	EXPECT_EQ(gst_harness_buffers_in_queue(h), 0u);
	EXPECT_EQ(frames, 100);
	gst_harness_teardown(h);
}

TEST(HdrSimSrc, BadSceneDepthFailsToStartWithAMessage)
{
	GstElement *e = gst_element_factory_make("hdrsimsrc", nullptr);
	GstBus *bus = gst_bus_new();
	gst_element_set_bus(e, bus);
	g_object_set(e, "scene-depth", "3", NULL);
	EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
	GstMessage *msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
	ASSERT_TRUE(msg);
	GError *err = nullptr;
	gchar *debug = nullptr;
	gst_message_parse_error(msg, &err, &debug);
	EXPECT_NE(std::string(debug ? debug : "").find("only to radiance-file scenes"), std::string::npos)
		<< (debug ? debug : "");
	g_error_free(err);
	g_free(debug);
	gst_message_unref(msg);
	gst_element_set_state(e, GST_STATE_NULL);
	gst_element_set_bus(e, nullptr);
	gst_object_unref(bus);
	gst_object_unref(e);
}

namespace {

/* What a frame of a live run carried and showed. */
struct LiveFrame {
	bool has_meta = false;
	autoexposure::ExposureSettings meta; /**< when has_meta */
	double mean = 0.0;
	std::vector<guint8> bytes;
};

/*
 * @p frames frames of a live hdrsimsrc on the test clock, 16-bit and short
 * exposures so that the mean is linear in the exposure; @p between(e, i)
 * sets properties after frame i, before frame i + 1 is made.
 */
std::vector<LiveFrame> live_run(const std::function<void(GstElement *)> &configure, int frames,
				const std::function<void(GstElement *, int)> &between = {})
{
	GstHarness *h = new_harness("video/x-raw,format=GRAY16_LE,width=64,height=48,framerate=30/1", true);
	gst_harness_use_testclock(h);
	g_object_set(h->element, "exposure", 200.0, "bit-depth", 16, NULL);
	configure(h->element);
	gst_harness_play(h);
	std::vector<LiveFrame> run;
	for (int i = 0; i < frames; i++) {
		EXPECT_TRUE(gst_harness_crank_single_clock_wait(h)) << "frame " << i;
		GstBuffer *buf = gst_harness_pull(h);
		if (!buf) {
			ADD_FAILURE() << "no frame " << i;
			break;
		}
		LiveFrame f;
		if (GstAeFrameSettingsMeta *meta = gst_buffer_get_ae_frame_settings_meta(buf)) {
			f.has_meta = true;
			f.meta = { meta->exposure_us, meta->gain_db, meta->focus };
		}
		f.mean = buffer_mean16(buf);
		f.bytes = buffer_bytes(buf);
		run.push_back(f);
		gst_buffer_unref(buf);
		if (between)
			between(h->element, i);
	}
	gst_harness_teardown(h);
	return run;
}

} /* namespace */

/* Like aravissrc and v4l2src: no record of the settings on any buffer. */
TEST(HdrSimSrc, ReportSettingsOffAttachesNoMeta)
{
	const auto run = live_run([](GstElement *e) { g_object_set(e, "report-settings", FALSE, NULL); }, 12,
				  [](GstElement *e, int i) {
					  if (i == 3)
						  g_object_set(e, "exposure", 50.0, NULL);
				  });
	ASSERT_EQ(run.size(), 12u);
	for (std::size_t i = 0; i < run.size(); i++)
		EXPECT_FALSE(run[i].has_meta) << "frame " << i;
	/* The setting still takes effect, on frame 3 + control-delay. */
	EXPECT_NEAR(run[4].mean / run[3].mean, 0.25, 0.02);
}

/*
 * delay-jitter=1: every change lands one frame after control-delay. The
 * truth is read from the pixels of a run without the meta, and the meta of
 * an identical run that reports must agree with them.
 */
TEST(HdrSimSrc, FullJitterShowsSettingsAFrameLate)
{
	for (guint delay : { 1u, 2u }) {
		const int k = 3, frames = 10;
		auto between = [](GstElement *e, int i) {
			if (i == k)
				g_object_set(e, "exposure", 50.0, NULL);
		};
		const auto silent = live_run([delay](GstElement *e) {
			g_object_set(e, "control-delay", delay, "delay-jitter", 1.0, "report-settings", FALSE, NULL);
		}, frames, between);
		const auto reporting = live_run([delay](GstElement *e) {
			g_object_set(e, "control-delay", delay, "delay-jitter", 1.0, NULL);
		}, frames, between);
		ASSERT_EQ(silent.size(), std::size_t(frames));
		ASSERT_EQ(reporting.size(), std::size_t(frames));

		const int shows = k + int(delay) + 1;
		for (int i = 0; i < frames; i++) {
			EXPECT_FALSE(silent[i].has_meta);
			ASSERT_TRUE(reporting[i].has_meta);
			EXPECT_DOUBLE_EQ(reporting[i].meta.exposure_us, i < shows ? 200.0 : 50.0)
				<< "delay " << delay << ", frame " << i;
			EXPECT_EQ(silent[i].bytes, reporting[i].bytes)
				<< "report-settings changes the meta only; frame " << i;
		}
		EXPECT_NEAR(silent[shows - 1].mean / silent[0].mean, 1.0, 0.02) << "delay " << delay;
		EXPECT_NEAR(silent[shows].mean / silent[shows - 1].mean, 0.25, 0.02) << "delay " << delay;
	}
}

/* write-drop=1: no change of exposure, gain or focus ever reaches a frame. */
TEST(HdrSimSrc, FullWriteDropNeverShowsAChange)
{
	const int frames = 10;
	const auto dropped = live_run([](GstElement *e) { g_object_set(e, "write-drop", 1.0, NULL); }, frames,
				      [](GstElement *e, int i) {
					      if (i == 2)
						      g_object_set(e, "exposure", 50.0, NULL);
					      if (i == 5)
						      g_object_set(e, "gain", 6.0, "focus", 0.2, NULL);
				      });
	const auto untouched = live_run([](GstElement *) {}, frames);
	ASSERT_EQ(dropped.size(), std::size_t(frames));
	ASSERT_EQ(untouched.size(), std::size_t(frames));
	for (int i = 0; i < frames; i++) {
		ASSERT_TRUE(dropped[i].has_meta);
		EXPECT_EQ(dropped[i].meta, (autoexposure::ExposureSettings{ 200.0, 0.0, 0.5 })) << "frame " << i;
		EXPECT_EQ(dropped[i].bytes, untouched[i].bytes) << "frame " << i;
	}
}

/* The draws come from the seed: the same seed, the same late and lost frames. */
TEST(HdrSimSrc, LatencyDrawsFollowTheSeed)
{
	auto with_seed = [](guint seed, gdouble jitter, gdouble drop) {
		return live_run([=](GstElement *e) {
			g_object_set(e, "seed", seed, "delay-jitter", jitter, "write-drop", drop, NULL);
		}, 40, [](GstElement *e, int i) { g_object_set(e, "exposure", 200.0 + 10.0 * (i + 1), NULL); });
	};
	auto shutters = [](const std::vector<LiveFrame> &run) {
		std::vector<double> v;
		for (const LiveFrame &f : run)
			v.push_back(f.meta.exposure_us);
		return v;
	};
	const auto a = shutters(with_seed(3, 0.5, 0.3)), b = shutters(with_seed(3, 0.5, 0.3));
	const auto c = shutters(with_seed(4, 0.5, 0.3)), honest = shutters(with_seed(3, 0.0, 0.0));
	EXPECT_EQ(a, b);
	EXPECT_NE(a, c);
	EXPECT_NE(a, honest);
	for (std::size_t i = 0; i < honest.size(); i++)
		EXPECT_DOUBLE_EQ(honest[i], 200.0 + 10.0 * i) << "without draws: control-delay 1";
}

/* Off by default, mutable while playing, notified only on a change. */
TEST(HdrSimSrc, LatencyPropertiesDefaultsAndNotify)
{
	GstElement *e = gst_element_factory_make("hdrsimsrc", nullptr);
	ASSERT_TRUE(e);
	gboolean report = FALSE;
	gdouble jitter = -1.0, drop = -1.0;
	g_object_get(e, "report-settings", &report, "delay-jitter", &jitter, "write-drop", &drop, NULL);
	EXPECT_TRUE(report);
	EXPECT_EQ(jitter, 0.0);
	EXPECT_EQ(drop, 0.0);

	int notified = 0;
	g_signal_connect_swapped(e, "notify", G_CALLBACK(+[](int *n, GParamSpec *, GObject *) { ++*n; }), &notified);
	for (const char *name : { "report-settings", "delay-jitter", "write-drop" }) {
		GParamSpec *pspec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), name);
		ASSERT_TRUE(pspec) << name;
		EXPECT_TRUE(pspec->flags & GST_PARAM_MUTABLE_PLAYING) << name;
		EXPECT_TRUE(pspec->flags & G_PARAM_EXPLICIT_NOTIFY) << name;
	}
	g_object_set(e, "report-settings", TRUE, "delay-jitter", 0.0, "write-drop", 0.0, NULL);
	EXPECT_EQ(notified, 0) << "unchanged values";
	g_object_set(e, "report-settings", FALSE, "delay-jitter", 0.25, "write-drop", 0.5, NULL);
	EXPECT_EQ(notified, 3);
	gst_object_unref(e);
}

namespace {

/* The messages of the warnings on @p bus, one a line. */
std::string pop_warnings(GstBus *bus)
{
	std::string all;
	while (GstMessage *m = gst_bus_pop_filtered(bus, GST_MESSAGE_WARNING)) {
		GError *w = nullptr;
		gst_message_parse_warning(m, &w, nullptr);
		all += std::string(w->message) + "\n";
		g_error_free(w);
		gst_message_unref(m);
	}
	return all;
}

/* An element with a bus of its own, so that warnings are posted at once. */
struct BusElement {
	BusElement() : e(gst_element_factory_make("hdrsimsrc", nullptr)), bus(gst_bus_new())
	{
		gst_element_set_bus(e, bus);
	}
	~BusElement()
	{
		gst_bus_set_flushing(bus, TRUE);
		gst_element_set_bus(e, nullptr);
		gst_object_unref(bus);
		gst_object_unref(e);
	}
	GstElement *e;
	GstBus *bus;
};

} /* namespace */

/*
 * A script of 100 000 distinct keys (1.1 MB) is refused in well under a
 * second (the duplicate-key check was quadratic: 9.4 s), and so is one
 * whose last key repeats the first; the warning quotes 200 bytes of the
 * script and an ellipsis, not the megabyte.
 */
/* Instrumented code runs several times slower (TSan: 0.9–1.0 s here on a
 * loaded machine); the quadratic check this bounds took 9–13 s. */
#ifdef AE_SANITIZED
constexpr double kRefuseBoundS = 3.0;
#else
constexpr double kRefuseBoundS = 0.5;
#endif

TEST(HdrSimSrc, HugeScriptIsRefusedQuicklyWithAShortWarning)
{
	std::string distinct = "sunset,frames=300";
	for (int i = 0; i < 100000; i++)
		distinct += ",key" + std::to_string(i) + "=1";
	const std::string repeated = distinct + ",key0=2";
	const std::string *scripts[] = { &distinct, &repeated };
	for (const std::string *script : scripts) {
		BusElement b;
		const gint64 t0 = g_get_monotonic_time();
		g_object_set(b.e, "illumination", script->c_str(), NULL);
		const double seconds = (g_get_monotonic_time() - t0) / 1e6;
		const std::string warnings = pop_warnings(b.bus);
		std::printf("[%zu-byte script] refused in %.3f s, a %zu-byte warning\n", script->size(),
			    seconds, warnings.size());
		EXPECT_LT(seconds, kRefuseBoundS);
		EXPECT_NE(warnings.find("Invalid illumination script \"sunset,frames=300,key0=1,"),
			  std::string::npos)
			<< warnings.substr(0, 400);
		EXPECT_NE(warnings.find("… ("), std::string::npos) << warnings.substr(0, 400);
		EXPECT_LT(warnings.size(), 1000u) << warnings.substr(0, 400);
		EXPECT_EQ(string_property(b.e, "illumination"), "constant");
	}
}

/* Bytes that are not UTF-8 are quoted as \xNN in warnings and errors: a
 * GError message must be UTF-8 (Python's parse_warning raised on them). */
TEST(HdrSimSrc, InvalidUtf8IsEscapedInWarningsAndErrors)
{
	BusElement b;
	g_object_set(b.e, "illumination", "sunset,frames=\xff", "motion", "pan,sp\xfe" "ed=1",
		     "case", "\xff\xfe", NULL);
	const std::string warnings = pop_warnings(b.bus);
	EXPECT_TRUE(g_utf8_validate(warnings.c_str(), -1, nullptr)) << warnings;
	EXPECT_NE(warnings.find("frames=\\xFF"), std::string::npos) << warnings;
	EXPECT_NE(warnings.find("pan,sp\\xFEed=1"), std::string::npos) << warnings;
	EXPECT_NE(warnings.find("Unknown case \"\\xFF\\xFE\""), std::string::npos) << warnings;

	const StartError e = start_error("/nonexistent-dir/sc\xe9ne.exr");
	EXPECT_TRUE(e.failed);
	EXPECT_TRUE(g_utf8_validate(e.message.c_str(), -1, nullptr)) << e.message;
	EXPECT_TRUE(g_utf8_validate(e.debug.c_str(), -1, nullptr)) << e.debug;
	EXPECT_NE(e.message.find("sc\\xE9ne.exr"), std::string::npos) << e.message;
}

/* A FIFO (or any file that is not a regular one) as the scene is refused
 * at start with what it is; its open blocked until a writer came. */
TEST(HdrSimSrc, FifoSceneIsRefusedWithoutBlocking)
{
	stack_test::TempDir dir;
	const std::string fifo = dir / "scene.exr";
	ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
	std::atomic<bool> done{ false };
	StartError e;
	std::thread start([&] {
		e = start_error(fifo);
		done = true;
	});
	for (int i = 0; i < 200 && !done; i++)
		g_usleep(10000);
	const bool blocked = !done;
	if (blocked) {
		/* Let the blocked open return: a writer that leaves at once. */
		const int fd = open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
		if (fd >= 0)
			close(fd);
	}
	start.join();
	EXPECT_FALSE(blocked) << "the start blocked for 2 s opening a FIFO";
	EXPECT_TRUE(e.failed);
	EXPECT_NE(e.debug.find("is a FIFO (named pipe), not a regular file"), std::string::npos) << e.debug;
}
