/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * `sweep` and `particle-filter` in a closed loop on the simulated camera
 * (builtin scene, lens sharp at focus 0.5, 3-frame control delay): both
 * drive exposure AND focus, the filter's decisions need ≥ 5× fewer probe
 * frames than the sweep's, probe frames are flagged and held frames not,
 * runs repeat for a seed, and bad input gives no request.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "autoexposure/metrics/working_image.h"
#include "autoexposure/particle_filter_controller.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/defocus_blur.h"
#include "focus_loop_limits.h"
#include "autoexposure/sweep_controller.h"

using namespace autoexposure;

namespace {

constexpr int kWidth = 320;
constexpr int kHeight = 240;


ExposureSettings start_settings()
{
	ExposureSettings s;
	s.exposure_us = 200.0;
	s.focus = 0.1;
	return s;
}

std::unique_ptr<sim::SimulatedCamera> camera()
{
	std::string error;
	std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open("builtin:default", &error);
	EXPECT_TRUE(scene) << error;
	return std::make_unique<sim::SimulatedCamera>(scene, kWidth, kHeight, 5);
}

std::vector<sim::LoopFrame> run(Controller &c, int frames)
{
	auto cam = camera();
	sim::LoopOptions o;
	o.control_delay = 3;
	o.frames = frames;
	o.limits = focus_loop_limits();
	return sim::run_closed_loop(*cam, c, start_settings(), o);
}

/* The best entropy of Sobel gradient over the grid, each cell rendered once. */
double best_grid_entropy(const GridSearchController &c)
{
	auto cam = camera();
	double best = 0.0;
	WorkingImage w;
	for (int cell = 0; cell < c.grid().size(); cell++) {
		const ImageView &v = cam->take(0, c.grid().cell_settings(cell));
		make_working_image(v, 320, &w);
		best = std::max(best, c.measure(w.luma).entropy);
	}
	return best;
}

} /* namespace */

TEST(SweepController, ScansAllSettingsAndHoldsTheBest)
{
	SweepController sweep;
	const std::vector<sim::LoopFrame> frames = run(sweep, 240);
	ASSERT_GE(sweep.decisions(), 1);
	EXPECT_EQ(sweep.last_round_cells(), 15 * 14);
	EXPECT_GE(sweep.last_round_frames(), 15 * 14);
	/* Focus levels 0.1 D apart over 0..1.3: the sharp 0.5 is level 5. */
	EXPECT_NEAR(sweep.estimate().focus, sim::kInFocusPosition, 1e-9);
	const double best = best_grid_entropy(sweep);
	/* The frames held at the best cell (before the second scan's probes arrive). */
	int held = 0;
	for (const sim::LoopFrame &f : frames) {
		if (f.output.state != ControllerState::Converged || f.taken_with != sweep.estimate())
			continue;
		held++;
		EXPECT_GT(f.output.metric, 0.97 * best);
		EXPECT_FALSE(f.output.probe);
	}
	EXPECT_GE(held, 4); /* hold-frames 5, the last of them already Probing */
	/* All 210 probes of the first scan are flagged. */
	int probes = 0;
	for (const sim::LoopFrame &f : frames)
		probes += f.output.probe;
	EXPECT_GE(probes, 15 * 14);
	EXPECT_EQ(static_cast<std::uint64_t>(probes), sweep.probe_frames());
}

TEST(ParticleFilterController, TracksExposureAndFocusWithFewProbes)
{
	ParticleFilterController pf;
	const std::vector<sim::LoopFrame> frames = run(pf, 700);
	EXPECT_EQ(pf.scans(), 1) << "a still scene needs no re-scan";
	ASSERT_GE(pf.decisions(), 6);
	/* Frames per tracking decision: the distinct cells among N = 40. */
	EXPECT_LE(pf.last_round_cells(), 40);
	EXPECT_LE(pf.last_round_cells() * 5, 15 * 14);
	EXPECT_NEAR(pf.estimate().focus, sim::kInFocusPosition, 0.1 + 1e-9);
	SweepController sweep;
	sweep.configure(focus_loop_limits(), start_settings());
	const double best = best_grid_entropy(sweep);
	/* The frames held at the estimates (not probes) score near the grid's best, on average. */
	int held = 0;
	double held_sum = 0.0;
	for (const sim::LoopFrame &f : frames) {
		if (f.output.state != ControllerState::Converged || f.output.probe)
			continue;
		held++;
		held_sum += f.output.metric;
	}
	ASSERT_GE(held, 20);
	EXPECT_GT(held_sum / held, 0.95 * best);

	/* Probe frames per decision over the whole run, the initial scan included. */
	std::uint64_t probes = 0;
	for (const sim::LoopFrame &f : frames)
		probes += f.output.probe;
	EXPECT_EQ(probes, pf.probe_frames());
	std::printf("particle filter: %d decisions, %llu probe frames, last round %d cells in %d "
		    "frames, estimate %.0f us %.2f dB focus %.3f, grid's best %.3f\n",
		    pf.decisions(), static_cast<unsigned long long>(probes), pf.last_round_cells(),
		    pf.last_round_frames(), pf.estimate().exposure_us, pf.estimate().gain_db,
		    pf.estimate().focus, best);
	EXPECT_LT(static_cast<double>(probes - 15 * 14) / (pf.decisions() - 1) * 5.0, 15 * 14);

	/* Frames held at the estimate are not probes. */
	for (const sim::LoopFrame &f : frames) {
		if (f.output.state == ControllerState::Converged && f.taken_with == pf.estimate()) {
			EXPECT_FALSE(f.output.probe);
		}
	}
	/* Focus was driven: requests span the focus range. */
	double fmin = 2.0, fmax = 0.0;
	for (const sim::LoopFrame &f : frames) {
		fmin = std::min(fmin, f.output.request.focus);
		fmax = std::max(fmax, f.output.request.focus);
	}
	EXPECT_EQ(fmin, 0.0);
	EXPECT_DOUBLE_EQ(fmax, 1.3);
}

/* round-estimate = 1 (default): every held estimate is a grid cell, since
 * only cells were scored; 0: the weighted mean's fractional levels. */
TEST(ParticleFilterController, HeldEstimateIsACellUnlessAskedOtherwise)
{
	for (double round : {1.0, 0.0}) {
		ParticleFilterController pf;
		std::string error;
		ASSERT_TRUE(pf.parameters().set({{"round-estimate", round}}, &error)) << error;
		auto cam = camera();
		sim::LoopOptions o;
		o.control_delay = 3;
		o.frames = 500;
		o.limits = focus_loop_limits();
		int decisions = 0, on_cells = 0, last = 0;
		sim::run_closed_loop(*cam, pf, start_settings(), o,
				     [&](const FrameContext &, const ControllerOutput &) {
					     if (pf.decisions() == last)
						     return;
					     last = pf.decisions();
					     decisions++;
					     on_cells += pf.grid().cell_of(pf.estimate(), 1e-6) >= 0;
				     });
		ASSERT_GE(decisions, 5) << "round-estimate " << round;
		if (round > 0.5)
			EXPECT_EQ(on_cells, decisions);
		else
			EXPECT_LT(on_cells, decisions) << "the weighted mean of 40 particles fell on cells only";
	}
}

TEST(ParticleFilterController, SameSeedSameRun)
{
	ParticleFilterController a, b, c;
	std::string error;
	ASSERT_TRUE(c.parameters().set({{"seed", 7.0}}, &error)) << error;
	const auto ra = run(a, 320), rb = run(b, 320), rc = run(c, 320);
	bool differs = false;
	for (std::size_t i = 0; i < ra.size(); i++) {
		EXPECT_EQ(ra[i].output.request, rb[i].output.request) << "frame " << i;
		differs |= ra[i].output.request != rc[i].output.request;
	}
	EXPECT_TRUE(differs);
}

TEST(ParticleFilterController, LevelsAreParameters)
{
	ParticleFilterController pf;
	std::string error;
	ASSERT_TRUE(pf.parameters().set({{"exposure-levels", 5.0}, {"focus-levels", 3.0},
					{"particles", 10.0}}, &error)) << error;
	const auto frames = run(pf, 60);
	EXPECT_EQ(pf.grid().size(), 15);
	EXPECT_GE(pf.decisions(), 2);
	EXPECT_FALSE(pf.parameters().set({{"particles", 0.0}}, &error));

	/* The largest grid, 256 × 256 cells: a round starts without a quadratic pass. */
	ParticleFilterController big;
	ASSERT_TRUE(big.parameters().set({{"exposure-levels", 256.0}, {"focus-levels", 256.0}},
					 &error)) << error;
	const auto few = run(big, 10);
	EXPECT_EQ(big.grid().size(), 65536);
	EXPECT_EQ(few.back().output.state, ControllerState::Probing);
}

TEST(ParticleFilterController, NoImageNoRequest)
{
	ParticleFilterController pf;
	pf.configure(focus_loop_limits(), start_settings());
	FrameContext f;
	const ControllerOutput out = pf.process(f);
	EXPECT_FALSE(out.has_request);
	ImageView bad;
	f.image = &bad;
	EXPECT_FALSE(pf.process(f).has_request);
	/* Not configured: nothing either. */
	SweepController fresh;
	EXPECT_FALSE(fresh.process(f).has_request);
}

/* The light drops 16× at frame 300: held frames no longer look like the
 * appearance model, a full scan follows and the exposure value rises. */
TEST(ParticleFilterController, RescansWhenTheLightChanges)
{
	auto cam = camera();
	sim::IlluminationScript light;
	std::string error;
	ASSERT_TRUE(sim::IlluminationScript::parse("step,frame=300,factor=0.0625", &light, &error))
		<< error;
	cam->renderer().set_illumination(light);
	ParticleFilterController pf;
	sim::LoopOptions o;
	o.control_delay = 3;
	o.frames = 700;
	o.limits = focus_loop_limits();
	double ev_before = 0.0;
	int rescan_frame = -1;
	const std::vector<sim::LoopFrame> frames = sim::run_closed_loop(
		*cam, pf, start_settings(), o,
		[&](const FrameContext &f, const ControllerOutput &) {
			if (f.frame == 299)
				ev_before = exposure_value_us(pf.estimate());
			if (rescan_frame < 0 && f.frame >= 300 && pf.scans() >= 2)
				rescan_frame = static_cast<int>(f.frame);
		});
	ASSERT_GE(pf.scans(), 2) << "no re-scan after the light changed";
	EXPECT_LT(rescan_frame, 300 + 260) << "the re-scan came late";
	const double ev_after = exposure_value_us(pf.estimate());
	EXPECT_GT(ev_after, 4.0 * ev_before) << ev_before << " -> " << ev_after;
}
