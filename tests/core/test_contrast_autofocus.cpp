/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Contrast autofocus around `mean` on the simulated camera (lens sharp at
 * focus 0.5): the focus climbs to the sharp position while `mean` keeps
 * the brightness at its target; the focus measure; bad input.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "autoexposure/contrast_autofocus.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/defocus_blur.h"
#include "focus_loop_limits.h"

using namespace autoexposure;

TEST(ContrastAutofocus, FocusMeasureFallsWithBlurNotWithExposure)
{
	std::mt19937 rng(3);
	std::uniform_real_distribution<float> u(0.2f, 0.6f);
	cv::Mat t(120, 160, CV_32F);
	for (int y = 0; y < t.rows; y++)
		for (int x = 0; x < t.cols; x++)
			t.at<float>(y, x) = u(rng);
	cv::Mat blurred;
	cv::GaussianBlur(t, blurred, cv::Size(0, 0), 1.5);
	const double sharp = ContrastAutofocus::focus_measure(t);
	EXPECT_GT(sharp, 2.0 * ContrastAutofocus::focus_measure(blurred));
	/* Half the exposure (a linear sensor): the same measure. */
	EXPECT_NEAR(ContrastAutofocus::focus_measure(t * 0.5), sharp, 1e-6 * sharp);
	EXPECT_EQ(ContrastAutofocus::focus_measure(cv::Mat(8, 8, CV_32F, cv::Scalar(0.0))), 0.0);
	EXPECT_EQ(ContrastAutofocus::focus_measure(cv::Mat()), 0.0);
}

TEST(ContrastAutofocus, MeanPlusAutofocusReachesSharpFocusAndTarget)
{
	std::string error;
	std::unique_ptr<Controller> c = with_contrast_autofocus(create_controller(Algorithm::Mean, &error));
	ASSERT_TRUE(c) << error;
	EXPECT_STREQ(c->name(), "mean+contrast-af");
	/* The inner controller's tunables and the af- ones in one table. */
	ASSERT_TRUE(c->parameters().set({{"damping", 0.6}, {"af-min-step", 0.005}}, &error)) << error;
	c->set_target(0.4);

	std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open("builtin:default", &error);
	ASSERT_TRUE(scene) << error;
	sim::SimulatedCamera cam(scene, 320, 240, 5);
	sim::LoopOptions o;
	o.control_delay = 3;
	o.frames = 200;
	o.limits = focus_loop_limits();
	ExposureSettings start;
	start.exposure_us = 300.0;
	start.focus = 0.05;
	const std::vector<sim::LoopFrame> frames = sim::run_closed_loop(cam, *c, start, o);
	const sim::LoopFrame &last = frames.back();
	/* Sharp near 0.5 (the room is at 1.7–2 m, 2 m focuses at 0.5) ... */
	EXPECT_NEAR(last.taken_with.focus, sim::kInFocusPosition, 0.1);
	EXPECT_NEAR(last.mean, 0.4, 0.06);
	/* ... and as sharp as the best of a fine focus sweep at the same exposure. */
	auto measure_at = [&](double focus) {
		ExposureSettings s = last.taken_with;
		s.focus = focus;
		WorkingImage w;
		make_working_image(cam.take(0, s), 320, &w);
		return ContrastAutofocus::focus_measure(w.luma);
	};
	double best = 0.0, best_focus = 0.0;
	for (int i = 0; i <= 100; i++) {
		const double m = measure_at(i / 100.0);
		if (m > best) {
			best = m;
			best_focus = i / 100.0;
		}
	}
	EXPECT_GT(measure_at(last.taken_with.focus), 0.97 * best)
		<< "held " << last.taken_with.focus << ", sweep's best " << best_focus;
	const auto *af = dynamic_cast<const ContrastAutofocus *>(c.get());
	ASSERT_NE(af, nullptr);
	EXPECT_FALSE(af->climbing());
	EXPECT_EQ(af->searches(), 1) << "a still scene needs one climb";
	for (const sim::LoopFrame &f : frames)
		EXPECT_FALSE(f.output.probe);
}

TEST(ContrastAutofocus, FocusNotDrivenPassesTheInnerThrough)
{
	std::string error;
	auto c = with_contrast_autofocus(create_controller(Algorithm::Mean, &error));
	ExposureLimits l = focus_loop_limits();
	l.focus_min = l.focus_max = 0.3;
	ExposureSettings start;
	start.focus = 0.3;
	c->configure(l, start);
	FrameContext f;
	EXPECT_FALSE(c->process(f).has_request); /* no image: the inner's answer */
	EXPECT_EQ(with_contrast_autofocus(nullptr), nullptr);
}
