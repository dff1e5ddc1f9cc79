/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * GammaController (Shim 2014 / 2019): γ̂ from the polynomial fit on synthetic
 * M(γ) samples, the linear and non-linear updates against hand-computed
 * values, the direction of the step on simulated frames, and starts from a
 * black and a white frame in a closed loop with a control delay.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/delayed_settings.h"
#include "autoexposure/gamma_controller.h"
#include "autoexposure/metering.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/procedural_room_scene.h"

#include "shutter_only.h"

using namespace autoexposure;

namespace {

using Update = GammaController::Update;

std::vector<double> sampled(const std::function<double(double)> &m)
{
	std::vector<double> v;
	for (double g : GammaController::anchors())
		v.push_back(m(g));
	return v;
}

double best(const std::function<double(double)> &m)
{
	return GammaController::best_gamma(GammaController::anchors(), sampled(m));
}

/* The procedural room at 320×240, 8 bits, the default sensor. */
class Room
{
public:
	Room() : renderer_(std::make_shared<sim::ProceduralRoomScene>())
	{
		renderer_.set_format({sim::OutputFormat::Gray8, kWidth, kHeight});
		renderer_.set_seed(3);
		pixels_.resize(static_cast<std::size_t>(kWidth * kHeight));
	}

	/* Frame @p index taken with @p s, through meter() and @p ctrl. */
	ControllerOutput process(Controller &ctrl, std::uint64_t index, const ExposureSettings &s,
				 MeteringResult *metered = nullptr)
	{
		sim::FrameRequest req;
		req.index = index;
		req.time_s = index / 30.0;
		req.settings = s;
		renderer_.render(req, pixels_.data(), kWidth);
		static const MeteringSpec spec{};
		const ImageView view = ImageView::gray8(pixels_.data(), kWidth, kHeight, kWidth);
		FrameContext ctx;
		ctx.frame = index;
		ctx.image = &view;
		ctx.taken_with = s;
		ctx.metering = &spec;
		ctx.meter = meter(view, spec);
		if (metered)
			*metered = ctx.meter;
		return ctrl.process(ctx);
	}

private:
	static constexpr int kWidth = 320;
	static constexpr int kHeight = 240;
	sim::FrameRenderer renderer_;
	std::vector<std::uint8_t> pixels_;
};

ExposureLimits wide_limits()
{
	return shutter_limits(1.0, 1.0e7);
}

} /* namespace */

TEST(GammaBestGamma, AnchorsAreShims)
{
	EXPECT_EQ(GammaController::anchors(),
		  (std::vector<double>{0.1, 0.5, 0.8, 1.0, 1.2, 1.5, 1.9}));
}

/* A quadratic lies in the span of the quintic: the fit is exact, so the peak comes back. */
TEST(GammaBestGamma, RecoversAQuadraticPeak)
{
	for (double peak : {0.3, 0.65, 0.9, 1.0, 1.1, 1.37, 1.75})
		EXPECT_NEAR(best([peak](double g) { return 0.02 - 0.01 * (g - peak) * (g - peak); }),
			    peak, 0.01)
			<< "peak " << peak;
}

/*
 * M(γ) = 5 − ((γ − 0.7)⁴ + (γ − 0.7)²)(1 + 0.1 γ): degree 5, its only maximum
 * on [0.1, 1.9] at γ = 0.7 (both factors of the product are ≥ 0 there).
 */
TEST(GammaBestGamma, RecoversAQuinticPeak)
{
	auto m = [](double g) {
		const double u = g - 0.7;
		return 5.0 - (u * u * u * u + u * u) * (1.0 + 0.1 * g);
	};
	EXPECT_NEAR(best(m), 0.7, 0.01);
}

/* Not a polynomial: a Gaussian bump of M, as real frames give. */
TEST(GammaBestGamma, FindsASmoothPeakBetweenAnchors)
{
	EXPECT_NEAR(best([](double g) { return std::exp(-(g - 1.1) * (g - 1.1) / 0.5); }), 1.1, 0.02);
}

TEST(GammaBestGamma, MonotoneSamplesGiveTheEndOfTheRange)
{
	EXPECT_DOUBLE_EQ(best([](double g) { return g; }), 1.9);
	EXPECT_DOUBLE_EQ(best([](double g) { return std::sqrt(g); }), 1.9);
	EXPECT_DOUBLE_EQ(best([](double g) { return 1.0 - std::exp(-3.0 * g); }), 1.9);
	EXPECT_DOUBLE_EQ(best([](double g) { return -g; }), 0.1);
	EXPECT_DOUBLE_EQ(best([](double g) { return std::exp(-2.0 * g); }), 0.1);
}

/*
 * Samples (0, 0.9, 0.6, 1.0, 0.6, 0.9, 0): the best sample γ = 1 sits in a
 * dip of the fit (it is convex there), whose peaks near γ = 0.5 and 1.5 the
 * samples do not support. The best sample is the answer.
 */
TEST(GammaBestGamma, AFitNotConcaveAtTheBestSampleGivesTheBestSample)
{
	const std::vector<double> m = {0.0, 0.9, 0.6, 1.0, 0.6, 0.9, 0.0};
	EXPECT_DOUBLE_EQ(GammaController::best_gamma(GammaController::anchors(), m), 1.0);
}

/*
 * Nearly flat samples rising to both ends (0.99, 0.95, 0.9, 1.0, 0.9, 0.95,
 * 0.99): the fit peaks at γ = 0.1, far from the best sample γ = 1.
 */
TEST(GammaBestGamma, AFitPeakingFarFromTheBestSampleGivesTheBestSample)
{
	const std::vector<double> m = {0.99, 0.95, 0.9, 1.0, 0.9, 0.95, 0.99};
	EXPECT_DOUBLE_EQ(GammaController::best_gamma(GammaController::anchors(), m), 1.0);
}

TEST(GammaBestGamma, FlatSamplesSayNothing)
{
	EXPECT_DOUBLE_EQ(best([](double) { return 0.25; }), 1.0);
	EXPECT_DOUBLE_EQ(best([](double) { return 0.0; }), 1.0);
}

/* Shim 2014 eq. 3 with K_p = 0.2: 1 + α K_p (1 − γ̂). */
TEST(GammaUpdate, LinearMatchesShim2014)
{
	GammaController c(Update::Linear);
	EXPECT_DOUBLE_EQ(c.update_factor(1.0), 1.0);
	EXPECT_NEAR(c.update_factor(0.5), 1.0 + 0.2 * 0.5, 1e-12);          /* α = 1 */
	EXPECT_NEAR(c.update_factor(1.5), 1.0 + 0.5 * 0.2 * -0.5, 1e-12);   /* α = ½: 0.95 */
	EXPECT_NEAR(c.update_factor(0.1), 1.18, 1e-12);
	EXPECT_NEAR(c.update_factor(1.9), 0.91, 1e-12);
	std::string error;
	ASSERT_TRUE(c.parameters().set({{"kp", 0.4}}, &error)) << error;
	EXPECT_NEAR(c.update_factor(0.5), 1.2, 1e-12);
}

/*
 * Thesis eq. 3.7–3.8 with d = 0.5, K_p = 0.1. w = atan(1/d) = atan 2.
 * γ̂ = 0.5: R − 1 = d tan(w/2) = 0.5 · (√5 − 1)/2 = 0.309017, factor 1.0309017.
 * γ̂ = 1.5: R − 1 = −0.309017, α = ½: factor 1 − 0.05 · 0.309017 = 0.98454915.
 * γ̂ = 0: R − 1 = d tan w = 1 (R = 2), factor 1.1.
 */
TEST(GammaUpdate, NonlinearMatchesShim2019)
{
	GammaController c(Update::Nonlinear);
	const double tan_half = (std::sqrt(5.0) - 1.0) / 2.0;
	EXPECT_EQ(c.update_factor(1.0), 1.0); /* R(1) = 1 exactly */
	EXPECT_NEAR(c.update_factor(0.5), 1.0 + 0.1 * 0.5 * tan_half, 1e-12);
	EXPECT_NEAR(c.update_factor(0.5), 1.0309017, 1e-7);
	EXPECT_NEAR(c.update_factor(1.5), 1.0 - 0.5 * 0.1 * 0.5 * tan_half, 1e-12);
	EXPECT_NEAR(c.update_factor(0.0), 1.1, 1e-12);

	/* R decreases with γ̂, so does the factor; both sides of 1 as expected. */
	for (double d : {0.1, 0.5, 2.0}) {
		std::string error;
		ASSERT_TRUE(c.parameters().set({{"d", d}}, &error)) << error;
		double last = HUGE_VAL;
		for (double g = 0.0; g <= 2.0 + 1e-9; g += 0.05) {
			const double f = c.update_factor(g);
			EXPECT_LT(f, last) << "d " << d << " γ̂ " << g;
			EXPECT_EQ(f > 1.0, g < 1.0 - 1e-9) << "d " << d << " γ̂ " << g;
			last = f;
		}
	}
}

TEST(GammaParameters, DefaultsPerUpdate)
{
	GammaController linear(Update::Linear), nonlinear(Update::Nonlinear);
	EXPECT_STREQ(linear.name(), "gamma-linear");
	EXPECT_STREQ(nonlinear.name(), "gamma-nonlinear");
	EXPECT_EQ(linear.parameters().to_string(),
		  "delta=0.06,lambda=1000,kp=0.2,working-width=320,max-step=4,converged-band=0.05,"
		  "min-information=0.001,fast-start=true,refine=true,refine-ratio=1.12,refine-probes=8,refine-down=false,"
		  "refine-predict=true,refine-drop=0.2,saturated-share=0.5,dark-share=0.5"
		  ",global-sweep=true,global-ratio=2.5,global-probes=10,global-falls=3,global-drop=0.6,global-fine-ratio=1.15,global-saturated-share=0.9");
	EXPECT_EQ(nonlinear.parameters().to_string(),
		  "delta=0.06,lambda=1000,kp=0.1,d=0.5,working-width=320,max-step=4,"
		  "converged-band=0.05,min-information=0.001,fast-start=true,refine=true,refine-ratio=1.12,"
		  "refine-probes=8,refine-down=false,refine-predict=true,refine-drop=0.2,saturated-share=0.5,dark-share=0.5"
		  ",global-sweep=true,global-ratio=2.5,global-probes=10,global-falls=3,global-drop=0.6,global-fine-ratio=1.15,global-saturated-share=0.9");
	std::string error;
	EXPECT_FALSE(linear.parameters().set({{"d", 0.1}}, &error));
	EXPECT_NE(error.find("unknown parameter \"d\""), std::string::npos) << error;
	for (const ParameterInfo &p : nonlinear.parameters().info())
		EXPECT_FALSE(p.description.empty()) << p.name;
}

TEST(GammaParameters, TheFactoryMakesBoth)
{
	std::string error;
	auto linear = create_controller(Algorithm::GammaLinear, &error);
	ASSERT_TRUE(linear) << error;
	EXPECT_STREQ(linear->name(), "gamma-linear");
	auto nonlinear = create_controller(Algorithm::GammaNonlinear, &error);
	ASSERT_TRUE(nonlinear) << error;
	EXPECT_STREQ(nonlinear->name(), "gamma-nonlinear");
	/* A value outside the enum is refused with the list of names. */
	EXPECT_FALSE(create_controller(static_cast<Algorithm>(99), &error));
	EXPECT_NE(error.find("gamma-linear, gamma-nonlinear"), std::string::npos) << error;
}

/*
 * The direction trap: an under-exposed frame must give γ̂ < 1 and a request
 * brighter than what the frame was taken with, an over-exposed one γ̂ > 1
 * and a darker request. The room is mid-grey at about 10 ms. The clipped
 * and dark fallbacks are off here so that γ̂ alone decides, and the search
 * too, so that the step is exactly the paper's.
 */
TEST(GammaDirection, UnderExposedBrightensOverExposedDarkens)
{
	for (Update u : {Update::Linear, Update::Nonlinear}) {
		Room room;
		for (double us : {1000.0, 2000.0, 100000.0, 150000.0}) {
			GammaController c(u);
			std::string error;
			ASSERT_TRUE(c.parameters().set({{"saturated-share", 1.0},
							{"dark-share", 1.0},
							{"fast-start", 0.0},
							{"global-sweep", 0.0}},
						       &error))
				<< error;
			c.configure(wide_limits(), shutter(us));
			const ControllerOutput out = room.process(c, 0, shutter(us));
			ASSERT_TRUE(out.has_request);
			const double ratio = exposure_value_us(out.request) / us;
			if (us < 10000.0) {
				EXPECT_LT(c.last_gamma(), 1.0) << c.name() << " at " << us << " µs";
				EXPECT_GT(ratio, 1.0) << c.name() << " at " << us << " µs";
			} else {
				EXPECT_GT(c.last_gamma(), 1.0) << c.name() << " at " << us << " µs";
				EXPECT_LT(ratio, 1.0) << c.name() << " at " << us << " µs";
			}
			EXPECT_NEAR(ratio, c.update_factor(c.last_gamma()), 1e-9) << us;
		}
	}
}

/* With the γ search and fallbacks (the defaults but for global-sweep, which
 * probes instead) the step is larger but goes the same way. */
TEST(GammaDirection, DefaultsStepTheSameWayAndAtLeastAsFar)
{
	for (Update u : {Update::Linear, Update::Nonlinear}) {
		Room room;
		for (double us : {1000.0, 2000.0, 100000.0, 150000.0}) {
			GammaController c(u);
			std::string error;
			ASSERT_TRUE(c.parameters().set({{"global-sweep", 0.0}}, &error)) << error;
			c.configure(wide_limits(), shutter(us));
			const ControllerOutput out = room.process(c, 0, shutter(us));
			ASSERT_TRUE(out.has_request);
			const double ratio = exposure_value_us(out.request) / us;
			if (us < 10000.0)
				EXPECT_GT(ratio, 1.0) << c.name() << " at " << us << " µs";
			else
				EXPECT_LT(ratio, 1.0) << c.name() << " at " << us << " µs";
			EXPECT_LE(std::fabs(std::log(ratio)), std::log(4.0) + 1e-9) << "max-step";
		}
	}
}

namespace {

/* A uniform 64×48 frame of @p level taken with @p us µs, through @p c. */
ControllerOutput process_uniform(GammaController &c, std::uint8_t level, double us,
				 std::uint64_t index = 0)
{
	std::vector<std::uint8_t> pixels(64 * 48, level);
	const ImageView view = ImageView::gray8(pixels.data(), 64, 48, 64);
	static const MeteringSpec spec{};
	FrameContext ctx;
	ctx.frame = index;
	ctx.image = &view;
	ctx.taken_with = shutter(us);
	ctx.metering = &spec;
	ctx.meter = meter(view, spec);
	return c.process(ctx);
}

} /* namespace */

/* Uniform frames have no gradient at all: step by max-step towards mid-grey. */
TEST(GammaFallback, UniformFramesStepTowardsMidGrey)
{
	for (Update u : {Update::Linear, Update::Nonlinear}) {
		for (std::uint8_t level : {std::uint8_t{0}, std::uint8_t{255}, std::uint8_t{64}}) {
			GammaController c(u);
			std::string error;
			ASSERT_TRUE(c.parameters().set({{"global-sweep", 0.0}}, &error)) << error;
			c.configure(wide_limits(), shutter(1000.0));
			const ControllerOutput out = process_uniform(c, level, 1000.0);
			ASSERT_TRUE(out.has_request);
			EXPECT_EQ(out.metric, 0.0);
			const double ratio = exposure_value_us(out.request) / 1000.0;
			if (level == 0)
				EXPECT_NEAR(ratio, 4.0, 1e-9); /* black: up by max-step */
			else if (level == 255)
				EXPECT_NEAR(ratio, 0.25, 1e-9); /* clipped: down by max-step */
			else
				EXPECT_NEAR(ratio, 0.5 / (64.0 / 255.0), 1e-9); /* flat grey: to 0.5 */
		}
	}
}

/*
 * The search never steps past an exposure already seen asking for the other
 * direction: black at 1000 µs (up), then clipped at 2000 µs (down by 4 would
 * give 500 µs) halves the bracket instead: √(1000 · 2000) = 1414.2 µs.
 * Without the search the clipped frame steps by the full cap.
 */
TEST(GammaSearch, NeverStepsPastAnExposureSeenAskingTheOtherWay)
{
	for (double fast_start : {1.0, 0.0}) {
		GammaController c(Update::Linear);
		std::string error;
		ASSERT_TRUE(c.parameters().set({{"fast-start", fast_start}, {"global-sweep", 0.0}}, &error))
			<< error;
		c.configure(wide_limits(), shutter(1000.0));
		EXPECT_NEAR(exposure_value_us(process_uniform(c, 0, 1000.0, 0).request), 4000.0, 1e-6);
		const double next = exposure_value_us(process_uniform(c, 255, 2000.0, 1).request);
		EXPECT_NEAR(next, fast_start > 0.5 ? std::sqrt(1000.0 * 2000.0) : 500.0, 1e-6);
	}
}

/*
 * With a control delay the frames after a decision are still taken with the
 * old setting; they must repeat that decision exactly (not one perturbed by
 * their own noise), or the frames of the delay drift apart into separate
 * loops.
 */
TEST(GammaDelay, FramesInFlightRepeatTheDecision)
{
	Room room;
	GammaController c(Update::Linear);
	std::string error;
	ASSERT_TRUE(c.parameters().set({{"global-sweep", 0.0}}, &error)) << error;
	c.configure(wide_limits(), shutter(2000.0));
	const ControllerOutput first = room.process(c, 0, shutter(2000.0));
	ASSERT_NE(exposure_value_us(first.request), 2000.0);
	for (std::uint64_t n = 1; n < 3; n++) {
		const ControllerOutput again = room.process(c, n, shutter(2000.0));
		EXPECT_EQ(again.request, first.request) << n;
	}
	/* A frame taken with the new setting is decided afresh. */
	const ControllerOutput next = room.process(c, 3, first.request);
	EXPECT_NE(next.request, first.request);
}

/*
 * From a black frame (10 µs: mean under 0.5 %, only the bulb shows) and a
 * white one (10 s) with a 3-frame control delay, both updates reach a
 * usable image — mean 0.1..0.9 and gradient information above the
 * fallback threshold — within 15 frames.
 */
TEST(GammaFallback, BlackAndWhiteStartsReachAUsableImage)
{
	for (Update u : {Update::Linear, Update::Nonlinear}) {
		for (double start_us : {10.0, 1.0e7}) {
			Room room;
			GammaController c(u);
			const ExposureLimits limits = wide_limits();
			c.configure(limits, shutter(start_us));
			DelayedSettings pipeline(3);
			pipeline.reset(shutter(start_us));
			int usable = -1;
			std::string trace;
			for (int n = 0; n < 40 && usable < 0; n++) {
				const auto frame = static_cast<std::uint64_t>(n);
				const ExposureSettings taken = pipeline.in_effect(frame);
				MeteringResult m;
				const ControllerOutput out = room.process(c, frame, taken, &m);
				if (n == 0) {
					if (start_us < 100.0)
						ASSERT_LT(m.mean, 0.005) << "not a black start";
					else
						ASSERT_GT(m.saturated_fraction, 0.95) << "not a white start";
				}
				trace += std::to_string(n) + ": " + std::to_string(exposure_value_us(taken)) +
					 " µs mean " + std::to_string(m.mean) + " M " +
					 std::to_string(out.metric) + "\n";
				if (m.mean >= 0.1 && m.mean <= 0.9 && out.metric > 1e-3)
					usable = n;
				ASSERT_TRUE(out.has_request) << n;
				pipeline.push(frame, out.request);
			}
			EXPECT_GE(usable, 0) << c.name() << " from " << start_us << " µs\n" << trace;
			EXPECT_LE(usable, 15) << c.name() << " from " << start_us << " µs\n" << trace;
		}
	}
}
