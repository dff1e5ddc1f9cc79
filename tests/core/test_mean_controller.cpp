/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * MeanController on an analytic camera: closed loop with a control delay,
 * dead-band, per-frame cap, limits, parameters and the factory.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/delayed_settings.h"
#include "autoexposure/exposure_allocator.h"
#include "autoexposure/mean_controller.h"
#include "autoexposure/metering.h"

using namespace autoexposure;

namespace {

constexpr int kSize = 32;

/* Shutter 10 … 33000 µs, gain 0 … 24 dB: EV 10 … 33000 · 15.8489 = 523014 µs. */
ExposureLimits camera_limits()
{
	ExposureLimits l;
	l.exposure_min_us = 10.0;
	l.exposure_max_us = 33000.0;
	l.gain_min_db = 0.0;
	l.gain_max_db = 24.0;
	return l;
}

/*
 * An analytic camera looking at four vertical stripes of reflectance
 * 0.5, 0.75, 1.25, 1.5 (mean 1) times @ref scale. A pixel of reflectance r
 * reads 255 · clamp(r · EV / ev_ref_us, 0, 1)^gamma, rounded: linear for
 * gamma = 1, a display-encoded sensor for gamma = 1/2.2.
 */
struct AnalyticCamera {
	double ev_ref_us;
	double gamma = 1.0;
	double scale = 1.0;

	static constexpr double kReflectance[4] = {0.5, 0.75, 1.25, 1.5};

	std::vector<std::uint8_t> render(const ExposureSettings &s) const
	{
		const double x = exposure_value_us(s) / ev_ref_us;
		std::vector<std::uint8_t> img(kSize * kSize);
		for (int c = 0; c < kSize; c++) {
			const double v = std::clamp(scale * kReflectance[c * 4 / kSize] * x, 0.0, 1.0);
			const auto p = static_cast<std::uint8_t>(std::lround(255.0 * std::pow(v, gamma)));
			for (int r = 0; r < kSize; r++)
				img[static_cast<std::size_t>(r * kSize + c)] = p;
		}
		return img;
	}

	/*
	 * The EV at which the (unclipped) mean equals @p target:
	 * mean = x^gamma · (1/4) Σ (scale · r_i)^gamma, solved for x = EV/ev_ref.
	 */
	double ev_for_mean(double target) const
	{
		double m = 0.0;
		for (double r : kReflectance)
			m += std::pow(scale * r, gamma) / 4.0;
		return ev_ref_us * std::pow(target / m, 1.0 / gamma);
	}
};

constexpr double AnalyticCamera::kReflectance[4];

/* A camera whose right exposure (mean = @p target) is @p ev_right_us. */
AnalyticCamera camera_with_right_ev(double gamma, double ev_right_us, double target)
{
	AnalyticCamera cam{1.0, gamma};
	cam.ev_ref_us = ev_right_us / cam.ev_for_mean(target);
	return cam;
}

/* One frame through meter() and the controller. */
ControllerOutput process_image(Controller &ctrl, std::uint64_t frame,
			       const std::vector<std::uint8_t> &pixels,
			       const ExposureSettings &taken_with, MeteringResult *metered = nullptr)
{
	static const MeteringSpec spec{};
	const ImageView view = ImageView::gray8(pixels.data(), kSize, kSize, kSize);
	FrameContext ctx;
	ctx.frame = frame;
	ctx.image = &view;
	ctx.taken_with = taken_with;
	ctx.metering = &spec;
	ctx.meter = meter(view, spec);
	if (metered)
		*metered = ctx.meter;
	return ctrl.process(ctx);
}

std::vector<std::uint8_t> uniform(std::uint8_t value)
{
	return std::vector<std::uint8_t>(kSize * kSize, value);
}

struct Trace {
	std::vector<double> mean;
	std::vector<double> taken_ev_us;
	std::vector<ControllerOutput> out;
};

/*
 * The closed loop: frame n is taken with what was requested after frame
 * n − D (DelayedSettings plays the camera's pipeline), metered, and the
 * controller's request is queued.
 */
Trace run_loop(MeanController &ctrl, const AnalyticCamera &cam, unsigned delay,
	       const ExposureSettings &start, const ExposureLimits &limits, int frames)
{
	ctrl.configure(limits, start);
	DelayedSettings pipeline(delay);
	pipeline.reset(start);
	Trace t;
	for (int n = 0; n < frames; n++) {
		const auto frame = static_cast<std::uint64_t>(n);
		const ExposureSettings taken = pipeline.in_effect(frame);
		MeteringResult m;
		const ControllerOutput out = process_image(ctrl, frame, cam.render(taken), taken, &m);
		t.mean.push_back(m.mean);
		t.taken_ev_us.push_back(exposure_value_us(taken));
		t.out.push_back(out);
		if (out.has_request)
			pipeline.push(frame, out.request);
	}
	return t;
}

void expect_within_limits(const ExposureSettings &s, const ExposureLimits &l, int frame)
{
	EXPECT_GE(s.exposure_us, l.exposure_min_us) << "frame " << frame;
	EXPECT_LE(s.exposure_us, l.exposure_max_us) << "frame " << frame;
	EXPECT_GE(s.gain_db, l.gain_min_db - 1e-9) << "frame " << frame;
	EXPECT_LE(s.gain_db, l.gain_max_db + 1e-9) << "frame " << frame;
}

} /* namespace */

struct LoopCase {
	double gamma;
	unsigned delay;
	double start_factor; /* start EV / right EV */
};

class MeanClosedLoop : public ::testing::TestWithParam<LoopCase>
{
};

/*
 * Right exposure 3000 µs (mean 0.4). Linear: EV_ref = 3000 / 0.4 = 7500 µs.
 * Gamma 1/2.2: (1/4) Σ r_i^(1/2.2) = (0.72974 + 0.87742 + 1.10675 + 1.20238)/4
 * = 0.97907, x = (0.4/0.97907)^2.2 = 0.139553, EV_ref = 3000/0.139553 = 21497.3 µs.
 * Starting at 30 µs (1/100×) or 300000 µs (100×, 33000 µs + 19.17 dB).
 */
TEST_P(MeanClosedLoop, ConvergesAndStays)
{
	const LoopCase c = GetParam();
	const double target = 0.4;
	const double ev_right_us = 3000.0;
	const AnalyticCamera cam = camera_with_right_ev(c.gamma, ev_right_us, target);
	EXPECT_NEAR(cam.ev_ref_us, c.gamma == 1.0 ? 7500.0 : 21497.3, c.gamma == 1.0 ? 1e-9 : 0.1);
	const ExposureLimits limits = camera_limits();
	const ExposureSettings start =
		ExposureAllocator(limits).split(ev_right_us * c.start_factor, 0.0);
	ASSERT_NEAR(exposure_value_us(start), ev_right_us * c.start_factor, 1e-6);

	MeanController ctrl;
	ctrl.set_target(target);
	const int frames = 100;
	const Trace t = run_loop(ctrl, cam, c.delay, start, limits, frames);

	int first_close = -1;
	for (int n = 0; n < frames && first_close < 0; n++)
		if (std::fabs(t.mean[n] / target - 1.0) <= 0.05)
			first_close = n;
	ASSERT_GE(first_close, 0) << "never within 5 % of the target";
	EXPECT_LE(first_close, 30);

	/* From then on the mean stays within 2 % of where it settles. */
	const double settled = t.mean[frames - 1];
	EXPECT_NEAR(settled, target, 0.05 * target);
	for (int n = first_close; n < frames; n++)
		EXPECT_LE(std::fabs(t.mean[n] / settled - 1.0), 0.02)
			<< "frame " << n << ": mean " << t.mean[n] << ", settled " << settled;

	for (int n = 0; n < frames; n++) {
		ASSERT_TRUE(t.out[n].has_request) << "frame " << n;
		expect_within_limits(t.out[n].request, limits, n);
	}
	EXPECT_EQ(t.out[frames - 1].state, ControllerState::Converged);
}

INSTANTIATE_TEST_SUITE_P(
	LinearAndGamma, MeanClosedLoop,
	::testing::Values(LoopCase{1.0, 1, 0.01}, LoopCase{1.0, 1, 100.0},
			  LoopCase{1.0, 3, 0.01}, LoopCase{1.0, 3, 100.0},
			  LoopCase{1.0 / 2.2, 1, 0.01}, LoopCase{1.0 / 2.2, 1, 100.0},
			  LoopCase{1.0 / 2.2, 3, 0.01}, LoopCase{1.0 / 2.2, 3, 100.0}),
	[](const ::testing::TestParamInfo<LoopCase> &param_info) {
		const LoopCase &c = param_info.param;
		return std::string(c.gamma == 1.0 ? "linear" : "gamma") + "_delay" +
		       std::to_string(c.delay) + (c.start_factor < 1.0 ? "_from_dark" : "_from_bright");
	});

TEST(MeanController, ReconvergesAfterASceneChange)
{
	/* Converged on a linear camera (delay 2), the light then halves at
	 * frame 40: the mean drops to ~0.2 and must be back within 5 % of
	 * the target within 30 frames (now with damping 0.5). */
	const double target = 0.4;
	AnalyticCamera cam = camera_with_right_ev(1.0, 3000.0, target);
	const ExposureLimits limits = camera_limits();
	const ExposureSettings start = ExposureAllocator(limits).split(3000.0, 0.0);
	MeanController ctrl;
	ctrl.set_target(target);
	ctrl.configure(limits, start);
	DelayedSettings pipeline(2);
	pipeline.reset(start);
	int back = -1;
	for (int n = 0; n < 100; n++) {
		if (n == 40)
			cam.scale = 0.5;
		const auto frame = static_cast<std::uint64_t>(n);
		const ExposureSettings taken = pipeline.in_effect(frame);
		MeteringResult m;
		const ControllerOutput out = process_image(ctrl, frame, cam.render(taken), taken, &m);
		if (n == 40) {
			EXPECT_NEAR(m.mean, 0.2, 0.01);
		}
		if (n > 40 && back < 0 && std::fabs(m.mean / target - 1.0) <= 0.05)
			back = n;
		if (n == 99) {
			EXPECT_NEAR(m.mean, target, 0.05 * target);
		}
		pipeline.push(frame, out.request);
	}
	ASSERT_GT(back, 40);
	EXPECT_LE(back, 70);
}

TEST(MeanController, DeadBandRepeatsTheTakenExposure)
{
	MeanController ctrl;
	ctrl.configure(camera_limits(), ExposureSettings{});
	ctrl.set_target(0.4);
	const ExposureSettings taken{12000.0, 3.0, 0.0};
	const double taken_ev = exposure_value_us(taken); /* 12000 · 1.41254 = 16950.5 µs */

	/* 103/255 = 0.40392: 0.98 % above 0.4, inside the 3 % band. */
	ControllerOutput out = process_image(ctrl, 0, uniform(103), taken);
	ASSERT_TRUE(out.has_request);
	EXPECT_EQ(out.state, ControllerState::Converged);
	EXPECT_NEAR(exposure_value_us(out.request), taken_ev, taken_ev * 1e-12);
	EXPECT_NEAR(out.metric, 103.0 / 255.0, 1e-12);

	/* 106/255 = 0.41569: 3.9 % above, outside the band. A fresh
	 * controller (fast start, k = 1, slope 1) asks for EV · 0.4/0.41569 =
	 * EV · 102/106. */
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, uniform(106), taken);
	EXPECT_EQ(out.state, ControllerState::Searching);
	EXPECT_NEAR(exposure_value_us(out.request), taken_ev * 102.0 / 106.0, taken_ev * 1e-9);

	/* With a 5 % dead-band the same frame is converged. */
	std::string error;
	ASSERT_TRUE(ctrl.parameters().set({{"dead-band", 0.05}}, &error)) << error;
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, uniform(106), taken);
	EXPECT_EQ(out.state, ControllerState::Converged);
	EXPECT_NEAR(exposure_value_us(out.request), taken_ev, taken_ev * 1e-12);
}

TEST(MeanController, ProportionalStepAndDamping)
{
	/* 68/255 = 0.26667: target/mean = 102/68 = 1.5. With fast start the
	 * first correction is the whole way: 2000 µs → 3000 µs. */
	const ExposureSettings taken{2000.0, 0.0, 0.0};
	MeanController ctrl;
	ctrl.configure(camera_limits(), ExposureSettings{});
	ctrl.set_target(0.4);
	ControllerOutput out = process_image(ctrl, 0, uniform(68), taken);
	EXPECT_NEAR(exposure_value_us(out.request), 3000.0, 1e-6);

	/* Once converged, damping 0.5 takes half the log step: a frame in the
	 * band, then the same exposure reading 68 (the scene got darker):
	 * 2000 · 1.5^0.5 = 2449.49 µs. */
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, uniform(102), taken);
	ASSERT_EQ(out.state, ControllerState::Converged);
	out = process_image(ctrl, 1, uniform(68), taken);
	EXPECT_NEAR(exposure_value_us(out.request), 2000.0 * std::sqrt(1.5), 1e-6);

	/* fast-start 0: damped from the first frame; damping 0.25 → 1.5^0.25. */
	std::string error;
	ASSERT_TRUE(ctrl.parameters().set({{"fast-start", 0.0}, {"damping", 0.25}}, &error)) << error;
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, uniform(68), taken);
	EXPECT_NEAR(exposure_value_us(out.request), 2000.0 * std::pow(1.5, 0.25), 1e-6);
}

TEST(MeanController, MeasuresTheResponseSlope)
{
	/*
	 * Gamma 1/2.2 camera, right exposure 3000 µs, no delay. Frame 0 at
	 * 1000 µs reads 0.4 · (1/3)^0.4545 = 0.2428; with the initial slope 1
	 * the request is 1000 · 0.4/0.2428 = 1647 µs. Frame 1 there reads
	 * 0.3046; the secant slope ln(0.3046/0.2428)/ln(1.647) = 0.4545 turns
	 * the next step into (0.4/0.3046)^(1/0.4545) = 1.82 → 3000 µs. A
	 * controller assuming slope 1 would ask for only 1647 · 1.313 = 2163,
	 * reading 0.4 · (2163/3000)^0.4545 = 0.346. (The four stripes rounded
	 * to 8 bits read 0.2422 and 0.3059, a measured slope of 0.4655 and a
	 * request of 2939 µs, which reads 101/255 = 0.396.)
	 */
	const AnalyticCamera cam = camera_with_right_ev(1.0 / 2.2, 3000.0, 0.4);
	MeanController ctrl;
	ctrl.set_target(0.4);
	ctrl.configure(camera_limits(), ExposureSettings{});
	const ExposureSettings taken0{1000.0, 0.0, 0.0};
	ControllerOutput out = process_image(ctrl, 0, cam.render(taken0), taken0);
	EXPECT_NEAR(out.request.exposure_us, 1647.0, 1647.0 * 0.01);
	const ExposureSettings taken1 = out.request;
	out = process_image(ctrl, 1, cam.render(taken1), taken1);
	EXPECT_NEAR(exposure_value_us(out.request), 3000.0, 3000.0 * 0.03);
	MeteringResult m;
	const ExposureSettings taken2 = out.request;
	out = process_image(ctrl, 2, cam.render(taken2), taken2, &m);
	EXPECT_NEAR(m.mean, 0.4, 0.4 * 0.02);
	EXPECT_EQ(out.state, ControllerState::Converged);
}

TEST(MeanController, PerFrameCapOnBlackAndClippedFrames)
{
	MeanController ctrl;
	ctrl.set_target(0.4);
	std::string error;
	ASSERT_TRUE(ctrl.parameters().set({{"max-step", 3.0}}, &error)) << error;

	/* Black (mean 0): up by exactly max-step, 1000 → 3000 µs. */
	ctrl.configure(camera_limits(), ExposureSettings{});
	ControllerOutput out = process_image(ctrl, 0, uniform(0), ExposureSettings{1000.0, 0.0, 0.0});
	ASSERT_TRUE(out.has_request);
	EXPECT_NEAR(exposure_value_us(out.request), 3000.0, 1e-9);

	/* Nearly black (3/255, wants ×34): capped at ×3. Taken with gain:
	 * 20000 µs · 2 (6.0206 dB) = 40000 → 120000 µs. */
	ctrl.configure(camera_limits(), ExposureSettings{});
	const ExposureSettings with_gain{20000.0, 20.0 * std::log10(2.0), 0.0};
	out = process_image(ctrl, 0, uniform(3), with_gain);
	EXPECT_NEAR(exposure_value_us(out.request), 120000.0, 1e-6);

	/* Fully clipped (all 255): down by exactly max-step, 9000 → 3000 µs. */
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, uniform(255), ExposureSettings{9000.0, 0.0, 0.0});
	EXPECT_NEAR(exposure_value_us(out.request), 3000.0, 1e-9);

	/* Three quarters clipped, the rest black: mean 0.75 would ask for
	 * ×0.533, but 75 % of the samples are clipped (> saturated-share 0.5):
	 * ÷3, 9000 → 3000. */
	std::vector<std::uint8_t> mostly = uniform(0);
	std::fill(mostly.begin(), mostly.begin() + kSize * kSize * 3 / 4, 255);
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, mostly, ExposureSettings{9000.0, 0.0, 0.0});
	EXPECT_NEAR(exposure_value_us(out.request), 3000.0, 1e-9);

	/* A quarter clipped (a lamp in view), the rest at 102: mean
	 * (0.25·255 + 0.75·102) / 255 = 0.55, below the clipped share that
	 * forces the cap, so the plain ratio 0.4 / 0.55 applies: 9000 → 6545.45. */
	std::vector<std::uint8_t> lamp = uniform(102);
	std::fill(lamp.begin(), lamp.begin() + kSize * kSize / 4, 255);
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, lamp, ExposureSettings{9000.0, 0.0, 0.0});
	EXPECT_NEAR(exposure_value_us(out.request), 9000.0 * 0.4 / 0.55, 1e-6);

	/* Bright but unclipped (204/255 = 0.8): the plain ratio 0.5, inside the cap. */
	ctrl.configure(camera_limits(), ExposureSettings{});
	out = process_image(ctrl, 0, uniform(204), ExposureSettings{9000.0, 0.0, 0.0});
	EXPECT_NEAR(exposure_value_us(out.request), 4500.0, 1e-9);

	/* The default cap is 4: black 1000 → 4000 µs. */
	MeanController fresh;
	fresh.configure(camera_limits(), ExposureSettings{});
	out = process_image(fresh, 0, uniform(0), ExposureSettings{1000.0, 0.0, 0.0});
	EXPECT_NEAR(exposure_value_us(out.request), 4000.0, 1e-9);
}

TEST(MeanController, LocksAtTheLimitsWhenTheTargetIsUnreachable)
{
	const ExposureLimits limits = camera_limits();
	const ExposureAllocator alloc(limits);

	/* Too dark: the right exposure would be 2e6 µs, above the largest
	 * 523014 µs. The loop climbs to 33000 µs + 24 dB and locks there. */
	{
		const AnalyticCamera cam = camera_with_right_ev(1.0, 2.0e6, 0.4);
		MeanController ctrl;
		ctrl.set_target(0.4);
		const Trace t = run_loop(ctrl, cam, 2, alloc.split(3000.0, 0.0), limits, 60);
		for (int n = 0; n < 60; n++)
			expect_within_limits(t.out[n].request, limits, n);
		const ControllerOutput &last = t.out.back();
		EXPECT_EQ(last.state, ControllerState::Locked);
		EXPECT_DOUBLE_EQ(last.request.exposure_us, limits.exposure_max_us);
		EXPECT_NEAR(last.request.gain_db, limits.gain_max_db, 1e-9);
		/* The mean there: 0.4 · 523014 / 2e6 = 0.1046. */
		EXPECT_NEAR(t.mean.back(), 0.4 * alloc.max_exposure_value_us() / 2.0e6, 0.005);
	}

	/* Too bright: clipped even at 10 µs and 0 dB; locks at the minimum. */
	{
		const AnalyticCamera cam = camera_with_right_ev(1.0, 1.0, 0.4);
		MeanController ctrl;
		ctrl.set_target(0.4);
		const Trace t = run_loop(ctrl, cam, 2, alloc.split(3000.0, 0.0), limits, 60);
		for (int n = 0; n < 60; n++)
			expect_within_limits(t.out[n].request, limits, n);
		const ControllerOutput &last = t.out.back();
		EXPECT_EQ(last.state, ControllerState::Locked);
		EXPECT_DOUBLE_EQ(last.request.exposure_us, limits.exposure_min_us);
		EXPECT_DOUBLE_EQ(last.request.gain_db, limits.gain_min_db);
		EXPECT_DOUBLE_EQ(t.mean.back(), 1.0);
	}

	/* Narrow user limits (shutter 100 … 2000 µs, no gain) on a scene
	 * needing 3000 µs: locked at 2000 µs, 0 dB. */
	{
		ExposureLimits narrow = limits;
		narrow.exposure_min_us = 100.0;
		narrow.exposure_max_us = 2000.0;
		narrow.gain_max_db = 0.0;
		const AnalyticCamera cam = camera_with_right_ev(1.0, 3000.0, 0.4);
		MeanController ctrl;
		ctrl.set_target(0.4);
		const Trace t = run_loop(ctrl, cam, 1, ExposureAllocator(narrow).split(100.0, 0.0),
					 narrow, 40);
		for (int n = 0; n < 40; n++)
			expect_within_limits(t.out[n].request, narrow, n);
		EXPECT_EQ(t.out.back().state, ControllerState::Locked);
		EXPECT_DOUBLE_EQ(t.out.back().request.exposure_us, 2000.0);
		EXPECT_DOUBLE_EQ(t.out.back().request.gain_db, 0.0);
	}
}

TEST(MeanController, NothingMeteredLeavesTheCameraAlone)
{
	MeanController ctrl;
	ctrl.configure(camera_limits(), ExposureSettings{});
	FrameContext ctx;
	ctx.taken_with = ExposureSettings{1000.0, 0.0, 0.0};
	ctx.meter = MeteringResult{}; /* weight 0 */
	const ControllerOutput out = ctrl.process(ctx);
	EXPECT_FALSE(out.has_request);
}

TEST(MeanController, ParametersRejectUnknownNames)
{
	MeanController ctrl;
	EXPECT_STREQ(ctrl.name(), "mean");
	EXPECT_EQ(ctrl.parameters().to_string(),
		  "damping=0.5,dead-band=0.03,max-step=4,fast-start=true,saturated-share=0.5");

	std::string error;
	EXPECT_FALSE(ctrl.parameters().set({{"damping", 0.2}, {"dampng", 0.3}}, &error));
	EXPECT_NE(error.find("\"dampng\""), std::string::npos) << error;
	EXPECT_NE(error.find("damping"), std::string::npos) << error;
	EXPECT_NE(error.find("max-step"), std::string::npos) << error;

	EXPECT_FALSE(ctrl.parameters().set({{"max-step", 1.0}}, &error)); /* below 1.01 */
	EXPECT_NE(error.find("max-step"), std::string::npos) << error;

	/* Nothing changed. */
	EXPECT_EQ(ctrl.parameters().to_string(),
		  "damping=0.5,dead-band=0.03,max-step=4,fast-start=true,saturated-share=0.5");
}

TEST(CreateController, MeanAndTheOthers)
{
	std::string error;
	std::unique_ptr<Controller> mean = create_controller(Algorithm::Mean, &error);
	ASSERT_NE(mean, nullptr) << error;
	EXPECT_STREQ(mean->name(), "mean");
	EXPECT_NE(dynamic_cast<MeanController *>(mean.get()), nullptr);

	/* Every other algorithm is either implemented under its own name or
	 * refused with a message naming it. */
	const Algorithm others[] = {
		Algorithm::DetectionFocus, Algorithm::GammaLinear, Algorithm::GammaNonlinear,
		Algorithm::GradientAscent, Algorithm::NoiseAware, Algorithm::ParticleFilter,
		Algorithm::Sweep, Algorithm::Off,
	};
	for (Algorithm a : others) {
		error.clear();
		std::unique_ptr<Controller> c = create_controller(a, &error);
		const std::string name = algorithm_name(a);
		if (c) {
			EXPECT_EQ(name, c->name());
		} else {
			EXPECT_NE(error.find("\"" + name + "\""), std::string::npos)
				<< name << ": \"" << error << "\"";
		}
		/* No error string wanted: must not crash. */
		create_controller(a, nullptr);
	}

	/* `off` never has a controller. */
	EXPECT_EQ(create_controller(Algorithm::Off, &error), nullptr);
	EXPECT_NE(error.find("off"), std::string::npos) << error;
}

TEST(CreateController, AlgorithmNames)
{
	EXPECT_STREQ(algorithm_name(Algorithm::Mean), "mean");
	EXPECT_STREQ(algorithm_name(Algorithm::GradientAscent), "gradient-ascent");
	EXPECT_STREQ(algorithm_name(Algorithm::ParticleFilter), "particle-filter");
	EXPECT_STREQ(algorithm_name(Algorithm::Off), "off");
	EXPECT_STREQ(controller_state_name(ControllerState::Locked), "locked");
	EXPECT_STREQ(controller_state_name(ControllerState::Converged), "converged");
}
