/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * NoiseAwareController (Shin 2019, ALGORITHMS.md §6): the score by hand, the
 * sign of the noise term, pairing frames with the vertex they were taken
 * with, black and white starts, no limit cycle on a static scene, re-search
 * after a scene change, the per-frame cost, and the closed loop on the
 * simulator core (FrameRenderer, 3-frame delay) from 1/100× and 100× of the
 * oracle — the exposure value maximising this controller's own score over a
 * sweep of the same frame. Criterion as in test_gradient_closed_loop: within
 * 20 frames the score reaches ≥ 95 % of the oracle's and stays there,
 * varying by at most 5 % of it. Prints a markdown table.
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
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "autoexposure/delayed_settings.h"
#include "autoexposure/metering.h"
#include "autoexposure/metrics/noise_estimate.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/noise_aware_controller.h"
#include "autoexposure/probe_sweep.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"

using namespace autoexposure;

namespace {

ExposureSettings ev_setting(double us)
{
	ExposureSettings s;
	s.exposure_us = us;
	s.gain_db = 0.0;
	s.focus = 0.5;
	return s;
}

/* Shutter only, wide enough for 100× of any oracle in the sweep. */
ExposureLimits loop_limits()
{
	ExposureLimits l;
	l.exposure_min_us = 0.1;
	l.exposure_max_us = 1.0e9;
	l.gain_min_db = 0.0;
	l.gain_max_db = 0.0;
	return l;
}

/* ---- The score ---------------------------------------------------------- */

TEST(NoiseAwareScore, ByHandOnATinyImage)
{
	/*
	 * 4×4, columns 0.2 0.2 0.2 0.8, cells = 4 (a 2×2 grid of 2×2 cells).
	 * Gradient: Sobel (borders replicated) g_x = 4 · 0.6 = 2.4 at columns 2
	 * and 3 (their left and right neighbours differ by 0.6 in all three
	 * rows), 0 at columns 0 and 1, g_y = 0. m = 2.4 / (4√2) = 0.42426 > δ,
	 * so m̄ = v = ln(1000 (0.42426 − 0.06) + 1) / ln(1000 (1 − 0.06) + 1).
	 * Cells: left ones hold m̄ = 0 only, right ones v only: G = {0, v, 0, v},
	 * E(G) = v/2, s(G) = v/2 (population), L_grad = K_g · 1 = 2.
	 * Entropy: 12 pixels in bin 51 (0.2·256 = 51.2), 4 in bin 204: P = ¾, ¼,
	 * H = −(¾ log2 ¾ + ¼ log2 ¼) = 0.311278 + 0.5 = 0.811278 bits,
	 * L_ent = 0.811278 / 8 = 0.101410.
	 * Noise: interior pixels (1..2, 1..2): columns 1, 2 are 0.2 ≥ 15/255 so
	 * unsaturated, but |I ∗ M| = |d(y−1) − 2 d(y) + d(y+1)| with every row's
	 * second difference d equal is 0: σ = 0, L_noise = 0.
	 * f = 0.4 · 2 + 0.6 · 0.101410 − 0.4 · 0 = 0.860846.
	 */
	cv::Mat img(4, 4, CV_32F, cv::Scalar(0.2f));
	img.col(3).setTo(0.8f);
	NoiseAwareScoreParams p;
	p.cells = 4;
	const NoiseAwareScore s = NoiseAwareController::score(img, p);
	EXPECT_NEAR(s.gradient, 2.0, 1e-6);
	EXPECT_NEAR(s.entropy, 0.811278 / 8.0, 1e-6);
	EXPECT_NEAR(s.noise, 0.0, 1e-9);
	EXPECT_NEAR(s.total, 0.4 * 2.0 + 0.6 * 0.811278 / 8.0, 1e-6);
}

TEST(NoiseAwareScore, EvenGradientIsGuardedAndNoGradientScoresZero)
{
	/* Columns 0 0 1 1 with 2×2 cells: every cell holds the same m̄, s(G) = 0,
	 * floored at E(G)/10: L_grad = K_g · 10. */
	cv::Mat even(4, 4, CV_32F, cv::Scalar(0.0f));
	even.colRange(2, 4).setTo(1.0f);
	NoiseAwareScoreParams p;
	p.cells = 4;
	EXPECT_NEAR(NoiseAwareController::score(even, p).gradient, 20.0, 1e-9);
	cv::Mat flat(16, 16, CV_32F, cv::Scalar(0.5f));
	const NoiseAwareScore s = NoiseAwareController::score(flat, p);
	EXPECT_EQ(s.gradient, 0.0);
	EXPECT_EQ(s.entropy, 0.0);
	EXPECT_TRUE(std::isfinite(s.total));
}

TEST(NoiseAwareScore, NoiseIsTheWorkingImageSigmaInEightBitSteps)
{
	cv::Mat img(100, 100, CV_32F);
	cv::randn(img, 0.5, 0.01);
	NoiseAwareScoreParams p;
	const double sigma = noise_estimate(img, NoiseEstimateParams{});
	EXPECT_NEAR(NoiseAwareController::score(img, p).noise, 255.0 * sigma, 1e-9);
	EXPECT_NEAR(sigma, 0.01, 0.001);
}

/* A textured image: sinusoids plus a 16-px checkerboard, 0.05..0.95. */
cv::Mat texture(int w, int h)
{
	cv::Mat img(h, w, CV_32F);
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			img.at<float>(y, x) = static_cast<float>(
				0.5 + 0.2 * std::sin(x * 0.11) * std::cos(y * 0.07) +
				0.15 * std::sin(x * 0.031 + y * 0.05) +
				(((x / 16) + (y / 16)) % 2 ? 0.1 : -0.1)); /* edges for m̄ */
	return img;
}

TEST(NoiseAwareScore, TheNoiseTermLowersTheScore)
{
	const cv::Mat clean = texture(320, 200);
	cv::Mat noise(clean.size(), CV_32F);
	cv::RNG rng(7);
	rng.fill(noise, cv::RNG::NORMAL, 0.0, 4.0 / 255.0); /* σ = 4 steps of 8 bits */
	cv::Mat noisy = clean + noise;
	cv::min(cv::max(noisy, 0.0), 1.0, noisy);
	const NoiseAwareScoreParams p;
	const NoiseAwareScore a = NoiseAwareController::score(clean, p);
	const NoiseAwareScore b = NoiseAwareController::score(noisy, p);
	EXPECT_GT(b.noise, a.noise + 3.0);
	EXPECT_NEAR(b.noise, 4.0, 0.5);
	EXPECT_LT(b.total, a.total) << "clean " << a.total << " noisy " << b.total;
	/* The sign, explicitly: β > 0 subtracts. */
	NoiseAwareScoreParams no_beta = p;
	no_beta.beta = 0.0;
	EXPECT_NEAR(NoiseAwareController::score(noisy, no_beta).total - b.total, 0.4 * b.noise, 1e-9);
}

TEST(NoiseAwareController, ParametersAreDocumentedAndNamed)
{
	NoiseAwareController c;
	EXPECT_STREQ(c.name(), "noise-aware");
	for (const char *name : {"alpha", "beta", "kg", "ke", "cells", "percentile", "working-width",
				 "init-step", "reinit-drop", "tolerance", "max-step", "noise-scale"}) {
		bool found = false;
		for (const ParameterInfo &i : c.parameters().info())
			found |= i.name == name && !i.description.empty();
		EXPECT_TRUE(found) << name;
	}
	std::string error;
	EXPECT_TRUE(c.parameters().set({{"beta", 0.8}, {"cells", 64}}, &error)) << error;
	EXPECT_DOUBLE_EQ(c.score_params().beta, 0.8);
	EXPECT_EQ(c.score_params().cells, 64);
	std::unique_ptr<Controller> made = create_controller(Algorithm::NoiseAware, &error);
	ASSERT_TRUE(made) << error;
	EXPECT_STREQ(made->name(), "noise-aware");
}

/* ---- A simple synthetic camera: linear radiance · EV, noise, 8 bits ---------- */

class SyntheticCamera
{
public:
	SyntheticCamera(int w, int h) : radiance_(texture(w, h)), pixels_(static_cast<std::size_t>(w * h))
	{
		radiance_ *= 1.0 / 10000.0; /* mid-grey near EV 10 ms */
	}
	void set_brightness(double b) { brightness_ = b; }
	const ImageView &take(const ExposureSettings &s)
	{
		const double ev = exposure_value_us(s);
		std::normal_distribution<double> n(0.0, 1.0);
		for (int y = 0; y < radiance_.rows; y++)
			for (int x = 0; x < radiance_.cols; x++) {
				const double e = radiance_.at<float>(y, x) * ev * brightness_;
				const double v = e + n(rng_) * std::sqrt(std::max(e, 0.0) * 1e-4 + 1e-6);
				pixels_[static_cast<std::size_t>(y * radiance_.cols + x)] =
					static_cast<std::uint8_t>(std::clamp(std::lround(v * 255.0), 0L, 255L));
			}
		view_ = ImageView::gray8(pixels_.data(), radiance_.cols, radiance_.rows, radiance_.cols);
		return view_;
	}

private:
	cv::Mat radiance_;
	std::vector<std::uint8_t> pixels_;
	ImageView view_;
	double brightness_ = 1.0;
	std::mt19937 rng_{3};
};

struct Step {
	ExposureSettings taken_with;
	ControllerOutput out;
	WorkingImage working;
};

/* Runs @p ctrl through @p pipeline for one frame. */
template <typename Camera>
Step step(NoiseAwareController &ctrl, Camera &camera, DelayedSettings &pipeline, std::uint64_t n)
{
	static const MeteringSpec spec{};
	Step s;
	FrameContext ctx;
	ctx.frame = n;
	ctx.taken_with = pipeline.in_effect(n);
	ctx.image = &camera.take(ctx.taken_with);
	ctx.metering = &spec;
	ctx.meter = meter(*ctx.image, spec);
	s.taken_with = ctx.taken_with;
	s.out = ctrl.process(ctx);
	make_working_image(*ctx.image, 0, &s.working);
	if (s.out.has_request)
		pipeline.push(n, s.out.request);
	return s;
}

/* Frame @p n of @p cam taken with @p settings, metered full frame. */
FrameContext frame_of(SyntheticCamera &cam, const ExposureSettings &settings, std::uint64_t n = 0)
{
	static const MeteringSpec spec{};
	FrameContext ctx;
	ctx.frame = n;
	ctx.taken_with = settings;
	ctx.image = &cam.take(settings);
	ctx.metering = &spec;
	ctx.meter = meter(*ctx.image, spec);
	return ctx;
}

/* The Nelder-Mead path (sweep=0): one vertex per frame taken with it. */
TEST(NoiseAwareController, OnlyFramesTakenWithTheVertexAreScored)
{
	SyntheticCamera cam(160, 100);
	NoiseAwareController ctrl;
	std::string error;
	ASSERT_TRUE(ctrl.parameters().set({{"sweep", 0.0}, {"global-sweep", 0.0}}, &error)) << error;
	ctrl.configure(loop_limits(), ev_setting(10000.0)); /* mean 0.5: a search starts */
	FrameContext ctx = frame_of(cam, ev_setting(10000.0));
	const ControllerOutput first = ctrl.process(ctx);
	ASSERT_TRUE(first.has_request);
	EXPECT_EQ(ctrl.simplex().evaluations(), 1);
	/* Frames 1, 2 still taken with the old setting: the request repeats. */
	for (std::uint64_t n = 1; n <= 2; n++) {
		ctx.frame = n;
		const ControllerOutput o = ctrl.process(ctx);
		EXPECT_EQ(o.request, first.request);
		EXPECT_EQ(ctrl.simplex().evaluations(), 1);
	}
	/* Frame 3 taken with the vertex asked for: scored, and the next vertex asked. */
	ctx = frame_of(cam, first.request, 3);
	const ControllerOutput next = ctrl.process(ctx);
	EXPECT_EQ(ctrl.simplex().evaluations(), 2);
	EXPECT_NE(next.request, first.request);
}

/*
 * The sweep's parabola through (−1, 0.8), (0, 1.0), (1, 0.9):
 * a = (0.8 + 0.9)/2 − 1.0 = −0.15, b = (0.9 − 0.8)/2 = 0.05, vertex
 * −b/2a = 0.05/0.3 = 0.1667 steps towards the better neighbour. Not concave
 * (0.8, 0.9, 1.0): 0; far off-centre vertices are kept within ±½ step.
 */
TEST(NoiseAwareSweep, ParabolaVertexByHand)
{
	EXPECT_NEAR(ProbeSweep::parabola_vertex(0.8, 1.0, 0.9), 0.1667, 1e-4);
	EXPECT_NEAR(ProbeSweep::parabola_vertex(0.9, 1.0, 0.8), -0.1667, 1e-4);
	EXPECT_EQ(ProbeSweep::parabola_vertex(0.8, 0.9, 1.0), 0.0);
	/* (0, 1.0, 1.2): a = −0.4, b = 0.6, vertex 0.75 → kept at 0.5. */
	EXPECT_EQ(ProbeSweep::parabola_vertex(0.0, 1.0, 1.2), 0.5);
}

/*
 * sweep-falls 2: a side stops only after two falls in a row. Up probes (ratio
 * e, so offsets are ln EV): 1 scores 0.5 (one fall from the centre's 1.0),
 * 2 scores 0.8 (a rise: open), 3 scores 0.7 and 4 scores 0.6 (two falls:
 * closed). With one fall it closes at probe 1.
 */
TEST(NoiseAwareSweep, TwoFallsInARowStopASide)
{
	const double r = std::exp(1.0);
	for (int falls : {1, 2}) {
		ProbeSweep s;
		s.start(0.0, 1.0, r, 8, -0.5, 10.0, falls); /* down side: no probe within the limit */
		const double scores[] = {0.5, 0.8, 0.7, 0.6};
		int closed_at = 0;
		for (int k = 0; k < 4 && !s.done(); k++) {
			EXPECT_NEAR(s.next(), k + 1.0, 1e-12);
			s.observe(k + 1.0, scores[k], 1e-6);
			if (s.done())
				closed_at = k + 1;
		}
		EXPECT_EQ(closed_at, falls == 1 ? 1 : 4) << falls;
	}
}

/*
 * Probes asked for and not yet scored are in flight. A side stopped by a fall
 * (offset 1 below the centre) with offsets 2 and 3 already asked for: they
 * can still be scored, and one that beats the centre becomes the best.
 */
TEST(NoiseAwareSweep, ProbesInFlightAreScoredAfterTheSweepStops)
{
	ProbeSweep s;
	s.start(0.0, 1.0, std::exp(1.0), 8, -0.5, 10.0, 1); /* up side only */
	EXPECT_EQ(s.in_flight(), 0);
	for (int k = 1; k <= 3; k++)
		EXPECT_NEAR(s.next(), k, 1e-12);
	EXPECT_EQ(s.in_flight(), 3);
	s.observe(1.0, 0.5, 1e-6);
	ASSERT_TRUE(s.done());
	EXPECT_EQ(s.in_flight(), 2);
	double best = 0.0;
	EXPECT_NEAR(s.best(&best), 0.0, 1e-12);
	s.observe(2.0, 0.9, 1e-6);
	EXPECT_NEAR(s.best(&best), 0.0, 1e-12);
	s.observe(3.0, 1.5, 1e-6);
	EXPECT_EQ(s.in_flight(), 0);
	EXPECT_NEAR(s.best(&best), 3.0, 1e-12);
	EXPECT_DOUBLE_EQ(best, 1.5);
}

/*
 * predict: the parabola through the side's last three probes (0.8, 0.9, 0.95
 * at offsets 0, 1, 2): a = (0.8 + 0.95)/2 − 0.9 = −0.025, b = (0.95 − 0.8)/2
 * = 0.075, vertex −b/2a = 1.5 steps past offset 1, i.e. at 2.5. With probes
 * up to 3 asked for, the side stops on scoring offset 2; with only 2 asked
 * for (2.5 > 2), or without predict, it stays open.
 */
TEST(NoiseAwareSweep, PredictedPeakAlreadyAskedForStopsASide)
{
	EXPECT_NEAR(ProbeSweep::parabola_vertex_unclamped(0.8, 0.9, 0.95), 1.5, 1e-12);
	EXPECT_TRUE(std::isinf(ProbeSweep::parabola_vertex_unclamped(0.8, 0.9, 1.0)));
	const double r = std::exp(1.0);
	for (int asked : {2, 3}) {
		for (bool predict : {false, true}) {
			ProbeSweep s;
			s.start(0.0, 0.8, r, 8, 0.0, 10.0, 1, predict); /* up side only */
			for (int k = 0; k < asked; k++)
				EXPECT_NEAR(s.next(), k + 1.0, 1e-12);
			s.observe(1.0, 0.9, 1e-6);
			EXPECT_FALSE(s.done());
			s.observe(2.0, 0.95, 1e-6);
			EXPECT_EQ(s.done(), predict && asked == 3) << asked << " " << predict;
		}
	}
}

/*
 * The sweep (global-sweep=0: the one a search starts with) asks for a new
 * exposure value on every frame, without waiting for the control delay:
 * 10 ms · 2, 10 ms / 2, 10 ms · 4, … (sweep-ratio 2).
 */
TEST(NoiseAwareSweep, OneNewProbePerFrame)
{
	SyntheticCamera cam(160, 100);
	NoiseAwareController ctrl;
	std::string error;
	ASSERT_TRUE(ctrl.parameters().set({{"global-sweep", 0.0}}, &error)) << error;
	ctrl.configure(loop_limits(), ev_setting(10000.0)); /* mean 0.5: a search starts */
	FrameContext ctx = frame_of(cam, ev_setting(10000.0));
	const double expected[] = {20000.0, 5000.0, 40000.0};
	for (std::uint64_t n = 0; n < 3; n++) {
		ctx.frame = n;
		const ControllerOutput o = ctrl.process(ctx); /* still taken with 10 ms */
		ASSERT_TRUE(o.has_request);
		EXPECT_NEAR(exposure_value_us(o.request), expected[n], 1e-6 * expected[n]) << n;
	}
}

/*
 * global-sweep: the first frame starts the sweep at once, at global-ratio
 * 2.5 (no start-band fallback first): from 1 ms on the synthetic camera
 * (mean 0.5 at 10 ms, so a dim frame here, neither side closed) the first
 * requests are 1000 · 2.5 = 2500, 1000 / 2.5 = 400, 1000 · 6.25 = 6250 µs.
 * Without it the same frame first steps towards mid-grey (start-band).
 */
TEST(NoiseAwareSweep, GlobalSweepStartsOnTheFirstFrame)
{
	for (double global : {1.0, 0.0}) {
		SyntheticCamera cam(160, 100);
		NoiseAwareController ctrl;
		std::string error;
		ASSERT_TRUE(ctrl.parameters().set({{"global-sweep", global}}, &error)) << error;
		ctrl.configure(loop_limits(), ev_setting(1000.0));
		FrameContext ctx = frame_of(cam, ev_setting(1000.0));
		const double expected[] = {2500.0, 400.0, 6250.0};
		for (std::uint64_t n = 0; n < 3; n++) {
			ctx.frame = n;
			const ControllerOutput o = ctrl.process(ctx);
			ASSERT_TRUE(o.has_request);
			if (global > 0.5) {
				EXPECT_NEAR(exposure_value_us(o.request), expected[n], 1e-6 * expected[n]) << n;
			} else if (n == 0) {
				EXPECT_GT(std::fabs(exposure_value_us(o.request) - 2500.0), 1.0);
			}
		}
	}
}

/* Frames until the image is usable: neither half clipped nor half black. */
int frames_to_usable(double start_us)
{
	SyntheticCamera cam(320, 200);
	NoiseAwareController ctrl;
	ExposureLimits limits;
	limits.exposure_min_us = 1.0;
	limits.exposure_max_us = 1.0e7;
	limits.gain_max_db = 0.0;
	ctrl.configure(limits, ev_setting(start_us));
	DelayedSettings pipeline(3);
	pipeline.reset(ev_setting(start_us));
	for (std::uint64_t n = 0; n < 40; n++) {
		const Step s = step(ctrl, cam, pipeline, n);
		const double mean = cv::mean(s.working.luma)[0];
		if (s.working.saturated_fraction < 0.1 && s.working.dark_fraction < 0.1 &&
		    mean > 0.1 && mean < 0.9)
			return static_cast<int>(n);
	}
	return -1;
}

TEST(NoiseAwareController, BlackStartReachesAUsableImageWithin15Frames)
{
	const int n = frames_to_usable(1.0); /* all black: 255·0.5·1e-4 ≪ 1 step */
	EXPECT_GE(n, 0);
	EXPECT_LE(n, 15);
	std::printf("black start (1 µs): usable at frame %d\n", n);
}

TEST(NoiseAwareController, WhiteStartReachesAUsableImageWithin15Frames)
{
	const int n = frames_to_usable(1.0e7); /* all white */
	EXPECT_GE(n, 0);
	EXPECT_LE(n, 15);
	std::printf("white start (10 s): usable at frame %d\n", n);
}

TEST(NoiseAwareController, EmptyFramesAreLeftAlone)
{
	NoiseAwareController ctrl;
	ctrl.configure(loop_limits(), ev_setting(1000.0));
	FrameContext ctx;
	EXPECT_FALSE(ctrl.process(ctx).has_request);
}

/* Static scene: after convergence the request stays fixed; no new search. */
TEST(NoiseAwareController, NoLimitCycleOnAStaticScene)
{
	for (double start : {300.0, 10000.0, 200000.0}) {
		SCOPED_TRACE(start);
		SyntheticCamera cam(320, 200);
		NoiseAwareController ctrl;
		ctrl.configure(loop_limits(), ev_setting(start));
		DelayedSettings pipeline(3);
		pipeline.reset(ev_setting(start));
		int converged_at = -1;
		ExposureSettings held;
		int fixed = 0;
		for (std::uint64_t n = 0; n < 150; n++) {
			const Step s = step(ctrl, cam, pipeline, n);
			if (converged_at < 0 && s.out.state == ControllerState::Converged) {
				converged_at = static_cast<int>(n);
				held = s.out.request;
			}
			if (converged_at >= 0) {
				ASSERT_TRUE(s.out.has_request);
				EXPECT_EQ(s.out.request, held) << "frame " << n;
				EXPECT_EQ(s.out.state, ControllerState::Converged) << "frame " << n;
				fixed++;
			}
		}
		EXPECT_GE(converged_at, 0);
		EXPECT_LE(converged_at, 60);
		EXPECT_GE(fixed, 30);
		EXPECT_EQ(ctrl.searches(), 1);
	}
}

TEST(NoiseAwareController, SearchesAgainAfterASceneChangeThenHolds)
{
	SyntheticCamera cam(320, 200);
	NoiseAwareController ctrl;
	ctrl.configure(loop_limits(), ev_setting(10000.0));
	DelayedSettings pipeline(3);
	pipeline.reset(ev_setting(10000.0));
	ExposureSettings before, after;
	std::uint64_t n = 0;
	for (; n < 80; n++)
		before = step(ctrl, cam, pipeline, n).out.request;
	ASSERT_EQ(ctrl.searches(), 1);
	cam.set_brightness(1.0 / 6.0); /* the light dims */
	ControllerOutput last;
	for (; n < 220; n++)
		last = step(ctrl, cam, pipeline, n).out;
	EXPECT_EQ(ctrl.searches(), 2) << "exactly one new search";
	EXPECT_EQ(last.state, ControllerState::Converged);
	after = last.request;
	const double ratio = exposure_value_us(after) / exposure_value_us(before);
	EXPECT_GT(ratio, 3.0);
	EXPECT_LT(ratio, 12.0);
}

/* ---- Cost ---------------------------------------------------------------- */

TEST(NoiseAwareController, PerFrameCostAt1280x800)
{
	const int w = 1280, h = 800;
	std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w * h));
	std::mt19937 rng(5);
	const cv::Mat t = texture(w, h);
	std::normal_distribution<double> n(0.0, 2.0);
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			pixels[static_cast<std::size_t>(y * w + x)] = static_cast<std::uint8_t>(
				std::clamp(std::lround(t.at<float>(y, x) * 255.0 + n(rng)), 0L, 255L));
	const ImageView view = ImageView::gray8(pixels.data(), w, h, w);
	NoiseAwareController ctrl;
	ctrl.configure(loop_limits(), ev_setting(10000.0));
	static const MeteringSpec spec{};
	FrameContext ctx;
	ctx.image = &view;
	ctx.metering = &spec;
	ctx.meter = meter(view, spec);
	ctx.taken_with = ev_setting(10000.0);
	const int frames = 300;
	for (int i = 0; i < 20; i++) { /* warm up */
		ctx.frame = static_cast<std::uint64_t>(i);
		ctrl.process(ctx);
	}
	const auto t0 = std::chrono::steady_clock::now();
	for (int i = 0; i < frames; i++) {
		ctx.frame = static_cast<std::uint64_t>(20 + i);
		ctrl.process(ctx);
	}
	const double ms = std::chrono::duration<double, std::milli>(
				  std::chrono::steady_clock::now() - t0).count() / frames;
	std::printf("noise-aware per-frame cost at 1280x800 GRAY8, working width 320: %.3f ms\n", ms);
	RecordProperty("per_frame_ms", std::to_string(ms));
#ifdef AE_SANITIZED
	GTEST_SKIP() << "time bound not checked in a sanitizer build";
#endif
	EXPECT_LT(ms, 10.0); /* loose: shared CI machines; the target is ≤ 1 ms */
}

/* The closed loop against the oracle runs in tests/closedloop/test_gradient_closed_loop.cpp. */

} /* namespace */
