/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The closed loop's focus, probe and decision bookkeeping
 * (sim/closed_loop.h) that Table I's frames and CPU time per decision rest
 * on: decisions split by hand-counted probe patterns, the scene holding
 * still on probe frames with SceneClock::OutputFrames, focus requests
 * reaching the renderer after the control delay.
 */
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/scene_source.h"

using namespace autoexposure;

namespace {

std::vector<sim::LoopFrame> frames_with_probes(const std::string &pattern)
{
	std::vector<sim::LoopFrame> frames;
	double cpu = 1.0;
	for (char c : pattern) {
		sim::LoopFrame f;
		f.output.probe = c == 'p';
		f.process_cpu_us = cpu;
		cpu *= 2.0; /* each frame's share is visible in the sums */
		frames.push_back(f);
	}
	return frames;
}

TEST(SplitDecisions, EveryFrameWithoutProbes)
{
	const std::vector<sim::Decision> d = sim::split_decisions(frames_with_probes("nnnn"));
	ASSERT_EQ(d.size(), 4u);
	for (int i = 0; i < 4; i++) {
		EXPECT_EQ(d[i].first_frame, i);
		EXPECT_EQ(d[i].frames, 1);
		EXPECT_EQ(d[i].probe_frames, 0);
		EXPECT_DOUBLE_EQ(d[i].cpu_us, 1 << i);
	}
	EXPECT_TRUE(sim::split_decisions({}).empty());
}

TEST(SplitDecisions, OnePerProbeRound)
{
	/* Frames 0–1 before the first round belong to it: a round of 3 probes then 2
	 * frames at its estimate, a round of 2 probes then 1: decisions of 7 and 3 frames. */
	const std::vector<sim::Decision> d = sim::split_decisions(frames_with_probes("nnpppnnppn"));
	ASSERT_EQ(d.size(), 2u);
	EXPECT_EQ(d[0].first_frame, 0);
	EXPECT_EQ(d[0].frames, 7);
	EXPECT_EQ(d[0].probe_frames, 3);
	EXPECT_DOUBLE_EQ(d[0].cpu_us, 1 + 2 + 4 + 8 + 16 + 32 + 64);
	EXPECT_EQ(d[1].first_frame, 7);
	EXPECT_EQ(d[1].frames, 3);
	EXPECT_EQ(d[1].probe_frames, 2);
	EXPECT_DOUBLE_EQ(d[1].cpu_us, 128 + 256 + 512);

	/* Starting with a round, ending inside one. */
	const std::vector<sim::Decision> e = sim::split_decisions(frames_with_probes("ppnpp"));
	ASSERT_EQ(e.size(), 2u);
	EXPECT_EQ(e[0].frames, 3);
	EXPECT_EQ(e[0].probe_frames, 2);
	EXPECT_EQ(e[1].frames, 2);
	EXPECT_EQ(e[1].probe_frames, 2);
}

/* Probes three frames of every four and asks for its focus on every frame. */
class ProbingController : public Controller
{
public:
	explicit ProbingController(double focus) : focus_(focus) {}
	const char *name() const override { return "probing"; }
	void configure(const ExposureLimits &limits, const ExposureSettings &start) override
	{
		(void)limits;
		start_ = start;
	}
	ControllerOutput process(const FrameContext &frame) override
	{
		ControllerOutput out;
		out.probe = frame.frame % 4 != 3;
		out.has_request = true;
		out.request = start_;
		out.request.focus = focus_;
		taken_focus.push_back(frame.taken_with.focus);
		return out;
	}

	std::vector<double> taken_focus;

private:
	double focus_;
	ExposureSettings start_;
};

sim::SimulatedCamera small_camera()
{
	std::string error;
	std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open("builtin:default", &error);
	EXPECT_TRUE(scene) << error;
	return sim::SimulatedCamera(scene, 64, 48, 3);
}

TEST(ClosedLoop, SceneHoldsStillOnProbeFrames)
{
	sim::SimulatedCamera camera = small_camera();
	ProbingController controller(0.8);
	sim::LoopOptions options;
	options.frames = 5;
	options.control_delay = 2;
	options.scene_clock = sim::SceneClock::OutputFrames;
	std::vector<std::uint64_t> shown;
	const std::vector<sim::LoopFrame> frames = sim::run_closed_loop(
		camera, controller, ExposureSettings{}, options,
		[&](const FrameContext &, const ControllerOutput &) { shown.push_back(camera.shown_frame()); });
	/* 5 frames that are not probes, each after 3 probes: 20 frames, 4 per scene instant. */
	ASSERT_EQ(frames.size(), 20u);
	for (std::size_t n = 0; n < frames.size(); n++) {
		EXPECT_EQ(frames[n].scene_frame, n / 4) << n;
		EXPECT_EQ(shown[n], n / 4) << n;
		EXPECT_EQ(frames[n].output.probe, n % 4 != 3) << n;
	}
	const std::vector<sim::Decision> d = sim::split_decisions(frames);
	ASSERT_EQ(d.size(), 5u);
	for (const sim::Decision &x : d) {
		EXPECT_EQ(x.frames, 4);
		EXPECT_EQ(x.probe_frames, 3);
	}
}

TEST(ClosedLoop, FramesClockAndFocusAfterTheDelay)
{
	sim::SimulatedCamera camera = small_camera();
	ProbingController controller(0.8);
	ExposureSettings start;
	start.focus = 0.3;
	sim::LoopOptions options;
	options.frames = 8;
	options.control_delay = 3;
	const std::vector<sim::LoopFrame> frames =
		sim::run_closed_loop(camera, controller, start, options);
	ASSERT_EQ(frames.size(), 8u);
	for (std::size_t n = 0; n < frames.size(); n++) {
		EXPECT_EQ(frames[n].scene_frame, n);
		/* The request of frame 0 takes effect at frame 3. */
		EXPECT_DOUBLE_EQ(frames[n].taken_with.focus, n < 3 ? 0.3 : 0.8) << n;
		EXPECT_DOUBLE_EQ(controller.taken_focus[n], frames[n].taken_with.focus);
	}
}

TEST(ClosedLoop, StopsAtMaxFramesWhenEveryFrameIsAProbe)
{
	class AlwaysProbing : public ProbingController
	{
	public:
		AlwaysProbing() : ProbingController(0.5) {}
		ControllerOutput process(const FrameContext &frame) override
		{
			ControllerOutput out = ProbingController::process(frame);
			out.probe = true;
			return out;
		}
	};
	sim::SimulatedCamera camera = small_camera();
	AlwaysProbing controller;
	sim::LoopOptions options;
	options.frames = 3;
	options.max_frames = 7;
	options.scene_clock = sim::SceneClock::OutputFrames;
	const std::vector<sim::LoopFrame> frames =
		sim::run_closed_loop(camera, controller, ExposureSettings{}, options);
	EXPECT_EQ(frames.size(), 7u);
	EXPECT_EQ(frames.back().scene_frame, 0u);
}

} /* namespace */
