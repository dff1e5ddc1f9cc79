/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* Whole frames: formats, illumination layers, motion, defocus, speed. */
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/procedural_room_scene.h"

using namespace autoexposure;
using namespace autoexposure::sim;

namespace {

struct Frame {
	FrameFormat format;
	std::vector<std::uint8_t> data;
	std::ptrdiff_t stride = 0;

	cv::Mat mat() const
	{
		int type = format.format == OutputFormat::Gray16 ? CV_16UC1
			 : format.format == OutputFormat::Bgr24 ? CV_8UC3 : CV_8UC1;
		return cv::Mat(format.height, format.width, type,
			       const_cast<std::uint8_t *>(data.data()), stride);
	}
};

FrameRenderer make_renderer(OutputFormat f = OutputFormat::Gray8, int w = 320, int h = 240)
{
	FrameRenderer r(std::make_shared<ProceduralRoomScene>());
	r.set_format({ f, w, h });
	return r;
}

Frame render(FrameRenderer &r, std::uint64_t index, double exposure_us = 10000.0,
	     double gain_db = 0.0, double focus = 0.5)
{
	Frame frame;
	frame.format = r.format();
	frame.stride = static_cast<std::ptrdiff_t>((r.row_bytes() + 3) & ~std::size_t(3));
	frame.data.assign(frame.stride * frame.format.height, 0);
	FrameRequest req;
	req.index = index;
	req.time_s = index / 30.0;
	req.settings = { exposure_us, gain_db, focus };
	r.render(req, frame.data.data(), frame.stride);
	return frame;
}

double gradient_energy(const cv::Mat &gray)
{
	cv::Mat f, dx;
	gray.convertTo(f, CV_32F);
	cv::absdiff(f.colRange(1, f.cols), f.colRange(0, f.cols - 1), dx);
	return cv::sum(dx)[0];
}

} /* namespace */

TEST(FrameRenderer, MeanFollowsExposure)
{
	FrameRenderer r = make_renderer();
	/* A patch of wall right of the picture: 1500 e⁻ at 10 ms, neither dark nor clipped. */
	const cv::Rect wall(160 + 60, 24, 24, 24);
	const double a = cv::mean(render(r, 0, 10000.0).mat()(wall))[0];
	const double b = cv::mean(render(r, 0, 20000.0).mat()(wall))[0];
	EXPECT_NEAR(b / a, 2.0, 0.05);
	/* Default settings: a mid-grey room, the window clipped. */
	Frame d = render(r, 0);
	const double mean = cv::mean(d.mat())[0];
	EXPECT_GT(mean, 0.12 * 255);
	EXPECT_LT(mean, 0.45 * 255);
	double max_v;
	cv::minMaxLoc(d.mat(), nullptr, &max_v);
	EXPECT_EQ(max_v, 255.0);
}

TEST(FrameRenderer, Gray16HoldsBitDepthBits)
{
	FrameRenderer r = make_renderer(OutputFormat::Gray16);
	SensorParameters p;
	p.bit_depth = 10;
	r.set_sensor(p);
	double max_v;
	cv::minMaxLoc(render(r, 0, 1e6).mat(), nullptr, &max_v);
	EXPECT_EQ(max_v, 1023.0);
	p.bit_depth = 12;
	r.set_sensor(p);
	cv::minMaxLoc(render(r, 0, 1e6).mat(), nullptr, &max_v);
	EXPECT_EQ(max_v, 4095.0);
}

TEST(FrameRenderer, SameSeedAndFrameSamePixels)
{
	FrameRenderer a = make_renderer(), b = make_renderer();
	a.set_seed(5);
	b.set_seed(5);
	EXPECT_EQ(render(a, 3).data, render(b, 3).data);
	EXPECT_NE(render(a, 3).data, render(a, 4).data);
	b.set_seed(6);
	EXPECT_NE(render(a, 3).data, render(b, 3).data);
}

TEST(FrameRenderer, LampLayerSwitchesOff)
{
	FrameRenderer r = make_renderer();
	IlluminationScript script;
	std::string error;
	ASSERT_TRUE(IlluminationScript::parse("step,layer=lamp,frame=10,factor=0", &script, &error));
	r.set_illumination(script);
	cv::Mat on = render(r, 9, 2000.0).mat().clone();
	cv::Mat off = render(r, 10, 2000.0).mat().clone();
	/* Below the lamp shade (x = 0.18 h right of centre, y = 0.5 h): mostly lamp light. */
	cv::Rect pool(160 + 43 - 10, 120, 20, 15);
	EXPECT_GT(cv::mean(on(pool))[0], 2.0 * cv::mean(off(pool))[0]);
	/* The window, lit by daylight only, does not change. */
	cv::Rect window(160 - 70, 40, 20, 20);
	EXPECT_NEAR(cv::mean(on(window))[0], cv::mean(off(window))[0], 2.0);
}

TEST(FrameRenderer, SunsetDarkensDaylight)
{
	FrameRenderer r = make_renderer();
	IlluminationScript script;
	std::string error;
	ASSERT_TRUE(IlluminationScript::parse("sunset,frames=100,stops=4", &script, &error));
	r.set_illumination(script);
	/* The window at a short exposure: 4 stops = 1/16. */
	cv::Rect window(160 - 70, 40, 20, 20);
	const double before = cv::mean(render(r, 0, 200.0).mat()(window))[0];
	const double after = cv::mean(render(r, 100, 200.0 * 16).mat()(window))[0];
	EXPECT_NEAR(after / before, 1.0, 0.05);
}

TEST(FrameRenderer, PanMovesTheView)
{
	FrameRenderer r = make_renderer();
	MotionPath motion;
	std::string error;
	ASSERT_TRUE(MotionPath::parse("pan,speed=4", &motion, &error));
	r.set_motion(motion);
	cv::Mat f0, f1;
	render(r, 0, 3000.0).mat().convertTo(f0, CV_32F);
	render(r, 1, 3000.0).mat().convertTo(f1, CV_32F);

	/* Frame 1 is frame 0 moved 4 px to the left: find the best shift. */
	int best = -1;
	double best_sad = 1e300;
	for (int shift = 0; shift <= 8; shift++) {
		cv::Mat d;
		cv::absdiff(f1.colRange(0, f1.cols - 8), f0.colRange(shift, f0.cols - 8 + shift), d);
		const double sad = cv::sum(d)[0];
		if (sad < best_sad) {
			best_sad = sad;
			best = shift;
		}
	}
	EXPECT_EQ(best, 4);
}

/* The room without its depth: one plane at 2 m, as scenes without depth are. */
class FlatRoom : public ProceduralRoomScene
{
public:
	cv::Mat depth(int, int) const override { return cv::Mat(); }
};

TEST(FrameRenderer, DefocusBlurs)
{
	FrameRenderer r(std::make_shared<FlatRoom>());
	r.set_format({ OutputFormat::Gray8, 320, 240 });
	const double sharp = gradient_energy(render(r, 0, 3000.0, 0.0, 0.5).mat());
	const double soft = gradient_energy(render(r, 0, 3000.0, 0.0, 0.4).mat());
	const double softer = gradient_energy(render(r, 0, 3000.0, 0.0, 0.0).mat());
	const double other_side = gradient_energy(render(r, 0, 3000.0, 0.0, 1.0).mat());
	EXPECT_LT(soft, sharp);
	EXPECT_LT(softer, soft);
	/* Symmetric about the in-focus position. */
	EXPECT_NEAR(other_side / softer, 1.0, 0.02);

	/* The room with its depth is still sharpest at 0.5: it lies within 1/78 D of 2 m. */
	FrameRenderer deep = make_renderer();
	const double deep_sharp = gradient_energy(render(deep, 0, 3000.0, 0.0, 0.5).mat());
	for (double focus : { 0.4, 0.45, 0.55, 0.6 })
		EXPECT_LT(gradient_energy(render(deep, 0, 3000.0, 0.0, focus).mat()), deep_sharp) << focus;
	EXPECT_NEAR(deep_sharp / sharp, 1.0, 0.05);
}

TEST(FrameRenderer, BgrKeepsColour)
{
	FrameRenderer r = make_renderer(OutputFormat::Bgr24);
	Frame dim = render(r, 0, 200.0);
	cv::Scalar sky = cv::mean(dim.mat()(cv::Rect(160 - 70, 40, 20, 20)));
	EXPECT_GT(sky[0], sky[2]) << "sky is blue-ish";
	Frame bright = render(r, 0, 3000.0);
	cv::Scalar pool = cv::mean(bright.mat()(cv::Rect(160 + 43 - 10, 120, 20, 15)));
	EXPECT_GT(pool[2], pool[0]) << "lamp light is warm";
}

/*
 * Render cost per frame, one thread. Prints the medians; the bounds are
 * loose so that a loaded or instrumented build does not fail.
 */
TEST(FrameRenderer, RenderTime)
{
	const int threads = cv::getNumThreads();
	cv::setNumThreads(1);
	struct Case {
		OutputFormat format;
		int width, height;
		double bound_ms;
		bool focus_sweep; /* a new focus every frame: the blur is redone each time */
		const char *name;
	} cases[] = {
		{ OutputFormat::Gray8, 640, 480, 20.0, false, "gray8_640x480" },
		{ OutputFormat::Gray16, 640, 480, 20.0, false, "gray16_640x480" },
		{ OutputFormat::Bgr24, 640, 480, 40.0, false, "bgr_640x480" },
		{ OutputFormat::Gray8, 640, 480, 40.0, true, "gray8_640x480_focus_sweep" },
		{ OutputFormat::Gray8, 1920, 1200, 100.0, false, "gray8_1920x1200" },
		{ OutputFormat::Gray16, 1920, 1200, 100.0, false, "gray16_1920x1200" },
		{ OutputFormat::Bgr24, 1920, 1200, 300.0, false, "bgr_1920x1200" },
	};
	for (const Case &c : cases) {
		FrameRenderer r = make_renderer(c.format, c.width, c.height);
		Frame frame = render(r, 0); /* builds the caches */
		std::vector<double> ms;
		for (int i = 1; i <= 15; i++) {
			FrameRequest req;
			req.index = i;
			req.time_s = i / 30.0;
			req.settings = { 10000.0 + i, 0.0, c.focus_sweep ? 0.2 + 0.01 * i : 0.5 };
			auto t0 = std::chrono::steady_clock::now();
			r.render(req, frame.data.data(), frame.stride);
			ms.push_back(std::chrono::duration<double, std::milli>(
					     std::chrono::steady_clock::now() - t0).count());
		}
		std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
		const double median = ms[ms.size() / 2];
		std::printf("render %s: median %.2f ms (one thread)\n",
			    c.name, median);
		RecordProperty(std::string("median_ms_") + c.name, std::to_string(median));
#ifndef AE_SANITIZED
		EXPECT_LT(median, c.bound_ms) << c.name;
#endif
	}
	cv::setNumThreads(threads);
#ifdef AE_SANITIZED
	GTEST_SKIP() << "time bounds not checked in a sanitizer build";
#endif
}
