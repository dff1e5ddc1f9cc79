/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * GlobalSweep, the start-up sweep the gamma, gradient-ascent and noise-aware
 * controllers share: its parameters per controller, its stages by hand
 * (probe order, a side closed by falls, by a clipped or a black probe, the
 * coarse → fine hand-over and the estimate), and the first probes each
 * controller asks for on the room and on uniform frames.
 */
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/global_sweep.h"
#include "autoexposure/metering.h"
#include "autoexposure/parameters.h"
#include "autoexposure/probe_sweep.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"

#include "shutter_only.h"

using namespace autoexposure;

namespace {

/* A GlobalSweep registered into its own table, with the shares a controller
 * owns (saturated-share too unless @p own_saturated_share, as gamma's). */
struct Harness {
	explicit Harness(GlobalSweep::Options o, bool own_saturated_share = false)
	{
		o.dark_share = &dark_share;
		o.saturated_share = own_saturated_share ? nullptr : &saturated_share;
		sweep.add_parameters(&table, o);
	}
	void set(const ParameterList &values)
	{
		std::string error;
		ASSERT_TRUE(table.set(values, &error)) << error;
	}
	double dark_share = 0.5;
	double saturated_share = 0.9;
	ParameterTable table;
	GlobalSweep sweep;
	ProbeSweep probes;
};

/* Gradient-ascent's options: the defaults. */
GlobalSweep::Options gradient_like()
{
	return GlobalSweep::Options{};
}

constexpr double kTolerance = 1e-6;

GlobalSweep::Frame at(double log_ev, double score, double saturated = 0.0, double dark = 0.0)
{
	return {log_ev, score, saturated, dark};
}

} /* namespace */

/* The parameters each controller registers, in one order, with its defaults. */
TEST(GlobalSweepParameters, NamesOrderAndDefaultsPerController)
{
	GlobalSweep::Options gamma;
	gamma.description = "the controller's hand-over";
	gamma.drop_default = 0.6;
	EXPECT_EQ(Harness(gamma, true).table.to_string(),
		  "global-sweep=true,global-ratio=2.5,global-probes=10,global-falls=3,global-drop=0.6,"
		  "global-fine-ratio=1.15,global-saturated-share=0.9");
	EXPECT_EQ(Harness(gradient_like()).table.to_string(),
		  "global-sweep=true,global-ratio=2.5,global-probes=10,global-falls=3,global-drop=0,"
		  "global-fine-ratio=1.15");
	GlobalSweep::Options noise = gradient_like();
	noise.drop = noise.fine = false;
	EXPECT_EQ(Harness(noise).table.to_string(),
		  "global-sweep=true,global-ratio=2.5,global-probes=10,global-falls=3");
	Harness h(gamma, true);
	for (const ParameterInfo &p : h.table.info())
		EXPECT_FALSE(p.description.empty()) << p.name;

	/* reset() makes the sweep pending only when global-sweep is on. */
	h.sweep.reset();
	EXPECT_TRUE(h.sweep.pending());
	h.set({{"global-sweep", 0.0}});
	h.sweep.reset();
	EXPECT_FALSE(h.sweep.pending());
	EXPECT_FALSE(h.sweep.running());
}

/*
 * By hand, ratio e (offsets are ln EV), one fall to stop, fine ratio e^0.5:
 * centre 0 scores 0.2; the probes alternate +1, −1. +1 scores 0.6 but is 95 %
 * clipped (> 0.9): the brighter side closes, so the next probe is −2, not
 * +2. −1 scores 0.1, a fall: the coarse stage is done
 * and the fine one starts around +1 (0.6), ceil(1 / 0.5) = 2 probes a side
 * within one coarse step: +1.5, +0.5. +1.5 scores 0.4 and +0.5 scores 0.5,
 * falls both: done. The estimate is the parabola's vertex through 0.5, 0.6,
 * 0.4 at −1, 0, +1 fine steps: a = (0.5 + 0.4)/2 − 0.6 = −0.15, b = (0.4 −
 * 0.5)/2 = −0.05, −b/2a = −1/6, so 1 − 0.5/6 = 0.91667 ln EV.
 */
TEST(GlobalSweep, CoarseThenFineByHand)
{
	{
		Harness h(gradient_like());
		h.set({{"global-ratio", std::exp(1.0)},
		       {"global-falls", 1.0},
		       {"global-fine-ratio", std::exp(0.5)}});
		h.sweep.reset();
		ASSERT_TRUE(h.sweep.pending());
		h.sweep.start(&h.probes, at(0.0, 0.2), -10.0, 10.0);
		EXPECT_FALSE(h.sweep.pending());
		EXPECT_TRUE(h.sweep.running());
		EXPECT_NEAR(h.probes.next(), 1.0, 1e-12);
		EXPECT_NEAR(h.probes.next(), -1.0, 1e-12);
		h.sweep.observe(&h.probes, at(1.0, 0.6, 0.95), kTolerance);
		ASSERT_FALSE(h.probes.done());
		EXPECT_NEAR(h.probes.next(), -2.0, 1e-12);
		h.sweep.observe(&h.probes, at(-1.0, 0.1), kTolerance);
		EXPECT_TRUE(h.sweep.running());
		EXPECT_TRUE(h.sweep.refined());
		ASSERT_FALSE(h.probes.done());
		double best = 0.0;
		EXPECT_NEAR(h.probes.best(&best), 1.0, 1e-12);
		EXPECT_NEAR(best, 0.6, 1e-12);
		EXPECT_NEAR(h.probes.next(), 1.5, 1e-12);
		EXPECT_NEAR(h.probes.next(), 0.5, 1e-12);
		h.sweep.observe(&h.probes, at(1.5, 0.4), kTolerance);
		EXPECT_TRUE(h.sweep.running());
		h.sweep.observe(&h.probes, at(0.5, 0.5), kTolerance);
		EXPECT_TRUE(h.probes.done());
		EXPECT_FALSE(h.sweep.running());
		EXPECT_NEAR(h.probes.estimate(), 1.0 - 0.5 / 6.0, 1e-12);
	}
}

/*
 * By hand, ratio e, two falls to stop, no fine stage (noise-aware's
 * options): the start frame is 95 % clipped, so only darker probes come: −1,
 * −2, −3. −1 scores 0.8 below the centre's 1.0 (one fall: open), −2 scores
 * 0.7 (two: closed) — done on falls, not running, not refined; the estimate
 * is the centre, its lower neighbour scored and no upper one. From a 60 %
 * black start (> dark-share 0.5) only brighter probes come, +1, +2, and a
 * black probe there closes nothing; from a clipped start a black probe
 * below the centre closes the darker side at once: done, the estimate that
 * probe (its scored neighbour is only the centre).
 */
TEST(GlobalSweep, FallsAndBlackProbesCloseSidesByHand)
{
	GlobalSweep::Options noise = gradient_like();
	noise.drop = noise.fine = false;
	{
		Harness h(noise);
		h.set({{"global-ratio", std::exp(1.0)}, {"global-falls", 2.0}});
		h.sweep.reset();
		h.sweep.start(&h.probes, at(0.0, 1.0, 0.95), -10.0, 10.0);
		EXPECT_NEAR(h.probes.next(), -1.0, 1e-12);
		EXPECT_NEAR(h.probes.next(), -2.0, 1e-12);
		EXPECT_NEAR(h.probes.next(), -3.0, 1e-12);
		h.sweep.observe(&h.probes, at(-1.0, 0.8), kTolerance);
		EXPECT_FALSE(h.probes.done());
		h.sweep.observe(&h.probes, at(-2.0, 0.7), kTolerance);
		EXPECT_TRUE(h.probes.done());
		EXPECT_FALSE(h.sweep.running());
		EXPECT_FALSE(h.sweep.refined());
		EXPECT_NEAR(h.probes.estimate(), 0.0, 1e-12);
		EXPECT_EQ(h.probes.in_flight(), 1); /* −3 */
	}
	{
		Harness h(noise);
		h.set({{"global-ratio", std::exp(1.0)}});
		h.sweep.reset();
		h.sweep.start(&h.probes, at(0.0, 0.1, 0.0, 0.6), -10.0, 10.0);
		EXPECT_NEAR(h.probes.next(), 1.0, 1e-12);
		EXPECT_NEAR(h.probes.next(), 2.0, 1e-12);
		/* A black probe brighter than the centre closes nothing. */
		h.sweep.observe(&h.probes, at(1.0, 0.3, 0.0, 0.6), kTolerance);
		EXPECT_FALSE(h.probes.done());
		EXPECT_TRUE(h.sweep.running());
	}
	{
		/* The darker side: a black probe below the centre closes it. */
		Harness h(noise);
		h.set({{"global-ratio", std::exp(1.0)}});
		h.sweep.reset();
		h.sweep.start(&h.probes, at(0.0, 0.5, 0.95), -10.0, 10.0);
		EXPECT_NEAR(h.probes.next(), -1.0, 1e-12);
		h.sweep.observe(&h.probes, at(-1.0, 0.6, 0.0, 0.6), kTolerance);
		EXPECT_TRUE(h.probes.done());
		EXPECT_FALSE(h.sweep.running());
		EXPECT_NEAR(h.probes.estimate(), -1.0, 1e-12);
	}
}

/*
 * Through each controller (defaults: ratio 2.5), one new probe per frame
 * without waiting for the frames in flight. From the room at 4000 µs (about
 * 21 % black, 12 % clipped) the probes alternate, x0·2.5 = 10000, x0/2.5 =
 * 1600, x0·6.25 = 25000 µs; from a white frame at 1000 µs (all clipped: share
 * 1 beyond gamma's global-saturated-share 0.9, gradient-ascent's
 * saturated-share 0.9, noise-aware's 0.5) only darker ones: 400, 160, 64 µs;
 * from a black one (share 1 > dark-share 0.5) only brighter ones: 2500, 6250,
 * 15625 µs.
 */
TEST(GlobalSweepControllers, OneNewProbePerFrameByHand)
{
	static const MeteringSpec spec{};
	struct Start {
		int level; /* uniform level, or −1: the builtin room */
		double x0;
		double expected[3];
	};
	const Start starts[] = {
		{-1, 4000.0, {10000.0, 1600.0, 25000.0}},
		{255, 1000.0, {400.0, 160.0, 64.0}},
		{0, 1000.0, {2500.0, 6250.0, 15625.0}},
	};
	std::string error;
	std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open("builtin:default", &error);
	ASSERT_TRUE(scene) << error;
	for (Algorithm a : {Algorithm::GammaLinear, Algorithm::GammaNonlinear, Algorithm::GradientAscent,
			    Algorithm::NoiseAware}) {
		for (const Start &st : starts) {
			std::unique_ptr<Controller> c = create_controller(a, &error);
			ASSERT_TRUE(c) << error;
			c->configure(shutter_limits(1.0, 1.0e7), shutter(st.x0));
			sim::FrameRenderer renderer(scene);
			renderer.set_format({sim::OutputFormat::Gray8, 320, 240});
			renderer.set_seed(3);
			std::vector<std::uint8_t> px(320 * 240);
			for (std::uint64_t n = 0; n < 3; n++) {
				ImageView view;
				if (st.level < 0) {
					sim::FrameRequest req;
					req.index = n;
					req.time_s = n / 30.0;
					req.settings = shutter(st.x0);
					renderer.render(req, px.data(), 320);
					view = ImageView::gray8(px.data(), 320, 240, 320);
				} else {
					std::fill(px.begin(), px.end(), static_cast<std::uint8_t>(st.level));
					view = ImageView::gray8(px.data(), 64, 48, 64);
				}
				FrameContext ctx;
				ctx.frame = n;
				ctx.image = &view;
				ctx.taken_with = shutter(st.x0);
				ctx.metering = &spec;
				ctx.meter = meter(view, spec);
				const ControllerOutput out = c->process(ctx);
				ASSERT_TRUE(out.has_request) << c->name();
				EXPECT_NEAR(exposure_value_us(out.request), st.expected[n], 1e-3)
					<< c->name() << " level " << st.level << " frame " << n;
				EXPECT_EQ(out.state, ControllerState::Searching) << c->name();
			}
		}
	}
}
