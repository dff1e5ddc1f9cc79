/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * "Detection area focus" (thesis §3.3): the target mask, E = Σ D·I / Σ D
 * pinned by hand, the ×5 gain while a target is seen, hold then decay when
 * it is lost, and a closed loop that exposes a dark target in a bright
 * frame for the target, not for the frame.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/controller.h"
#include "autoexposure/delayed_settings.h"
#include "autoexposure/detection_focus_controller.h"
#include "autoexposure/target_mask.h"

using namespace autoexposure;

namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;

TargetQuad square(double x, double y, double side)
{
	TargetQuad q;
	const double c[8] = {x, y, x + side, y, x + side, y + side, x, y + side};
	for (int i = 0; i < 8; i++)
		q.corners[i] = c[i];
	return q;
}

/* A 0.6-bright frame with a 0.1-dark square target (fractions 0.4..0.6 across, 0.4..0.6 down),
 * times the linear brightness @p scale. */
std::vector<std::uint8_t> scene(double scale)
{
	std::vector<std::uint8_t> px(kWidth * kHeight);
	for (int y = 0; y < kHeight; y++)
		for (int x = 0; x < kWidth; x++) {
			const bool in = x >= 64 && x < 96 && y >= 48 && y < 72;
			const double v = std::min(1.0, (in ? 0.1 : 0.6) * scale);
			px[y * kWidth + x] = static_cast<std::uint8_t>(std::lround(255.0 * v));
		}
	return px;
}

const TargetList kTarget = {square(0.4, 0.4, 0.2)};

ExposureLimits limits()
{
	ExposureLimits l;
	l.exposure_min_us = 10.0;
	l.exposure_max_us = 1.0e6;
	l.gain_min_db = 0.0;
	l.gain_max_db = 0.0;
	return l;
}

ControllerOutput run(Controller &c, std::uint64_t n, const std::vector<std::uint8_t> &px,
		     const ExposureSettings &taken, const TargetList *targets)
{
	static const MeteringSpec spec{};
	const ImageView view = ImageView::gray8(px.data(), kWidth, kHeight, kWidth);
	FrameContext ctx;
	ctx.frame = n;
	ctx.image = &view;
	ctx.taken_with = taken;
	ctx.metering = &spec;
	ctx.meter = meter(view, spec);
	ctx.targets = targets;
	return c.process(ctx);
}

TEST(TargetMask, WeightedMeanByHand)
{
	cv::Mat luma = (cv::Mat_<float>(2, 2) << 0.2f, 0.4f, 0.6f, 0.8f);
	cv::Mat d1 = (cv::Mat_<float>(2, 2) << 1.f, 0.f, 0.f, 1.f);
	MeteringResult m = meter_with_mask(luma, d1);
	EXPECT_NEAR(m.mean, 0.5, 1e-6); /* (0.2 + 0.8) / 2 */
	EXPECT_NEAR(m.weight, 2.0, 1e-6);
	cv::Mat d2 = (cv::Mat_<float>(2, 2) << 1.f, 1.f, 1.f, 3.f);
	EXPECT_NEAR(meter_with_mask(luma, d2).mean, 0.6, 1e-6); /* (0.2+0.4+0.6+2.4) / 6 */
	cv::Mat zero = cv::Mat::zeros(2, 2, CV_32FC1);
	EXPECT_EQ(meter_with_mask(luma, zero).weight, 0.0);
	cv::Mat wrong = cv::Mat::ones(3, 2, CV_32FC1);
	EXPECT_EQ(meter_with_mask(luma, wrong).weight, 0.0);
}

TEST(TargetMask, EnlargedBlurredAndClipped)
{
	cv::Mat sharp, enlarged, blurred;
	ASSERT_TRUE(draw_target_mask(kTarget, {1.0, 0.0}, kWidth, kHeight, &sharp));
	ASSERT_TRUE(draw_target_mask(kTarget, {1.5, 0.0}, kWidth, kHeight, &enlarged));
	ASSERT_TRUE(draw_target_mask(kTarget, {1.5, 0.25}, kWidth, kHeight, &blurred));
	/* The quad covers 32×24 px; enlarged by 1.5: 48×36. */
	EXPECT_NEAR(cv::sum(sharp)[0], 32.0 * 24.0, 32.0 * 24.0 * 0.05);
	EXPECT_NEAR(cv::sum(enlarged)[0], 48.0 * 36.0, 48.0 * 36.0 * 0.05);
	EXPECT_NEAR(sharp.at<float>(60, 80), 1.0f, 1e-6);
	EXPECT_EQ(sharp.at<float>(60, 100), 0.0f);
	EXPECT_GT(enlarged.at<float>(60, 100), 0.9f);
	/* Blurring spreads weight past the enlarged edge and keeps the centre near 1. */
	EXPECT_EQ(enlarged.at<float>(60, 110), 0.0f);
	EXPECT_GT(blurred.at<float>(60, 110), 0.01f);
	EXPECT_GT(blurred.at<float>(60, 80), 0.8f);
	double max_value = 0.0;
	cv::minMaxLoc(blurred, nullptr, &max_value);
	EXPECT_LE(max_value, 1.0 + 1e-6);

	cv::Mat outside;
	EXPECT_FALSE(draw_target_mask({square(1.5, 1.5, 0.2)}, {1.5, 0.25}, kWidth, kHeight, &outside));
	EXPECT_EQ(cv::countNonZero(outside), 0);
	EXPECT_TRUE(draw_target_mask({square(0.9, 0.9, 0.2)}, {1.0, 0.0}, kWidth, kHeight, &outside));
	EXPECT_NEAR(cv::sum(outside)[0], 16.0 * 12.0, 16.0 * 12.0 * 0.1); /* the part inside */
}

/* Per frame; instrumented code is several times slower, and the stall
 * this bounds took 10–50 s, so a sanitizer build keeps a looser bound. */
#ifdef AE_SANITIZED
constexpr double kFrameBoundS = 5.0;
#else
constexpr double kFrameBoundS = 0.5;
#endif

/* A box that covers the frame many times over, a wrong frame size, or
 * corners at ±1e300 or DBL_MAX: the mask is the one of the part in the
 * frame, drawn in time bounded by the frame (it took 18 s for ±1000 px
 * around a 64×48 frame, and ±1e300 overflowed an int into OpenCV). */
TEST(TargetMask, HugeQuadsDrawThePartInTheFrameInBoundedTime)
{
	const TargetMaskShape shape; /* the element's defaults */
	for (const cv::Size size : {cv::Size(64, 48), cv::Size(320, 240)}) {
		const int w = size.width, h = size.height;
		/* Enlarged by 1.2 about its centre, this box still covers the frame. */
		cv::Mat clipped;
		ASSERT_TRUE(draw_target_mask({square(0.0, 0.0, 1.0)}, shape, w, h, &clipped));
		const double huge[] = {1000.0 / 64, 3000.0 / 64, 1e6, 1e300, DBL_MAX / 4, DBL_MAX,
				       HUGE_VAL};
		for (double r : huge) {
			TargetQuad q = square(0.0, 0.0, 1.0);
			const double c[8] = {-r, -r, r, -r, r, r, -r, r};
			std::copy(c, c + 8, q.corners);
			cv::Mat mask;
			cv::Rect support;
			const int64 t0 = cv::getTickCount();
			ASSERT_TRUE(draw_target_mask({q}, shape, w, h, &mask, &support)) << r;
			const double s = (cv::getTickCount() - t0) / cv::getTickFrequency();
			EXPECT_LT(s, kFrameBoundS) << r << " at " << w << "x" << h;
			EXPECT_EQ(support, cv::Rect(0, 0, w, h));
			EXPECT_LE(cv::norm(mask, clipped, cv::NORM_INF), 1e-6) << r;
		}
		/* A sender that thought the frame 10× smaller (box 10..400 px of "64×48"). */
		TargetQuad wrong;
		const double c[8] = {10.0 / 64, 10.0 / 48, 400.0 / 64, 10.0 / 48, 400.0 / 64, 400.0 / 48,
				     10.0 / 64, 400.0 / 48};
		std::copy(c, c + 8, wrong.corners);
		cv::Mat mask;
		const int64 t0 = cv::getTickCount();
		ASSERT_TRUE(draw_target_mask({wrong}, shape, w, h, &mask));
		EXPECT_LT((cv::getTickCount() - t0) / cv::getTickFrequency(), kFrameBoundS);
		EXPECT_LE(cv::norm(mask, clipped, cv::NORM_INF), 1e-6);

		/* NaN is no position: nothing drawn, nothing thrown. */
		TargetQuad nan_quad = square(0.2, 0.2, 0.5);
		nan_quad.corners[3] = std::nan("");
		EXPECT_FALSE(draw_target_mask({nan_quad}, shape, w, h, &mask));
		EXPECT_EQ(cv::countNonZero(mask), 0);
	}
}

/* The widest blur (2 × the side) of a frame-sized target: the kernel, far
 * longer than the frame, is cut to the frame — with the same values as the
 * whole kernel over a zero border. */
TEST(TargetMask, KernelLongerThanTheFrameGivesTheFullBlur)
{
	const int w = 64, h = 48;
	const TargetMaskShape shape{1.0, 2.0};
	cv::Mat mask;
	ASSERT_TRUE(draw_target_mask({square(0.0, 0.0, 1.0)}, shape, w, h, &mask));
	const double sigma = 2.0 * (w + h) / 2.0;
	const int pad = cvRound(sigma * 8 + 1) / 2 + 1;
	cv::Mat canvas = cv::Mat::zeros(h + 2 * pad, w + 2 * pad, CV_32FC1);
	canvas(cv::Rect(pad, pad, w, h)).setTo(1.0f);
	cv::GaussianBlur(canvas, canvas, cv::Size(0, 0), sigma, sigma, cv::BORDER_CONSTANT);
	EXPECT_LE(cv::norm(mask, canvas(cv::Rect(pad, pad, w, h)), cv::NORM_INF), 1e-5);
}

/* The most an event may carry (256 boxes), each covering the frame, at the
 * default blur and the widest: one frame's mask in bounded time (16 of them
 * took 1.1 s at 640×480 with the widest blur when every target was drawn at
 * full resolution), and close to the one target they nearly are: drawn on
 * a coarse grid and resized, within 3 % at any pixel, 0.5 % on average. */
TEST(TargetMask, ManyFrameSizedTargetsInBoundedTime)
{
	const int w = 640, h = 480;
	for (const double blur : {0.1, 2.0, 0.0}) {
		const TargetMaskShape shape{1.2, blur};
		cv::Mat one;
		ASSERT_TRUE(draw_target_mask({square(0.0, 0.0, 1.0)}, shape, w, h, &one));
		TargetList many;
		for (int i = 0; i < 256; i++) {
			TargetQuad q = square(0.0, 0.0, 1.0);
			q.corners[0] += i * 1e-5; /* all different, all the frame */
			many.push_back(q);
		}
		cv::Mat mask;
		cv::Rect support;
		const int64 t0 = cv::getTickCount();
		ASSERT_TRUE(draw_target_mask(many, shape, w, h, &mask, &support)) << blur;
		const double s = (cv::getTickCount() - t0) / cv::getTickFrequency();
		std::printf("[256 frame-sized targets, blur %.1f] %.3f s\n", blur, s);
		EXPECT_LT(s, kFrameBoundS) << "blur " << blur;
		EXPECT_EQ(support, cv::Rect(0, 0, w, h));
		EXPECT_LE(cv::norm(mask, one, cv::NORM_INF), 0.03) << "blur " << blur;
		EXPECT_NEAR(cv::mean(mask)[0] / cv::mean(one)[0], 1.0, 0.005) << "blur " << blur;
	}
}

TEST(DetectionFocus, MetersTheTargetNotTheFrame)
{
	std::string error;
	std::unique_ptr<Controller> c = create_controller(Algorithm::DetectionFocus, &error);
	ASSERT_TRUE(c) << error;
	EXPECT_STREQ(c->name(), "detection-focus");
	c->set_target(0.4);
	const ExposureSettings start{1000.0, 0.0};
	c->configure(limits(), start);
	const auto px = scene(1.0);

	/* No detection: the frame is bright (mean ≈ 0.57 > 0.4), exposure goes down. */
	ControllerOutput plain = run(*c, 0, px, start, nullptr);
	ASSERT_TRUE(plain.has_request);
	EXPECT_LT(exposure_value_us(plain.request), 1000.0);

	/* With the dark target (0.1) seen, the masked mean is far below 0.4: exposure goes up. */
	c->configure(limits(), start);
	ControllerOutput seen = run(*c, 0, px, start, &kTarget);
	ASSERT_TRUE(seen.has_request);
	EXPECT_GT(exposure_value_us(seen.request), 1000.0);
	EXPECT_LT(seen.metric, 0.35);
	EXPECT_GT(seen.metric, 0.1);
}

/* After the fast start, the thesis' ×5: a damped step (k = 0.2) becomes the whole way. */
TEST(DetectionFocus, DetectionGainMultipliesTheDeviation)
{
	const ExposureSettings start{1000.0, 0.0};
	auto step_ratio = [&](double gain) {
		DetectionFocusController c;
		std::string error;
		ASSERT_TRUE(c.parameters().set({{"fast-start", 0.0}, {"damping", 0.2},
						{"detection-gain", gain}, {"blur", 0.0},
						{"enlarge", 1.0}},
					       &error))
			<< error;
		c.set_target(0.2);
		c.configure(limits(), start);
		const ControllerOutput out = run(c, 0, scene(1.0), start, &kTarget);
		ASSERT_TRUE(out.has_request);
		/* The masked mean is the target's 0.1 (26/255 after rounding). */
		EXPECT_NEAR(out.metric, 26.0 / 255.0, 0.01);
		const double expected = std::pow(0.2 / out.metric, std::min(1.0, 0.2 * gain));
		EXPECT_NEAR(exposure_value_us(out.request) / 1000.0, expected, 0.02 * expected)
			<< "gain " << gain;
	};
	step_ratio(1.0);
	step_ratio(5.0);
}

TEST(DetectionFocus, HoldsThenDecaysToTheFrame)
{
	DetectionFocusController c;
	std::string error;
	ASSERT_TRUE(c.parameters().set({{"hold-frames", 3}, {"decay-frames", 4}}, &error)) << error;
	c.set_target(0.4);
	const ExposureSettings start{1000.0, 0.0};
	c.configure(limits(), start);
	const auto px = scene(1.0);
	std::uint64_t n = 0;
	const ControllerOutput seen = run(c, n++, px, start, &kTarget);
	ASSERT_TRUE(seen.has_request);

	const TargetList none;
	for (int i = 0; i < 3; i++) {
		const ControllerOutput held = run(c, n++, px, start, &none);
		EXPECT_FALSE(held.has_request) << "hold frame " << i;
		EXPECT_EQ(held.state, ControllerState::Locked);
		EXPECT_NEAR(held.metric, seen.metric, 1e-9);
	}
	/* Decay: the metered mean climbs from the target's towards the frame's, strictly. */
	double last = seen.metric;
	for (int i = 0; i < 4; i++) {
		const ControllerOutput d = run(c, n++, px, start, nullptr);
		EXPECT_TRUE(d.has_request);
		EXPECT_GT(d.metric, last) << "decay frame " << i;
		last = d.metric;
	}
	/* Then the element's own metering: exactly what the mean controller does. */
	const ControllerOutput after = run(c, n++, px, start, nullptr);
	const auto view = ImageView::gray8(px.data(), kWidth, kHeight, kWidth);
	EXPECT_NEAR(after.metric, meter(view, MeteringSpec{}).mean, 1e-9);
	EXPECT_GT(after.metric, last);
	EXPECT_TRUE(c.last_mask().empty());
}

/* Closed loop, latency 3: the dark target ends up at the target brightness,
 * where mean metering would have left it at a sixth of the frame's. */
TEST(DetectionFocus, ClosedLoopExposesTheTarget)
{
	DetectionFocusController c;
	c.set_target(0.4);
	const ExposureSettings start{200.0, 0.0};
	c.configure(limits(), start);
	DelayedSettings pipeline(3);
	pipeline.reset(start);
	double target_mean = 0.0;
	for (std::uint64_t n = 0; n < 40; n++) {
		const ExposureSettings taken = pipeline.in_effect(n);
		const auto px = scene(exposure_value_us(taken) / 1000.0);
		const ControllerOutput out = run(c, n, px, taken, &kTarget);
		target_mean = out.metric;
		if (out.has_request)
			pipeline.push(n, out.request);
	}
	EXPECT_NEAR(target_mean, 0.4, 0.4 * 0.05);
}

/* The gradient methods measure the targets' region when there are targets. */
TEST(MetricRegion, IsTheEnlargedBoundsOfTheTargets)
{
	const auto px = scene(1.0);
	const ImageView view = ImageView::gray8(px.data(), kWidth, kHeight, kWidth);
	FrameContext ctx;
	ctx.image = &view;
	EXPECT_EQ(metric_region(ctx).data, view.data); /* no targets: the whole frame */
	EXPECT_EQ(metric_region(ctx).width, kWidth);
	ctx.targets = &kTarget; /* 32×24 px at (64, 48) */
	const ImageView r = metric_region(ctx, 1.5, 8);
	/* 48 × 36 about the centre (80, 60), give or take the rounding outwards. */
	EXPECT_NEAR(r.width, 48, 2);
	EXPECT_NEAR(r.height, 36, 2);
	const std::ptrdiff_t offset = r.data - view.data;
	EXPECT_NEAR(static_cast<double>(offset / kWidth), 42.0, 1.0);
	EXPECT_NEAR(static_cast<double>(offset % kWidth), 56.0, 1.0);
	/* Small targets grow to the minimum size. */
	const TargetList tiny = {square(0.5, 0.5, 0.01)};
	ctx.targets = &tiny;
	EXPECT_NEAR(metric_region(ctx, 1.5, 32).width, 32, 1);
	/* A box far larger than the frame (the detections event lets any finite
	 * box through that overlaps the frame): the whole frame, no int overflow
	 * (found by fuzz_metrics: corpus/metrics/regress-metric-region-huge-targets). */
	TargetQuad huge;
	const double c[8] = {-1e300, -1e300, 1e300, -1e300, 1e300, 1e300, -1e300, 1e300};
	std::copy(c, c + 8, huge.corners);
	const TargetList huge_list = {huge};
	ctx.targets = &huge_list;
	const ImageView all = metric_region(ctx, 4.0, 32);
	EXPECT_EQ(all.data, view.data);
	EXPECT_EQ(all.width, kWidth);
	EXPECT_EQ(all.height, kHeight);
	ctx.targets = &tiny;

	/* gamma-linear's metric: on a target in the flat background, far below the
	 * frame's (which has the dark square's edges); on one over an edge, far above. */
	std::string error;
	auto gamma = create_controller(Algorithm::GammaLinear, &error);
	ASSERT_TRUE(gamma) << error;
	gamma->configure(limits(), ExposureSettings{1000.0, 0.0});
	const double whole = run(*gamma, 0, px, {1000.0, 0.0}, nullptr).metric;
	gamma->configure(limits(), ExposureSettings{1000.0, 0.0});
	const TargetList flat = {square(0.05, 0.05, 0.1)};
	const double on_flat = run(*gamma, 0, px, {1000.0, 0.0}, &flat).metric;
	gamma->configure(limits(), ExposureSettings{1000.0, 0.0});
	const TargetList edge = {square(0.42, 0.42, 0.16)}; /* its region spans the square's edges */
	const double on_edge = run(*gamma, 0, px, {1000.0, 0.0}, &edge).metric;
	EXPECT_GT(whole, 0.0);
	EXPECT_LT(on_flat, 0.5 * whole);
	EXPECT_GT(on_edge, 2.0 * whole);
}

TEST(DetectionFocus, ParametersAreListedAndChecked)
{
	DetectionFocusController c;
	std::string error;
	EXPECT_FALSE(c.parameters().set({{"detection-gain", 0.0}}, &error));
	EXPECT_FALSE(error.empty());
	EXPECT_FALSE(c.parameters().set({{"hold-frames", -1.0}}, &error));
	EXPECT_TRUE(c.parameters().set({{"damping", 0.3}, {"enlarge", 2.0}}, &error)) << error;
}

} // namespace
