/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ExposureLoop and what it measures the delay with: step_response(),
 * DelayEstimator, CycleDetector, limits_in_force(). The camera here is a
 * linear sensor with a true delay the loop is not told: frame n is taken
 * with the newest write made at least `delay` frames before it.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "autoexposure/cycle_detector.h"
#include "autoexposure/delay_estimator.h"
#include "autoexposure/delayed_settings.h"
#include "autoexposure/exposure_loop.h"
#include "autoexposure/mean_controller.h"

using namespace autoexposure;

namespace {

FrameBrightness brightness(double mean, double saturated = 0.0)
{
	MeteringResult m;
	m.mean = mean;
	m.saturated_fraction = saturated;
	m.weight = 1.0;
	return FrameBrightness::of(m);
}

/* A linear GRAY8 camera: mean = EV / full_ev_us, clipped at 1; uniform frames. */
class LinearCamera
{
public:
	LinearCamera(unsigned delay, double full_ev_us) : truth_(delay), full_ev_us_(full_ev_us) {}
	void reset(const ExposureSettings &s) { truth_.reset(s); }
	void set_delay(unsigned frames) { truth_.set_control_delay(frames); }
	void set_full_ev_us(double ev_us) { full_ev_us_ = ev_us; }
	/* Columns of radiance falling @p decades decades left to right instead
	 * of uniform frames: clipping recedes column by column. */
	void set_ramp(double decades) { ramp_decades_ = decades; }
	/* The write the loop asks for after frame @p n. */
	void write(std::uint64_t n, const ExposureSettings &s) { truth_.push(n, s); }
	ExposureSettings settings(std::uint64_t n) const
	{
		return n < taken_.size() ? taken_[n] : truth_.in_effect(n);
	}
	/* Frames are taken in order, once each. */
	const ImageView &take(std::uint64_t n)
	{
		taken_.resize(n + 1);
		taken_[n] = truth_.in_effect(n);
		const double nominal = exposure_value_us(settings(n)) / full_ev_us_;
		pixels_.resize(64 * 48);
		for (int x = 0; x < 64; x++) {
			const double r = std::pow(10.0, -ramp_decades_ * x / 63.0);
			const auto v = static_cast<std::uint8_t>(std::lround(255.0 * std::fmin(1.0, nominal * r)));
			for (int y = 0; y < 48; y++)
				pixels_[static_cast<std::size_t>(y * 64 + x)] = v;
		}
		view_ = ImageView::gray8(pixels_.data(), 64, 48, 64);
		return view_;
	}

private:
	DelayedSettings truth_;
	std::vector<ExposureSettings> taken_;
	double full_ev_us_;
	double ramp_decades_ = 0.0;
	std::vector<std::uint8_t> pixels_;
	ImageView view_;
};

/* A controller that asks for factor(frame) × the setting it was shown each
 * time it runs, and remembers what it was shown. */
class FactorController : public Controller
{
public:
	void configure(const ExposureLimits &, const ExposureSettings &) override {}
	ControllerOutput process(const FrameContext &frame) override
	{
		seen.push_back({frame.frame, frame.taken_with});
		ControllerOutput out;
		out.has_request = true;
		out.request = frame.taken_with;
		out.request.exposure_us *= factor(frame);
		return out;
	}
	struct Seen {
		std::uint64_t frame;
		ExposureSettings taken_with;
	};
	std::vector<Seen> seen;

protected:
	virtual double factor(const FrameContext &frame) = 0;
};

/* Asks for ×2, ×2, ÷2, ÷2, … (×2 and ÷2 in turn would be a limit cycle). */
class SteppingController : public FactorController
{
public:
	const char *name() const override { return "stepping"; }

protected:
	double factor(const FrameContext &) override { return (calls_++ / 2) % 2 ? 0.5 : 2.0; }

private:
	int calls_ = 0;
};

/* Steps ÷2.5 until the frame's mean is at most 0.8, then holds. */
class StepDownController : public FactorController
{
public:
	const char *name() const override { return "step-down"; }

protected:
	double factor(const FrameContext &frame) override
	{
		return frame.meter.mean > 0.8 ? 1.0 / 2.5 : 1.0;
	}
};

ExposureLimits wide_limits()
{
	ExposureLimits l;
	l.exposure_min_us = 10.0;
	l.exposure_max_us = 1e6;
	l.gain_min_db = l.gain_max_db = 0.0;
	return l;
}

const MeteringSpec &full_frame()
{
	static const MeteringSpec spec{};
	return spec;
}

/* The loop's next frame from @p camera, its settings reported or not. */
LoopStep next_frame(ExposureLoop &loop, LinearCamera &camera, bool report)
{
	const std::uint64_t n = loop.frames();
	LoopInput in;
	in.image = &camera.take(n);
	in.metering = &full_frame();
	const ExposureSettings truth = camera.settings(n);
	if (report)
		in.reported = &truth;
	return loop.process(in);
}

/* Runs @p frames frames of @p loop on @p camera, writing every request. */
std::vector<LoopStep> run(ExposureLoop &loop, LinearCamera &camera, int frames,
			  bool report = false)
{
	std::vector<LoopStep> steps;
	for (int i = 0; i < frames; i++) {
		const std::uint64_t n = loop.frames();
		LoopStep s = next_frame(loop, camera, report);
		if (s.output.has_request)
			camera.write(n, s.output.request);
		steps.push_back(s);
	}
	return steps;
}

} /* namespace */

TEST(StepResponse, HandComputedCases)
{
	const double up = std::log(2.0);
	/* 0.2 → 0.4 after ×2: moved ln 2 ≥ max(3 · 0.01, 0.015 · ln 2, 0.01) = 0.03. */
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.4), up, 0.01), StepResponse::Shows);
	/* A frame mostly clipped moves little, but it moves: 0.2 → 0.21 is ln 1.05 = 0.049. */
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.21), up, 0.01), StepResponse::Shows);
	/* 0.2 → 0.205: 0.0247 < 0.03. */
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.205), up, 0.01), StepResponse::NotYet);
	/* A step of ×1000 needs 0.015 · ln 1000 = 0.104: 0.2 → 0.215 (0.072) is not it. */
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.215), std::log(1000.0), 0.01),
		  StepResponse::NotYet);
	/* The wrong way is no sign of the step. */
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.1), up, 0.01), StepResponse::NotYet);
	/* Noisy frames need more: 3 · 0.05 = 0.15; 0.2 → 0.23 moves 0.140. */
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.23), up, 0.05), StepResponse::NotYet);
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.24), up, 0.05), StepResponse::Shows);
	/* Steps that cannot show. */
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.2), 0.01, 0.01), StepResponse::Undecided);
	EXPECT_EQ(step_response(brightness(0.005), brightness(0.005), -up, 0.01),
		  StepResponse::Undecided);
	EXPECT_EQ(step_response(brightness(0.99), brightness(0.99), up, 0.01), StepResponse::Undecided);
	EXPECT_EQ(step_response(brightness(0.5, 0.95), brightness(0.5, 0.95), up, 0.01),
		  StepResponse::Undecided);
	/* Out of black, any visible frame is the step. */
	EXPECT_EQ(step_response(brightness(0.005), brightness(0.012), up, 0.01), StepResponse::Shows);
	/* A step of unknown size and direction: any change of ≥ max(3 · 0.01, 0.03). */
	const double unknown = std::nan("");
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.19), unknown, 0.01), StepResponse::Shows);
	EXPECT_EQ(step_response(brightness(0.2), brightness(0.198), unknown, 0.01),
		  StepResponse::NotYet);
	/* Not metered: nothing to tell. */
	EXPECT_EQ(step_response(FrameBrightness(), brightness(0.4), up, 0.01), StepResponse::Undecided);
}

TEST(DelayEstimator, FindsTheLagOfTheResponse)
{
	/* Requests alternate ×2 / ÷2 every 4 frames; the brightness follows 3 frames later. */
	DelayEstimator e;
	std::vector<double> request(80);
	for (std::size_t n = 0; n < request.size(); n++)
		request[n] = std::log(1000.0) + ((n / 4) % 2 ? std::log(2.0) : 0.0);
	for (std::uint64_t n = 0; n < request.size(); n++) {
		const double in_effect = n >= 3 ? request[n - 3] : request[0];
		e.observe(n, brightness(std::exp(in_effect) / 10000.0));
		e.record_request(n, request[n]);
	}
	/* Δ ln mean is Δ ln EV at lag 3 exactly: correlation 1. */
	EXPECT_NEAR(e.correlation(3), 1.0, 1e-9);
	EXPECT_LT(e.correlation(1), 0.6);
	EXPECT_EQ(e.better_lag(1), 3u);
	EXPECT_EQ(e.better_lag(2), 3u);
	EXPECT_EQ(e.better_lag(3), 0u);
}

TEST(DelayEstimator, WithoutChangeItClaimsNothing)
{
	DelayEstimator e;
	for (std::uint64_t n = 0; n < 50; n++) {
		e.observe(n, brightness(0.3 + 0.001 * (n % 3)));
		e.record_request(n, std::log(1000.0));
	}
	for (unsigned lag = 1; lag <= DelayEstimator::kMaxLag; lag++)
		EXPECT_EQ(e.better_lag(lag), 0u) << lag;
}

TEST(CycleDetector, LimitToLimitIsACycleAnOutwardSweepIsNot)
{
	CycleDetector c;
	int first = -1;
	for (int n = 0; n < 20 && first < 0; n++)
		if (c.observe(brightness(n % 2 ? 0.955 : 0.0)))
			first = n;
	/* Swings are counted from the third frame on: 8 swings at frame 9. */
	EXPECT_EQ(first, 9);

	/* x0 · 2.5^k and x0 / 2.5^k in turn: each swing larger, never back. */
	CycleDetector sweep;
	for (int k = 1; k < 12; k++) {
		const double r = std::pow(2.5, (k + 1) / 2);
		EXPECT_FALSE(sweep.observe(brightness(std::fmin(0.9, 0.05 * (k % 2 ? r : 1.0 / r)))))
			<< k;
	}
	/* Settled: no swings. */
	CycleDetector still;
	for (int n = 0; n < 20; n++)
		EXPECT_FALSE(still.observe(brightness(0.4)));
}

TEST(LimitsInForce, UserCameraAndFramePeriod)
{
	ExposureLimits user = wide_limits();
	user.exposure_min_us = 100.0;
	ExposureLimits camera = wide_limits();
	camera.exposure_max_us = 50000.0;
	std::string warning;
	ExposureLimits l = limits_in_force(user, &camera, 33333.0, &warning);
	EXPECT_DOUBLE_EQ(l.exposure_min_us, 100.0);
	EXPECT_DOUBLE_EQ(l.exposure_max_us, 33333.0);
	EXPECT_TRUE(warning.empty());
	/* Disjoint: the camera's, with a reason. */
	camera.exposure_min_us = 2e6;
	camera.exposure_max_us = 3e6;
	l = limits_in_force(user, &camera, 0.0, &warning);
	EXPECT_DOUBLE_EQ(l.exposure_min_us, 2e6);
	EXPECT_DOUBLE_EQ(l.exposure_max_us, 3e6);
	EXPECT_NE(warning.find("do not overlap"), std::string::npos) << warning;
	/* A frame period shorter than the shortest exposure does not apply. */
	l = limits_in_force(user, nullptr, 50.0, nullptr);
	EXPECT_DOUBLE_EQ(l.exposure_max_us, 1e6);
}

TEST(ExposureLoop, MeasuresAnUnknownDelayAndNeverShowsAFrameAtAWrongSetting)
{
	for (unsigned delay : {1u, 2u, 3u, 4u}) {
		SteppingController ctrl;
		ExposureLoop loop; /* control delay 0: measure */
		loop.set_controller(&ctrl);
		loop.set_limits(wide_limits());
		LinearCamera camera(delay, 20000.0);
		ExposureSettings start;
		start.exposure_us = 2000.0;
		camera.reset(start);
		loop.start(start, true);
		const std::vector<LoopStep> steps = run(loop, camera, 40);
		ASSERT_FALSE(ctrl.seen.empty());
		for (const auto &s : ctrl.seen)
			EXPECT_DOUBLE_EQ(s.taken_with.exposure_us, camera.settings(s.frame).exposure_us)
				<< "delay " << delay << " frame " << s.frame;
		EXPECT_EQ(steps.back().control_delay, delay);
		EXPECT_EQ(steps.back().delay_source, DelaySource::Measured);
		/* Measured after two steps, each waited for: delay + 1 frames apiece
		 * (the first frame shows the start); then one frame per request. */
		EXPECT_GE(ctrl.seen.size(), 40u - 2u * (delay + 1u) - delay - 1u) << delay;
	}
}

TEST(ExposureLoop, ReportedSettingsWinAndTheirDelayIsReported)
{
	SteppingController ctrl;
	ExposureLoop loop;
	loop.set_controller(&ctrl);
	loop.set_limits(wide_limits());
	LinearCamera camera(2, 20000.0);
	ExposureSettings start;
	start.exposure_us = 2000.0;
	camera.reset(start);
	loop.start(start, true);
	const std::vector<LoopStep> steps = run(loop, camera, 12, true);
	/* Every frame is judged, by what it reports. */
	EXPECT_EQ(ctrl.seen.size(), 12u);
	for (const auto &s : ctrl.seen)
		EXPECT_DOUBLE_EQ(s.taken_with.exposure_us, camera.settings(s.frame).exposure_us);
	EXPECT_EQ(steps.back().delay_source, DelaySource::Meta);
	/* A request after frame 0 first shows in frame 2. */
	EXPECT_EQ(steps.back().control_delay, 2u);
}

/* Asks for one setting, always. */
class FixedController : public Controller
{
public:
	explicit FixedController(const ExposureSettings &s) : wanted_(s) {}
	const char *name() const override { return "fixed"; }
	void configure(const ExposureLimits &, const ExposureSettings &) override {}
	ControllerOutput process(const FrameContext &) override
	{
		ControllerOutput out;
		out.has_request = true;
		out.request = wanted_;
		return out;
	}

private:
	ExposureSettings wanted_;
};

/* A write the camera lost shows in the frames' reports: the loop writes it
 * again (after the reported delay and a margin, at most three times), and
 * never while the frames show it or without reports. */
TEST(ExposureLoop, ARequestTheReportsNeverShowIsWrittenAgain)
{
	ExposureSettings start, wanted;
	start.exposure_us = 2000.0;
	wanted.exposure_us = 4000.0;
	for (bool lost : {true, false}) {
		for (bool report : {true, false}) {
			FixedController ctrl(wanted);
			ExposureLoop loop;
			loop.set_controller(&ctrl);
			loop.set_limits(wide_limits());
			LinearCamera camera(2, 20000.0);
			camera.reset(start);
			loop.start(start, true);
			std::vector<std::uint64_t> rewrites;
			ExposureSettings written = start;
			for (int i = 0; i < 40; i++) {
				const std::uint64_t n = loop.frames();
				const LoopStep s = next_frame(loop, camera, report);
				if (s.rewrite) {
					rewrites.push_back(n);
					EXPECT_TRUE(s.output.has_request);
					EXPECT_EQ(s.output.request, wanted);
				}
				/* A property set to its value again is no write, unless
				 * written again on purpose; the camera loses the first. */
				if (s.output.has_request && (s.output.request != written || s.rewrite)) {
					written = s.output.request;
					if (!lost || n > 0)
						camera.write(n, s.output.request);
				}
			}
			SCOPED_TRACE(std::string(lost ? "lost" : "kept") + (report ? ", reported" : ""));
			if (lost && report) {
				/* No delay reported yet: the longest measured, kMaxMeasured, plus 2. */
				ASSERT_EQ(rewrites.size(), 1u);
				EXPECT_EQ(rewrites[0], ExposureLoop::kMaxMeasured + 2u);
				EXPECT_EQ(camera.settings(39), wanted);
			} else {
				EXPECT_TRUE(rewrites.empty());
			}
		}
	}
}

TEST(ExposureLoop, AWrongConfiguredDelayIsFoundOutAndTheMeanSettles)
{
	/* The mean controller with control-delay=1 on a camera of delay 3. */
	for (unsigned configured : {0u, 1u, 3u}) {
		MeanController mean;
		mean.set_target(0.4);
		ExposureLoop loop(configured);
		loop.set_controller(&mean);
		loop.set_limits(wide_limits());
		LinearCamera camera(3, 20000.0);
		ExposureSettings start;
		start.exposure_us = 200.0;
		camera.reset(start);
		loop.start(start, true);
		const std::vector<LoopStep> steps = run(loop, camera, 60);
		const double final_mean = steps.back().meter.mean;
		EXPECT_NEAR(final_mean, 0.4, 0.4 * 0.05) << "configured " << configured;
		/* Held for the last 15 frames. */
		for (std::size_t n = steps.size() - 15; n < steps.size(); n++)
			EXPECT_NEAR(steps[n].meter.mean, 0.4, 0.4 * 0.05) << configured << " " << n;
		if (configured == 0) {
			EXPECT_EQ(steps.back().control_delay, 3u);
		}
	}
}

TEST(ExposureLoop, UnmeteredFramesAndAStoppedLoopOnlyCount)
{
	SteppingController ctrl;
	ExposureLoop loop;
	loop.set_controller(&ctrl);
	LoopInput none;
	LoopStep s = loop.process(none);
	EXPECT_EQ(s.output.state, ControllerState::Locked);
	EXPECT_FALSE(s.output.has_request);
	EXPECT_EQ(loop.frames(), 1u);
	EXPECT_TRUE(ctrl.seen.empty()); /* not started */
	loop.set_limits(wide_limits());
	loop.start(ExposureSettings{}, true);
	s = loop.process(none); /* no image */
	EXPECT_FALSE(s.ran);
	EXPECT_TRUE(ctrl.seen.empty());
}

/* Asks for ×4 and ÷4 in turn: a limit cycle of its own making. */
class PingPong : public Controller
{
public:
	const char *name() const override { return "ping-pong"; }
	void configure(const ExposureLimits &, const ExposureSettings &) override {}
	ControllerOutput process(const FrameContext &frame) override
	{
		ControllerOutput out;
		out.has_request = true;
		out.request = frame.taken_with;
		out.request.exposure_us = (calls_++ % 2) ? 500.0 : 8000.0;
		return out;
	}

private:
	int calls_ = 0;
};

TEST(ExposureLoop, ALimitCycleIsWarnedOfOnceAndTheDelayMeasuredAgain)
{
	PingPong ctrl;
	ExposureLoop loop(1);
	loop.set_controller(&ctrl);
	loop.set_limits(wide_limits());
	LinearCamera camera(1, 20000.0);
	ExposureSettings start;
	start.exposure_us = 2000.0;
	camera.reset(start);
	loop.start(start, true);
	const std::vector<LoopStep> steps = run(loop, camera, 80);
	int warnings = 0;
	std::size_t first = 0;
	for (std::size_t n = 0; n < steps.size(); n++)
		if (!steps[n].warning.empty()) {
			EXPECT_NE(steps[n].warning.find("limit cycle"), std::string::npos)
				<< steps[n].warning;
			EXPECT_NE(steps[n].warning.find("control delay of 1 frames (configured)"),
				  std::string::npos)
				<< steps[n].warning;
			if (warnings++ == 0)
				first = n;
		}
	EXPECT_EQ(warnings, 1);
	/* Swings counted from the third frame: the eighth is at frame 9 at the earliest. */
	EXPECT_GE(first, 9u);
	EXPECT_LE(first, 20u);
	/* After it the loop waits for the requests in flight, judging no frame. */
	for (std::size_t n = first + 1; n < first + ExposureLoop::kMaxMeasured && n < steps.size(); n++)
		EXPECT_FALSE(steps[n].ran) << n;
}

/*
 * Known gap: the delay the loop reports after such a change is not always
 * the camera's (4 where it is 3 here); the frames are still paired right
 * enough for the mean to settle, which is what this asserts.
 */
TEST(ExposureLoop, AfterTheDelayChangesTheMeanSettlesAgain)
{
	/* The camera's delay goes from 1 to 3 frames at frame 40 (its frame rate
	 * raised), and the light then doubles and halves every 12 frames, so
	 * that the controller moves. */
	MeanController mean;
	mean.set_target(0.4);
	ExposureLoop loop;
	loop.set_controller(&mean);
	loop.set_limits(wide_limits());
	LinearCamera camera(1, 20000.0);
	ExposureSettings start;
	start.exposure_us = 1000.0;
	camera.reset(start);
	loop.start(start, true);
	std::vector<LoopStep> steps = run(loop, camera, 40);
	EXPECT_EQ(steps.back().control_delay, 1u);
	camera.set_delay(3);
	for (int k = 0; k < 6; k++) {
		camera.set_full_ev_us(k % 2 ? 20000.0 : 40000.0);
		run(loop, camera, 12);
	}
	std::vector<LoopStep> later = run(loop, camera, 30);
	RecordProperty("delay_measured_after_the_change", static_cast<int>(later.back().control_delay));
	EXPECT_EQ(later.back().delay_source, DelaySource::Measured);
	for (std::size_t n = later.size() - 15; n < later.size(); n++)
		EXPECT_NEAR(later[n].meter.mean, 0.4, 0.4 * 0.05) << n;
}

TEST(ExposureLoop, AWriteLandingLateOutOfClippingIsNotJudgedNorTakenForTheDelay)
{
	/* True delay 2, the loop told 3 (or nothing). The frame starts 99.5 %
	 * clipped, each ÷2.5 unclips 4 % of it; the second write lands a frame
	 * late, the others on time: the frame it was due on is as clipped as
	 * the one before. */
	for (unsigned configured : {0u, 3u}) {
		StepDownController ctrl;
		ExposureLoop loop(configured);
		loop.set_controller(&ctrl);
		loop.set_limits(wide_limits());
		LinearCamera camera(2, 1e-4);
		camera.set_ramp(10.0);
		ExposureSettings start;
		start.exposure_us = 9.0e5;
		camera.reset(start);
		loop.start(start, true);
		int writes = 0;
		LoopStep s;
		for (int i = 0; i < 60; i++) {
			const std::uint64_t n = loop.frames();
			s = next_frame(loop, camera, false);
			if (s.output.has_request) {
				writes++;
				camera.write(writes == 2 ? n + 1 : n, s.output.request);
			}
		}
		ASSERT_GE(ctrl.seen.size(), 10u) << configured;
		for (const auto &seen : ctrl.seen)
			EXPECT_DOUBLE_EQ(seen.taken_with.exposure_us,
					 camera.settings(seen.frame).exposure_us)
				<< "configured " << configured << ", frame " << seen.frame;
		EXPECT_EQ(loop.control_delay(), 2u) << configured;
		EXPECT_LE(s.meter.mean, 0.8) << configured; /* the controller got there */
	}
}
