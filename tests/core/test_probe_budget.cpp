/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * probe-budget (issue 22): ProbeBudget keeps every window within its
 * share; `sweep` and `particle-filter` under the element's default budget
 * never exceed it over any window after their first scan (checked on every
 * frame of a long closed-loop run; at budget 1, today's behaviour, they
 * do); on a still scene the filter then stops probing (≤ 2 % of frames
 * after it has settled), after the light changes it re-converges, and on
 * a pan the budget holds too; the sweep under a budget holds its cell on
 * a still scene and scans again when the light changes. The figures
 * printed at budgets 1, 0.25, 0.1 and 0.05 are docs/benchmarks.md's
 * (issue 22).
 */
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/particle_filter_controller.h"
#include "autoexposure/probe_budget.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sweep_controller.h"
#include "focus_loop_limits.h"

using namespace autoexposure;

namespace {

constexpr int kWindow = kDefaultProbeBudgetFrames;
/* Measured (docs/benchmarks.md, issue 22), with a margin. */
constexpr int kReconvergeFramesAtDefault = 400; /* measured 305 */

/* The largest number of probes in any kWindow frames from @p first on. */
int max_probes_per_window(const std::vector<sim::LoopFrame> &frames, std::size_t first)
{
	int worst = 0, in_window = 0;
	for (std::size_t i = first; i < frames.size(); i++) {
		in_window += frames[i].output.probe;
		if (i >= first + kWindow)
			in_window -= frames[i - kWindow].output.probe;
		worst = std::max(worst, in_window);
	}
	return worst;
}

/* The frame after the first decision's last probe: where the budget starts to hold. */
std::size_t after_first_scan(const std::vector<sim::LoopFrame> &frames)
{
	std::size_t i = 0;
	while (i < frames.size() && !frames[i].output.probe)
		i++;
	while (i < frames.size() && frames[i].output.probe)
		i++;
	return i;
}

/* The first frame in state Locked, or frames.size(). */
std::size_t first_locked(const std::vector<sim::LoopFrame> &frames)
{
	std::size_t i = 0;
	while (i < frames.size() && frames[i].output.state != ControllerState::Locked)
		i++;
	return i;
}

/* Probe frames from @p first on. */
int probes_from(const std::vector<sim::LoopFrame> &frames, std::size_t first)
{
	int n = 0;
	for (std::size_t i = first; i < frames.size(); i++)
		n += frames[i].output.probe;
	return n;
}

ExposureSettings start_settings()
{
	ExposureSettings s;
	s.exposure_us = 200.0;
	s.focus = 0.1;
	return s;
}

std::vector<sim::LoopFrame> run(Controller &c, int frames, const char *light = nullptr,
				const sim::FrameObserver &observe = {}, const char *motion = nullptr)
{
	std::string error;
	std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open("builtin:default", &error);
	EXPECT_TRUE(scene) << error;
	sim::SimulatedCamera cam(scene, 320, 240, 5);
	if (light) {
		sim::IlluminationScript script;
		EXPECT_TRUE(sim::IlluminationScript::parse(light, &script, &error)) << error;
		cam.renderer().set_illumination(script);
	}
	if (motion) {
		sim::MotionPath path;
		EXPECT_TRUE(sim::MotionPath::parse(motion, &path, &error)) << error;
		cam.renderer().set_motion(path);
	}
	sim::LoopOptions o;
	o.control_delay = 3;
	o.frames = frames;
	o.limits = focus_loop_limits();
	return sim::run_closed_loop(cam, c, start_settings(), o, observe);
}

} /* namespace */

TEST(ProbeBudget, EveryWindowWithinItsShareAndProbesSpread)
{
	ProbeBudget b(kDefaultProbeBudget, kWindow);
	std::vector<bool> probes;
	for (int i = 0; i < 1000; i++) {
		const bool p = b.allows();
		b.record(p);
		probes.push_back(p);
		EXPECT_LE(b.share_used(), kDefaultProbeBudget + 1e-12);
	}
	int total = 0, last = -1000, min_gap = 1000;
	for (int i = 0; i < 1000; i++)
		if (probes[i]) {
			total++;
			min_gap = std::min(min_gap, i - last);
			last = i;
		}
	EXPECT_EQ(total, 100) << "a greedy user gets the whole budget";
	EXPECT_EQ(min_gap, 10) << "one probe every 10 frames, not bursts";

	ProbeBudget none(0.0, kWindow);
	EXPECT_FALSE(none.allows());
	ProbeBudget all(1.0, kWindow);
	for (int i = 0; i < 300; i++) {
		EXPECT_TRUE(all.allows());
		all.record(true);
	}
	EXPECT_DOUBLE_EQ(all.share_used(), 1.0);
}

/* The element's default budget beside 1 (the library's default, the paper's runs). */
TEST(ProbeBudget, GridSearchesStayWithinItOnEveryWindow)
{
	for (int sweep = 0; sweep < 2; sweep++) {
		for (double budget : {kDefaultProbeBudget, 1.0}) {
			std::unique_ptr<GridSearchController> c;
			if (sweep)
				c = std::make_unique<SweepController>();
			else
				c = std::make_unique<ParticleFilterController>();
			c->set_probe_budget(budget);
			/* A full scan at 0.1 takes 2100 frames: let the sweep finish its second,
			 * which under a budget only a change of the scene starts. */
			const std::vector<sim::LoopFrame> frames =
				run(*c, sweep ? 3000 : 2000, sweep ? "step,frame=400,factor=0.25" : nullptr);
			const std::size_t first = after_first_scan(frames);
			ASSERT_LT(first, frames.size() - 2 * kWindow) << c->name();
			const int worst = max_probes_per_window(frames, first);
			std::printf("%s at budget %.2f: at most %d probes in %d frames after the first scan "
				    "(frame %zu), %d decisions\n",
				    c->name(), budget, worst, kWindow, first, c->decisions());
			if (budget < 1.0) {
				EXPECT_LE(worst, static_cast<int>(budget * kWindow + 1e-9)) << c->name();
				EXPECT_GE(c->decisions(), 2) << c->name() << ": no round after the first";
				EXPECT_LE(frames.back().output.probe_share, budget + 1e-12);
			} else {
				EXPECT_GT(worst, 50) << c->name() << ": budget 1 must keep today's rounds";
			}
		}
	}
}

TEST(ProbeBudget, StillSceneStopsProbingOnceSettled)
{
	ParticleFilterController pf;
	pf.set_probe_budget(kDefaultProbeBudget);
	const std::vector<sim::LoopFrame> frames = run(pf, 3000);
	const std::size_t settled = first_locked(frames);
	ASSERT_LT(settled, frames.size() / 2) << "the filter never settled on a still scene";
	const int probes = probes_from(frames, settled);
	const double share = static_cast<double>(probes) / static_cast<double>(frames.size() - settled);
	std::printf("settled at frame %zu; %d probe frames of the %zu after (%.2f %%)\n", settled,
		    probes, frames.size() - settled, 100.0 * share);
	EXPECT_LE(share, 0.02);
	EXPECT_NEAR(pf.estimate().focus, sim::kInFocusPosition, 0.1 + 1e-9);

	/* Budget 1 (the paper's runs) never stops probing. */
	ParticleFilterController paper;
	const std::vector<sim::LoopFrame> all = run(paper, 1000);
	for (const sim::LoopFrame &f : all)
		EXPECT_NE(f.output.state, ControllerState::Locked);
}

/* Under a budget the sweep holds its cell on a still scene and scans again
 * only when the held frames change; at 1 it scans on, as in the paper. */
TEST(ProbeBudget, SweepScansAgainOnlyWhenTheSceneChanges)
{
	SweepController still;
	still.set_probe_budget(kDefaultProbeBudget);
	const std::vector<sim::LoopFrame> frames = run(still, 1500);
	const std::size_t locked = first_locked(frames);
	ASSERT_LT(locked, std::size_t{400}) << "the sweep never held its cell";
	const int probes = probes_from(frames, locked);
	std::printf("sweep locked at frame %zu; %d probe frames of the %zu after\n", locked, probes,
		    frames.size() - locked);
	EXPECT_LE(probes, static_cast<int>(0.02 * static_cast<double>(frames.size() - locked)));
	EXPECT_EQ(still.decisions(), 1);

	SweepController changed;
	changed.set_probe_budget(kDefaultProbeBudget);
	double ev_before = 0.0;
	run(changed, 3000, "step,frame=600,factor=0.0625",
	    [&](const FrameContext &f, const ControllerOutput &) {
		    if (f.frame == 599)
			    ev_before = exposure_value_us(changed.estimate());
	    });
	EXPECT_EQ(changed.decisions(), 2) << "one scan after the light fell";
	EXPECT_GT(exposure_value_us(changed.estimate()), 4.0 * ev_before);

	SweepController paper;
	run(paper, 1000);
	EXPECT_GE(paper.decisions(), 4) << "budget 1 scans every 215 frames";
}

namespace {

/* Frames from the light's fall (×1/16 at frame 600) until the held exposure has risen 4×. */
int reconverge_frames(double budget)
{
	ParticleFilterController pf;
	pf.set_probe_budget(budget);
	double ev_before = 0.0;
	int done = -1;
	run(pf, 4000, "step,frame=600,factor=0.0625",
	    [&](const FrameContext &f, const ControllerOutput &) {
		    if (f.frame == 599)
			    ev_before = exposure_value_us(pf.estimate());
		    if (done < 0 && f.frame >= 600 && exposure_value_us(pf.estimate()) > 4.0 * ev_before)
			    done = static_cast<int>(f.frame) - 600;
	    });
	return done;
}

} /* namespace */

TEST(ProbeBudget, ReconvergesAfterTheLightFalls)
{
	/* The budgets of docs/benchmarks.md's table; the default's is checked. */
	int live = -1;
	for (double budget : {1.0, 0.25, kDefaultProbeBudget, 0.05}) {
		const int frames = reconverge_frames(budget);
		std::printf("probe budget %.2f: re-converged %d frames after the light fell\n", budget,
			    frames);
		if (budget == 1.0) {
			EXPECT_GE(frames, 0) << "budget 1 never re-converged";
		}
		if (budget == kDefaultProbeBudget)
			live = frames;
	}
	ASSERT_GE(live, 0) << "the default budget never re-converged";
	EXPECT_LE(live, kReconvergeFramesAtDefault);
}

/* A scene that keeps moving: the filter keeps waking, the budget still holds. */
TEST(ProbeBudget, PanStaysWithinTheBudget)
{
	for (double budget : {1.0, 0.25, kDefaultProbeBudget, 0.05}) {
		ParticleFilterController pf;
		pf.set_probe_budget(budget);
		const std::vector<sim::LoopFrame> frames = run(pf, 3000, nullptr, {}, "pan,speed=2");
		const std::size_t first = after_first_scan(frames);
		int probes = 0, held = 0;
		double h = 0.0;
		for (std::size_t i = first; i < frames.size(); i++) {
			probes += frames[i].output.probe;
			if (!frames[i].output.probe) {
				held++;
				h += frames[i].output.metric;
			}
		}
		const int worst = max_probes_per_window(frames, first);
		std::printf("pan, probe budget %.2f: probe share %.3f after the first scan, at most %d "
			    "in %d frames, mean h of the other frames %.3f bits, %d decisions\n",
			    budget, static_cast<double>(probes) / (frames.size() - first), worst, kWindow,
			    held ? h / held : 0.0, pf.decisions());
		if (budget == kDefaultProbeBudget) {
			EXPECT_LE(worst, static_cast<int>(budget * kWindow + 1e-9));
		}
	}
}
