/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * GradientAscentController (Zhang, Forster & Scaramuzza 2017): M and
 * Δt ∂M/∂Δt on a tiny image against hand-computed values, the sign of the
 * derivative on simulated under- and over-exposed frames and on a frame
 * 53 % clipped (the official code's trap), black and white starts with a
 * 3-frame delay, a closed loop on the simulator core against an oracle
 * sweep of the same metric, and the per-frame cost at 1280×800.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "autoexposure/bracket_search.h"
#include "autoexposure/camera_response.h"
#include "autoexposure/controller.h"
#include "autoexposure/delayed_settings.h"
#include "autoexposure/gradient_ascent_controller.h"
#include "autoexposure/probe_sweep.h"
#include "autoexposure/metering.h"
#include "autoexposure/metrics/reference_kernels.h"
#include "autoexposure/metrics/soft_percentile.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"

#include "shutter_only.h"

using namespace autoexposure;

namespace {

constexpr double kPi = 3.14159265358979323846;

ExposureLimits wide_limits()
{
	return shutter_limits(0.1, 1.0e9);
}

/* A simulated GRAY8 camera on @p spec with a fixed noise seed. */
class Camera
{
public:
	Camera(const std::string &spec, int width, int height, std::uint32_t seed = 11)
		: width_(width), height_(height)
	{
		std::string error;
		std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open(spec, &error);
		if (!scene) {
			error_ = error;
			return;
		}
		renderer_ = std::make_unique<sim::FrameRenderer>(scene);
		renderer_->set_format({sim::OutputFormat::Gray8, width, height});
		renderer_->set_seed(seed);
		pixels_.resize(static_cast<std::size_t>(width) * height);
	}

	bool ok() const { return renderer_ != nullptr; }
	const std::string &error() const { return error_; }

	const ImageView &take(std::uint64_t index, const ExposureSettings &s)
	{
		sim::FrameRequest req;
		req.index = index;
		req.time_s = index / 30.0;
		req.settings = s;
		renderer_->render(req, pixels_.data(), width_);
		view_ = ImageView::gray8(pixels_.data(), width_, height_, width_);
		return view_;
	}

	ControllerOutput process(Controller &c, std::uint64_t index, const ExposureSettings &s,
				 MeteringResult *metered = nullptr)
	{
		static const MeteringSpec spec{};
		FrameContext ctx;
		ctx.frame = index;
		ctx.image = &take(index, s);
		ctx.taken_with = s;
		ctx.metering = &spec;
		ctx.meter = meter(*ctx.image, spec);
		if (metered)
			*metered = ctx.meter;
		return c.process(ctx);
	}

private:
	int width_, height_;
	std::unique_ptr<sim::FrameRenderer> renderer_;
	std::vector<std::uint8_t> pixels_;
	ImageView view_;
	std::string error_;
};

WorkingImage working_of(const ImageView &view, int width = 320)
{
	WorkingImage w;
	make_working_image(view, width, &w);
	return w;
}

/* Unnormalised soft-percentile weight of rank i (1..S), as the thesis' eq. 3.15. */
double raw_w(int i, int s, double p, double k)
{
	const double ps = p * s;
	if (i <= ps)
		return std::pow(std::sin(kPi * i / (2.0 * ps)), k);
	return std::pow(std::max(0.0, std::sin(kPi / 2.0 - kPi * (i - ps) / (2.0 * (s - ps)))), k);
}

} /* namespace */

TEST(GradientAscentParameters, DefaultsAndFactory)
{
	GradientAscentController c;
	EXPECT_STREQ(c.name(), "gradient-ascent");
	std::map<std::string, double> d;
	for (const ParameterInfo &i : c.parameters().info())
		d[i.name] = i.default_value;
	EXPECT_EQ(d.at("p"), 0.7);
	EXPECT_EQ(d.at("k"), 5.0);
	EXPECT_EQ(d.at("step"), 0.8);
	EXPECT_EQ(d.at("max-step"), 1.1);
	EXPECT_EQ(d.at("working-width"), 320.0);
	EXPECT_EQ(d.at("saturated-share"), 0.9);
	EXPECT_EQ(d.at("saturation-term"), 0.0);
	EXPECT_EQ(d.at("global-sweep"), 1.0);
	EXPECT_EQ(d.at("global-ratio"), 2.5);
	EXPECT_EQ(d.at("global-falls"), 3.0);
	EXPECT_FALSE(d.count("global-close")); /* decided: a clipped probe closes its side */
	EXPECT_EQ(d.at("global-fine-ratio"), 1.15);
	EXPECT_FALSE(d.count("global-fine-predict")); /* decided: no prediction stop */
	EXPECT_EQ(d.at("converged-band"), 0.3);
	EXPECT_EQ(d.at("dark-share"), 0.5);
	EXPECT_EQ(d.at("fast-start"), 1.0);
	EXPECT_FALSE(d.count("clip-knee")); /* retired: J is not tapered */
	EXPECT_EQ(d.at("clipped-samples"), 1.0);
	EXPECT_TRUE(d.count("converged-band"));
	EXPECT_TRUE(d.count("search-max-step"));
	EXPECT_EQ(c.response().name(), CameraResponse().name());
	std::string error;
	auto made = create_controller(Algorithm::GradientAscent, &error);
	ASSERT_TRUE(made) << error;
	EXPECT_STREQ(made->name(), "gradient-ascent");
}

/*
 * A 4×1 image, linear response (J = 1/g′(I) = I, no taper), p 0.7,
 * k 5. Sobel/4 with replicated borders on one row: gx(x) = L(x+1) − L(x−1),
 * gy = 0, so G = gx², ∇J·∇L = Jx · gx, d = 2 gx Jx.
 *
 * S = 4, pS = 2.8. Raw weights by rank: W1 = sin(π/5.6)^5 = 0.5320^5 =
 * 0.04261, W2 = sin(2π/5.6)^5 = 0.9010^5 = 0.5938, W3 = sin(π/2 − π·0.2/2.4)^5
 * = 0.9659^5 = 0.8408, W4 = sin(0)^5 = 0; N = 1.4772. Ties share their
 * ranks' mean weight: the two zero gradients ranks 1–2, w_lo = (W1+W2)/2N =
 * 0.2154; the two edges ranks 3–4, w_hi = W3/2N = 0.2846.
 *
 * (a) L = [0.2 0.2 0.95 0.95]: J(0.95) = 0.95.
 *     gx = [0 0.75 0.75 0], G = 0.5625 at x = 1, 2; Jx = 0.95 − 0.2 = 0.75;
 *     d = 2 · 0.75 · 0.75 = 1.125 = 2G. M = 2 w_hi 0.5625 = 0.3202,
 *     D = 2 w_hi 1.125 = 0.6404, D/M = 2 (> 0: brighten).
 *     No saturated pixel (0.95 < 0.98).
 * (b) L = [0.5 0.5 0.99 0.99]: J(0.99) = 0.99; gx = 0.49, G = 0.2401,
 *     Jx = 0.49, d = 2G = 0.4802. x = 3 is saturated (0.99 ≥ 0.98) with
 *     G = 0: the thesis' −2 (in units of M) with its weight w_lo.
 *     M = 2 w_hi 0.2401 = 0.13667, D = 2 w_hi 0.4802 − 2 M w_lo =
 *     0.27333 − 0.05888 = 0.21446, D/M = 2 (1 − w_lo) = 1.5692: the term
 *     alone pulls the slope below 2.
 */
TEST(GradientAscentDerivative, TinyImageByHand)
{
	GradientAscentController c;
	c.set_response(CameraResponse::linear());
	std::string error;
	/* The thesis' saturation term (off by default) is part of (b). */
	ASSERT_TRUE(c.parameters().set({{"saturation-term", 2.0}}, &error)) << error;
	const double n = raw_w(1, 4, 0.7, 5) + raw_w(2, 4, 0.7, 5) + raw_w(3, 4, 0.7, 5) +
			 raw_w(4, 4, 0.7, 5);
	EXPECT_NEAR(n, 1.4772, 1e-3);
	const double w_lo = (raw_w(1, 4, 0.7, 5) + raw_w(2, 4, 0.7, 5)) / (2.0 * n);
	const double w_hi = (raw_w(3, 4, 0.7, 5) + raw_w(4, 4, 0.7, 5)) / (2.0 * n);
	EXPECT_NEAR(w_lo, 0.2154, 1e-4);
	EXPECT_NEAR(w_hi, 0.2846, 1e-4);

	{
		cv::Mat l = (cv::Mat_<float>(1, 4) << 0.2f, 0.2f, 0.95f, 0.95f);
		const auto a = c.analyse(l);
		EXPECT_NEAR(a.metric, 2.0 * w_hi * 0.5625, 1e-5);
		EXPECT_NEAR(a.metric, 0.3202, 1e-4);
		EXPECT_NEAR(a.derivative, 2.0 * w_hi * 1.125, 2e-3); /* J from tables: ~0.2 % */
		EXPECT_NEAR(a.slope, 2.0, 3e-3);
		EXPECT_NEAR(GradientAscentController::metric(l), a.metric, 1e-7);
	}
	{
		cv::Mat l = (cv::Mat_<float>(1, 4) << 0.5f, 0.5f, 0.99f, 0.99f);
		const auto a = c.analyse(l);
		const double m = 2.0 * w_hi * 0.2401;
		EXPECT_NEAR(a.metric, m, 1e-5);
		const double d = 2.0 * w_hi * 2.0 * 0.49 * 0.49 - 2.0 * m * w_lo;
		EXPECT_NEAR(d, 0.21446, 1e-4);
		EXPECT_NEAR(a.derivative, d, 5e-4);
		EXPECT_NEAR(a.slope, 2.0 * (1.0 - w_lo), 3e-3);
	}
	/* With a gamma response J = I/2.2 and no taper: D/M = 2/2.2 on any unclipped image. */
	{
		c.set_response(CameraResponse::gamma(2.2));
		cv::Mat l = (cv::Mat_<float>(1, 4) << 0.2f, 0.2f, 0.6f, 0.6f);
		EXPECT_NEAR(c.analyse(l).slope, 2.0 / 2.2, 2e-3);
	}
}

/*
 * clipped-samples: an 8×2 GRAY8 source area-downsampled by 2 (working width
 * 4) to L = [0.2 0.2 0.9 0.9]. The two right blocks hold two samples at the
 * top code (255) and two at 204 (0.8): c = 0.5, L = (2 · 1 + 2 · 0.8)/4 =
 * 0.9, L_u = (0.9 − 0.5)/0.5 = 0.8, J = (1 − c) · L_u = 0.4 (linear
 * response): brightening by dt/t raises only the unclipped samples, the
 * block mean by 0.4 dt/t. The left blocks: J = L = 0.2.
 * gx = 0.7 at x = 1, 2 (G = 0.49), Jx = 0.4 − 0.2 = 0.2, d = 2 · 0.7 · 0.2
 * = 0.28: D/M = 0.28/0.49 = 0.5714 (no pixel with G = 0 is black or
 * saturated: L 0.2 and 0.9). From the working level alone, J(0.9) = 0.9
 * and D/M = 2 (the same edge as if nothing clipped).
 */
TEST(GradientAscentDerivative, ClippedSamplesByHand)
{
	std::vector<std::uint8_t> px(16);
	for (int y = 0; y < 2; y++)
		for (int x = 0; x < 8; x++)
			px[y * 8 + x] = x < 4 ? 51 : (y == 0 ? 255 : 204);
	const ImageView view = ImageView::gray8(px.data(), 8, 2, 8);
	const WorkingImage w = working_of(view, 4);
	ASSERT_EQ(w.luma.cols, 4);
	ASSERT_EQ(w.luma.rows, 1);
	EXPECT_NEAR(w.luma.at<float>(0, 2), 0.9, 1e-6);

	GradientAscentController c;
	c.set_response(CameraResponse::linear());
	const auto a = c.analyse(w, view);
	EXPECT_NEAR(a.slope, 0.28 / 0.49, 3e-3);
	EXPECT_NEAR(a.slope, 0.5714, 3e-3);
	EXPECT_NEAR(a.metric, GradientAscentController::metric(w.luma), 1e-7);

	std::string error;
	ASSERT_TRUE(c.parameters().set({{"clipped-samples", 0.0}}, &error)) << error;
	EXPECT_NEAR(c.analyse(w, view).slope, 2.0, 3e-3);
}

/*
 * The procedural room (builtin:default) at 640×480: mid-grey near 10 ms.
 * (Not 300 µs: the lamp starts to clip there and M measurably falls, by
 * finite differences of the rendered frames d ln M/d ln Δt ≈ −0.4.)
 * Under-exposed frames have ∂M/∂Δt > 0, over-exposed ones < 0, with the
 * fallbacks off so the derivative alone decides the step's sign.
 */
TEST(GradientAscentDerivative, UnderExposedPositiveOverExposedNegative)
{
	Camera cam("builtin:default", 640, 480);
	ASSERT_TRUE(cam.ok()) << cam.error();
	for (double us : {600.0, 1000.0, 2000.0, 100000.0, 200000.0}) {
		GradientAscentController c;
		std::string error;
		ASSERT_TRUE(c.parameters().set({{"saturated-share", 1.0}, {"dark-share", 1.0},
						{"fast-start", 0.0}, {"global-sweep", 0.0}},
					       &error))
			<< error;
		c.configure(wide_limits(), shutter(us));
		const ControllerOutput out = cam.process(c, 0, shutter(us));
		ASSERT_TRUE(out.has_request);
		const double ratio = exposure_value_us(out.request) / us;
		const auto &a = c.last_analysis();
		if (us < 10000.0) {
			EXPECT_GT(a.derivative, 0.0) << us;
			EXPECT_GT(ratio, 1.0) << us;
		} else {
			EXPECT_LT(a.derivative, 0.0) << us;
			EXPECT_LT(ratio, 1.0) << us;
		}
		EXPECT_LE(std::fabs(std::log(ratio)), std::log(1.1) + 1e-9) << "max-step";
	}
}

/*
 * The official code's trap: on a frame 53 % clipped (at full resolution) its
 * derivative stays positive. Here, with the thesis' saturation term
 * (saturation-term 2), it is negative (clipped samples, counted at full
 * resolution, do not respond), and the step is down both with the clipped
 * fallback off and at saturated-share 0.5. Without the term (the default) D
 * follows M, which on this room still rises to its peak near 97 ms
 * (docs/benchmarks.md). The exposure giving 53 % clipping is found by bisection.
 */
TEST(GradientAscentDerivative, FiftyThreePercentClippedStepsDown)
{
	Camera cam("builtin:default", 640, 480);
	ASSERT_TRUE(cam.ok()) << cam.error();
	double lo = 1000.0, hi = 1.0e7, us = 0.0, sat = 0.0;
	for (int it = 0; it < 60; it++) {
		us = std::sqrt(lo * hi);
		sat = working_of(cam.take(0, shutter(us))).saturated_fraction;
		if (std::fabs(sat - 0.53) < 0.005)
			break;
		(sat < 0.53 ? lo : hi) = us;
	}
	ASSERT_NEAR(sat, 0.53, 0.01) << us;
	const WorkingImage w = working_of(cam.take(0, shutter(us)));
	std::printf("53 %% clipped at %.0f µs: working-image mean %.3f, full-res clipped %.3f\n", us,
		    cv::mean(w.luma)[0], w.saturated_fraction);

	for (double share : {1.0, 0.5}) {
		GradientAscentController c;
		std::string error;
		ASSERT_TRUE(c.parameters().set({{"saturated-share", share}, {"global-sweep", 0.0},
						{"saturation-term", 2.0}},
					       &error))
			<< error;
		c.configure(wide_limits(), shutter(us));
		const ControllerOutput out = cam.process(c, 0, shutter(us));
		if (share >= 1.0) {
			EXPECT_LT(c.last_analysis().derivative, 0.0);
		}
		EXPECT_LT(exposure_value_us(out.request), us) << "saturated-share " << share;
	}
	/* Without the thesis' term (the default) D is positive here, as M itself
	 * still rises towards its peak near 97 ms: for the record. */
	{
		GradientAscentController plain;
		std::printf("without the saturation term D = %.3g\n",
			    plain.analyse(w, cam.take(0, shutter(us))).derivative);
	}
	/* The official code's J (working level only, no taper): its sign, for the record. */
	GradientAscentController official;
	std::string error;
	ASSERT_TRUE(official.parameters().set({{"clipped-samples", 0.0}}, &error)) << error;
	std::printf("without the taper (official J) D = %.3g\n", official.analyse(w.luma).derivative);
}

/*
 * The search's secant: too dark at 100 µs (strength 1), too bright at 400 µs
 * (strength 3): the strength falls linearly in ln EV to 0 at a share
 * 1/(1 + 3) = 0.25 of the bracket, 100 · 4^0.25 = 141.42 µs, a log step of
 * ln(141.42/400) = −1.0397 from 400 µs. Strengths 1 and 99 put it at 0.01,
 * kept at 15 % inside: 100 · 4^0.15 = 123.11 µs.
 */
TEST(BracketSearchSecant, StepsToTheInterpolatedZero)
{
	BracketSearch s;
	s.start(true);
	EXPECT_NEAR(s.step(100.0, 1.0, 0.5, 2.0, 0.0, 1.0), 0.5, 1e-12); /* one end only */
	EXPECT_NEAR(s.step(400.0, -1.0, -0.5, 2.0, 0.0, 3.0), -1.0397, 1e-4);
	EXPECT_TRUE(s.active());

	BracketSearch skewed;
	skewed.start(true);
	skewed.step(100.0, 1.0, 0.5, 2.0, 0.0, 1.0);
	EXPECT_NEAR(400.0 * std::exp(skewed.step(400.0, -1.0, -0.5, 2.0, 0.0, 99.0)), 123.11, 0.01);

	/* Without strengths: the bracket is halved, as before. */
	BracketSearch plain;
	plain.start(true);
	plain.step(100.0, 1.0, 0.5, 2.0);
	EXPECT_NEAR(plain.step(400.0, -1.0, -2.0, 2.0), 0.5 * std::log(100.0 / 400.0), 1e-12);
}

/* In flight: the frames after a decision, taken with the old setting, repeat it. */
TEST(GradientAscentDelay, FramesInFlightRepeatTheDecision)
{
	Camera cam("builtin:default", 320, 240, 3);
	ASSERT_TRUE(cam.ok());
	GradientAscentController c;
	std::string error;
	ASSERT_TRUE(c.parameters().set({{"global-sweep", 0.0}}, &error)) << error;
	c.configure(wide_limits(), shutter(2000.0));
	const ControllerOutput first = cam.process(c, 0, shutter(2000.0));
	ASSERT_NE(exposure_value_us(first.request), 2000.0);
	for (std::uint64_t n = 1; n < 3; n++)
		EXPECT_EQ(cam.process(c, n, shutter(2000.0)).request, first.request) << n;
	EXPECT_NE(cam.process(c, 3, first.request).request, first.request);
}

/*
 * ProbeSweep::close() and best(), as the global sweep uses them (ratio e, so
 * offsets are ln EV): centre 0 scores 0.2; probe +1 scores 0.6, −1 scores
 * 0.1. best() is +1 (0.6). Closing the upper side (a clipped probe) leaves
 * only darker probes: the next is −2; closing the lower one ends the sweep.
 * The estimate is +1 itself: its upper neighbour +2 was never scored, so
 * no parabola moves it.
 */
TEST(GradientAscentGlobalSweep, CloseAndBestByHand)
{
	const double r = std::exp(1.0);
	ProbeSweep s;
	s.start(0.0, 0.2, r, 8, -10.0, 10.0, 3);
	double score = -1.0;
	EXPECT_NEAR(s.best(&score), 0.0, 1e-12);
	EXPECT_NEAR(score, 0.2, 1e-12);
	EXPECT_NEAR(s.next(), 1.0, 1e-12);
	EXPECT_NEAR(s.next(), -1.0, 1e-12);
	s.observe(1.0, 0.6, 1e-6);
	s.observe(-1.0, 0.1, 1e-6);
	EXPECT_NEAR(s.best(&score), 1.0, 1e-12);
	EXPECT_NEAR(score, 0.6, 1e-12);
	s.close(true);
	EXPECT_FALSE(s.done());
	EXPECT_NEAR(s.next(), -2.0, 1e-12);
	s.close(false);
	EXPECT_TRUE(s.done());
	EXPECT_NEAR(s.estimate(), 1.0, 1e-12);
}

/*
 * refine_around_best: after a coarse sweep of ratio e (steps of 1 in ln EV)
 * whose best probe is +1 (0.6), a fine one of ratio e^0.5 has ceil(1/0.5) =
 * 2 probes a side, within one coarse step: +1.5, +0.5, +2, 0, then done.
 * With a limit at 1.8 the upper side ends at +1.5.
 */
TEST(GradientAscentGlobalSweep, RefineAroundBestByHand)
{
	const double r = std::exp(1.0);
	for (double upper : {10.0, 1.8}) {
		ProbeSweep s;
		s.start(0.0, 0.2, r, 8, -10.0, 10.0, 3);
		s.next();
		s.observe(1.0, 0.6, 1e-6);
		s.refine_around_best(std::exp(0.5), -10.0, upper);
		double score = 0.0;
		EXPECT_NEAR(s.best(&score), 1.0, 1e-12);
		EXPECT_NEAR(score, 0.6, 1e-12);
		const std::vector<double> expected =
			upper > 5.0 ? std::vector<double>{1.5, 0.5, 2.0, 0.0} : std::vector<double>{1.5, 0.5, 0.0};
		for (double e : expected) {
			ASSERT_FALSE(s.done()) << upper;
			EXPECT_NEAR(s.next(), e, 1e-12) << upper;
		}
		EXPECT_TRUE(s.done()) << upper;
	}
}

/*
 * set_drop (ratio e, so offsets are ln EV; three falls in a row to stop):
 * centre 1.0, up probes +1 scores 0.8 (a fall, 0.8 ≥ 0.6 · 1.0: open), +2
 * scores 0.5 (a fall below 0.6 · 1.0 = 0.6: closed at once with drop 0.6;
 * without it two falls so far, open).
 */
TEST(GradientAscentGlobalSweep, DeepFallStopsASideByHand)
{
	const double r = std::exp(1.0);
	for (double drop : {0.0, 0.6}) {
		ProbeSweep s;
		s.set_drop(drop);
		s.start(0.0, 1.0, r, 8, 0.0, 10.0, 3); /* up side only */
		EXPECT_NEAR(s.next(), 1.0, 1e-12);
		EXPECT_NEAR(s.next(), 2.0, 1e-12);
		s.observe(1.0, 0.8, 1e-6);
		EXPECT_FALSE(s.done()) << drop;
		s.observe(2.0, 0.5, 1e-6);
		EXPECT_EQ(s.done(), drop > 0.0) << drop;
	}
}

/* Uniform frames: black up by search-max-step, white down by it, grey towards 0.5. */
TEST(GradientAscentFallback, UniformFrames)
{
	for (std::uint8_t level : {std::uint8_t{0}, std::uint8_t{255}, std::uint8_t{64}}) {
		GradientAscentController c;
		std::string error;
		ASSERT_TRUE(c.parameters().set({{"global-sweep", 0.0}}, &error)) << error;
		c.configure(wide_limits(), shutter(1000.0));
		std::vector<std::uint8_t> px(64 * 48, level);
		const ImageView view = ImageView::gray8(px.data(), 64, 48, 64);
		static const MeteringSpec spec{};
		FrameContext ctx;
		ctx.image = &view;
		ctx.taken_with = shutter(1000.0);
		ctx.metering = &spec;
		ctx.meter = meter(view, spec);
		const ControllerOutput out = c.process(ctx);
		ASSERT_TRUE(out.has_request);
		const double ratio = exposure_value_us(out.request) / 1000.0;
		if (level == 0)
			EXPECT_NEAR(ratio, 8.0, 1e-9);
		else if (level == 255)
			EXPECT_NEAR(ratio, 0.125, 1e-9);
		else
			EXPECT_NEAR(ratio, 0.5 / (64.0 / 255.0), 1e-9);
	}
}

/* Black (10 µs) and white (10 s) starts reach mean 0.1..0.9 within 15 frames, delay 3. */
TEST(GradientAscentFallback, BlackAndWhiteStartsReachAUsableImage)
{
	for (double start_us : {10.0, 1.0e7}) {
		Camera cam("builtin:default", 320, 240, 3);
		ASSERT_TRUE(cam.ok());
		GradientAscentController c;
		c.configure(wide_limits(), shutter(start_us));
		DelayedSettings pipeline(3);
		pipeline.reset(shutter(start_us));
		int usable = -1;
		std::string trace;
		for (int n = 0; n < 40 && usable < 0; n++) {
			const auto frame = static_cast<std::uint64_t>(n);
			const ExposureSettings taken = pipeline.in_effect(frame);
			MeteringResult m;
			const ControllerOutput out = cam.process(c, frame, taken, &m);
			if (n == 0) {
				if (start_us < 100.0)
					ASSERT_LT(m.mean, 0.005);
				else
					ASSERT_GT(m.saturated_fraction, 0.95);
			}
			trace += std::to_string(n) + ": " + std::to_string(exposure_value_us(taken)) +
				 " µs mean " + std::to_string(m.mean) + "\n";
			if (m.mean >= 0.1 && m.mean <= 0.9 && out.metric > 1e-6)
				usable = n;
			ASSERT_TRUE(out.has_request);
			pipeline.push(frame, out.request);
		}
		EXPECT_GE(usable, 0) << start_us << "\n" << trace;
		EXPECT_LE(usable, 15) << start_us << "\n" << trace;
		std::printf("start %.0f µs: usable at frame %d\n", start_us, usable);
	}
}

/* The closed loop against the oracle runs in tests/closedloop/test_gradient_closed_loop.cpp. */

TEST(GradientAscentCost, PerFrameAt1280x800)
{
	Camera cam("builtin:default", 1280, 800);
	ASSERT_TRUE(cam.ok());
	std::vector<std::vector<std::uint8_t>> frames;
	std::vector<ImageView> views;
	const int kDistinct = 8;
	for (int i = 0; i < kDistinct; i++) {
		const ImageView &v = cam.take(static_cast<std::uint64_t>(i), shutter(2000.0 * (1 + i)));
		frames.emplace_back(v.data, v.data + static_cast<std::size_t>(1280) * 800);
	}
	for (int i = 0; i < kDistinct; i++)
		views.push_back(ImageView::gray8(frames[i].data(), 1280, 800, 1280));
	GradientAscentController c;
	c.configure(wide_limits(), shutter(1000.0));
	static const MeteringSpec spec{};
	const int kRuns = 300;
	double best = HUGE_VAL, total = 0.0;
	for (int n = 0; n < kRuns; n++) {
		FrameContext ctx;
		ctx.frame = static_cast<std::uint64_t>(n);
		ctx.image = &views[n % kDistinct];
		ctx.taken_with = shutter(1000.0 * (1.0 + 0.01 * n)); /* never the decided one */
		ctx.metering = &spec;
		const auto t0 = std::chrono::steady_clock::now();
		const ControllerOutput out = c.process(ctx);
		const auto t1 = std::chrono::steady_clock::now();
		ASSERT_TRUE(out.has_request);
		const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
		best = std::min(best, ms);
		total += ms;
	}
	std::printf("gradient-ascent process() at 1280x800 GRAY8: mean %.3f ms, best %.3f ms\n",
		    total / kRuns, best);
#ifdef AE_SANITIZED
	GTEST_SKIP() << "time bound not checked in a sanitizer build";
#endif
	EXPECT_LT(best, 5.0);
}

/*
 * The controller's own Sobel (row by row, no filter engine allocated per
 * frame) gives cv::Sobel's values to the bit: M through it equals M through
 * cv::Sobel exactly, on odd, tiny and working sizes, with clipped areas.
 */
TEST(GradientAscentMetric, OwnSobelMatchesOpenCvToTheBit)
{
	const cv::Size sizes[] = {{1, 1}, {1, 5}, {5, 1}, {2, 3}, {7, 5}, {33, 17}, {250, 160}, {320, 200}};
	cv::RNG rng(18);
	for (const cv::Size &size : sizes) {
		cv::Mat img(size, CV_32FC1);
		rng.fill(img, cv::RNG::UNIFORM, -0.2, 1.2);
		img = cv::min(cv::max(img, 0.0), 1.0);
		/* Quantised like a working image: sums of codes over f² · max. */
		img.convertTo(img, CV_32FC1, 4095.0);
		cv::Mat q;
		img.convertTo(q, CV_16U);
		q.convertTo(img, CV_32FC1, 1.0 / 4095.0);

		cv::Mat gx, gy;
		cv::Sobel(img, gx, CV_32F, 1, 0, 3, 0.25, 0.0, cv::BORDER_REPLICATE);
		cv::Sobel(img, gy, CV_32F, 0, 1, 3, 0.25, 0.0, cv::BORDER_REPLICATE);
		std::vector<float> g;
		for (int y = 0; y < img.rows; y++)
			for (int x = 0; x < img.cols; x++) {
				const float a = gx.at<float>(y, x), b = gy.at<float>(y, x);
				g.push_back(a * a + b * b);
			}
		const double reference = soft_percentile(g, 0.7, 5.0, 4096);
		EXPECT_EQ(GradientAscentController::metric(img, 0.7, 5.0), reference)
			<< size.width << "x" << size.height;
	}
}

/*
 * The vectorised kernels against the scalar reference (reference_kernels():
 * cv::Sobel, the branchy J loop, the saturated weights always summed, one
 * float sum per row), on the simulated room from black to mostly clipped at
 * 752×480 (factor 3, clipped shares) and 1280×800, with the saturation term
 * off (the default) and on: J, the Sobel and the bins are the same to the
 * bit, the row sums in eight lanes round differently, within 1e-5 of M.
 */
TEST(GradientAscentKernels, FastMatchesTheReference)
{
	const int sizes[][2] = {{752, 480}, {1280, 800}};
	double worst = 0.0;
	for (const auto &size : sizes) {
		Camera cam("builtin:default", size[0], size[1]);
		ASSERT_TRUE(cam.ok()) << cam.error();
		for (double us : {20.0, 300.0, 3000.0, 30000.0, 300000.0}) {
			const ImageView &view = cam.take(1, shutter(us));
			const WorkingImage w = working_of(view);
			for (double term : {0.0, 2.0}) {
				GradientAscentController fast, reference;
				std::string error;
				ASSERT_TRUE(fast.parameters().set({{"saturation-term", term}}, &error)) << error;
				ASSERT_TRUE(reference.parameters().set({{"saturation-term", term}}, &error));
				set_reference_kernels(true);
				const GradientAscentController::Analysis r = reference.analyse(w, view);
				const GradientAscentController::Analysis r_level = reference.analyse(w.luma);
				set_reference_kernels(false);
				const GradientAscentController::Analysis f = fast.analyse(w, view);
				const GradientAscentController::Analysis f_level = fast.analyse(w.luma);
				/* The running sums round differently: pinned to 1e-5 of M. */
				const double tol = 1e-5 * r.metric, tol_level = 1e-5 * r_level.metric;
				EXPECT_NEAR(f.metric, r.metric, tol) << us << " µs, term " << term;
				EXPECT_NEAR(f.derivative, r.derivative, tol) << us << " µs, term " << term;
				EXPECT_NEAR(f_level.metric, r_level.metric, tol_level) << us << " µs";
				EXPECT_NEAR(f_level.derivative, r_level.derivative, tol_level) << us << " µs";
				worst = std::max({worst, std::fabs(f.metric - r.metric) / r.metric,
						  std::fabs(f.derivative - r.derivative) / r.metric});
				if (us == 3000.0) {
					EXPECT_GT(f.metric, 0.0); /* not all trivially 0 */
				}
			}
		}
	}
	std::printf("gradient-ascent kernels: largest |fast - reference| / M %.2e\n", worst);
}
