/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * No heap allocation per frame in the element's transform_ip in steady
 * state (issue 18, item 4): autoexposure in a GstHarness drives a stand-in
 * camera that behaves like a linear sensor; after a warm-up, the mallocs made
 * on the streaming thread while each buffer is pushed (transform_ip, the
 * frame-settings meta it adds, the harness sink queueing the buffer) are
 * counted over 100 frames and must be none. The buffers are copied before
 * and pulled after the count; the actuator's worker thread, which writes the
 * camera, is not counted. With message-interval=0: posting a message
 * allocates its GstStructure (and the bus its queue entry), which the
 * element cannot avoid, so message-interval=1 is only reported.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <gst/check/gstharness.h>
#include <gst/gst.h>

#include "../core/counting_allocator.h"
#include "test_camera_object.h"

namespace {

constexpr int kWidth = 752, kHeight = 480;
constexpr int kWarmUpFrames = 150, kCountedFrames = 100;
constexpr double kMinEv = 10.0;
constexpr int kLevels = 80; /* a quarter EV apart from kMinEv */

/*
 * A frame of a linear sensor at exposure value @p ev (µs): a scene of soft
 * bars and fine texture whose radiance spans 100:1, at mid-grey about 4000 µs.
 */
std::vector<std::uint8_t> scene_frame(double ev)
{
	std::vector<std::uint8_t> f(static_cast<std::size_t>(kWidth) * kHeight);
	for (int y = 0; y < kHeight; y++)
		for (int x = 0; x < kWidth; x++) {
			const double bars = 0.5 + 0.5 * std::sin(x * 0.05) * std::cos(y * 0.03);
			const double texture = ((x * 7 + y * 13) % 17) / 17.0;
			const double radiance = 0.01 + bars * bars + 0.1 * texture;
			const double v = 255.0 * radiance * ev / 8000.0;
			f[static_cast<std::size_t>(y) * kWidth + x] =
				static_cast<std::uint8_t>(std::min(255.0, std::round(v)));
		}
	return f;
}

GstBuffer *wrap(std::vector<std::uint8_t> *pixels)
{
	return gst_buffer_new_wrapped_full(GST_MEMORY_FLAG_READONLY, pixels->data(), pixels->size(),
					   0, pixels->size(), nullptr, nullptr);
}

struct Case {
	const char *algorithm;
	unsigned message_interval;
};

class ElementNoAllocation : public testing::TestWithParam<Case>
{
};

TEST_P(ElementNoAllocation, SteadyStateTransformDoesNotAllocate)
{
	const Case &c = GetParam();
	std::vector<std::vector<std::uint8_t>> pixels;
	for (int i = 0; i < kLevels; i++)
		pixels.push_back(scene_frame(kMinEv * std::exp2(i / 4.0)));
	std::vector<GstBuffer *> levels;
	for (auto &p : pixels)
		levels.push_back(wrap(&p));

	GstHarness *h = gst_harness_new("autoexposure");
	ASSERT_NE(h, nullptr);
	GstBus *bus = gst_bus_new();
	gst_element_set_bus(h->element, bus);
	TestCamera *cam = TEST_CAMERA(g_object_new(TEST_TYPE_CAMERA, nullptr));
	gst_object_ref_sink(cam);
	gst_util_set_object_arg(G_OBJECT(h->element), "algorithm", c.algorithm);
	g_object_set(h->element, "source", cam, "control-delay", 1u, "message-interval",
		     c.message_interval, nullptr);
	gst_harness_set_src_caps_str(h, "video/x-raw,format=GRAY8,width=752,height=480,"
					"framerate=30/1");

	long allocations = 0;
	for (int n = 0; n < kWarmUpFrames + kCountedFrames; n++) {
		GST_OBJECT_LOCK(cam);
		const double ev = cam->exposure_us * std::pow(10.0, cam->gain_db / 20.0);
		GST_OBJECT_UNLOCK(cam);
		int i = static_cast<int>(std::lround(std::log2(std::max(ev, kMinEv) / kMinEv) * 4.0));
		i = std::min(std::max(i, 0), kLevels - 1);
		GstBuffer *buf = gst_buffer_copy(levels[static_cast<std::size_t>(i)]);
		GST_BUFFER_PTS(buf) = static_cast<GstClockTime>(n) * GST_SECOND / 30;
		GstFlowReturn flow;
		if (n < kWarmUpFrames) {
			flow = gst_harness_push(h, buf);
		} else {
			Counting counting;
			flow = gst_harness_push(h, buf);
			allocations += counting.count();
		}
		ASSERT_EQ(flow, GST_FLOW_OK);
		gst_buffer_unref(gst_harness_pull(h));
		while (GstMessage *m = gst_bus_pop(bus))
			gst_message_unref(m);
		/* The worker writes the camera meanwhile, as a camera's frame period would let it. */
		g_usleep(200);
	}
	std::printf("%s, message-interval %u: %ld allocations in %d frames, camera at %d µs\n",
		    c.algorithm, c.message_interval, allocations, kCountedFrames, cam->exposure_us);
	if (c.message_interval == 0)
		EXPECT_EQ(allocations, 0) << "rerun with AE_ALLOCATION_TRACE=1 for their stacks";
	else
		EXPECT_GT(allocations, 0) << "a posted message allocates; the count must see it";

	gst_bus_set_flushing(bus, TRUE);
	gst_harness_teardown(h);
	gst_object_unref(bus);
	gst_object_unref(cam);
	for (GstBuffer *b : levels)
		gst_buffer_unref(b);
}

INSTANTIATE_TEST_SUITE_P(Methods, ElementNoAllocation,
			 testing::Values(Case{"mean", 0}, Case{"gamma-linear", 0},
					 Case{"gamma-nonlinear", 0}, Case{"gradient-ascent", 0},
					 Case{"noise-aware", 0}, Case{"gradient-ascent", 1}),
			 [](const testing::TestParamInfo<Case> &p) {
				 std::string s = p.param.algorithm;
				 for (char &ch : s)
					 if (ch == '-')
						 ch = '_';
				 return s + "_messages_" + std::to_string(p.param.message_interval);
			 });

} /* namespace */

int main(int argc, char **argv)
{
	counting_allocator_init();
	gst_init(&argc, &argv);
	testing::InitGoogleTest(&argc, argv);
	return RUN_ALL_TESTS();
}
