/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-perf, BM_Decision/…: the CPU time of one DECISION at 640×480 (issue 5's
 * budget: ≤ 10 ms), for the methods that spend several frames on one:
 * particle-filter (its probe frames at the distinct cells of its 40
 * particles, then the filter update), sweep (all 210 cells) and, side by
 * side, mean (one frame per decision). One iteration runs Controller::
 * process() on every frame until the controller's decision count moves (the
 * hold frames between two rounds included), so the time is the sum over
 * the frames of a decision; the counter `frames` is the frames per decision.
 *
 * The frames are the simulated room, pre-rendered at every grid cell before
 * timing, GRAY8; a frame is taken with the request made 2 frames earlier
 * (the element's default control delay) and shows the pre-rendered image of
 * the nearest cell, so rendering is not timed. Neither is the full-frame
 * metering the element does for every frame whatever the algorithm (it is
 * computed beforehand per cell; BM_Meter times it): the figure is the
 * controller's own work. The first decision (the particle filter's initial
 * full scan) is left out; the sweep's decisions are all full scans.
 *
 * BM_DecisionFrame/…: one such frame's measure alone, on the same
 * pre-rendered cells: the 320-px working image of a 640×480 frame, the
 * entropy of Sobel gradient of that working image, and both.
 *
 *   taskset -c 0 build/tools/ae-perf --benchmark_filter=BM_Decision \
 *       --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
 */
#include <cmath>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "autoexposure/grid_search_controller.h"
#include "autoexposure/metering.h"
#include "autoexposure/metrics/sobel_entropy.h"
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/setting_grid.h"
#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/frame_renderer.h"
#include "autoexposure/sim/scene_source.h"

namespace {

namespace ae = autoexposure;
namespace sim = autoexposure::sim;

constexpr int kW = 640, kH = 480;
constexpr unsigned kControlDelay = 2;

ae::ExposureLimits decision_limits()
{
	ae::ExposureLimits l;
	l.exposure_min_us = 20.0;
	l.exposure_max_us = 33000.0;
	l.gain_min_db = 0.0;
	l.gain_max_db = 12.0;
	l.focus_min = 0.0;
	l.focus_max = sim::kFocusMax; /* hdrsimsrc's range: 14 levels 0.1 D apart */
	return l;
}

/* The images of every cell of the default 15 × 14 grid over decision_limits(). */
struct CellImages {
	ae::SettingGrid grid;
	std::vector<std::vector<std::uint8_t>> pixels;
	std::vector<ae::ImageView> views;
	std::vector<ae::MeteringResult> meters; /**< full-frame metering of each view */
	bool ok = false;
	std::string error;
};

const CellImages &cell_images()
{
	static CellImages c = [] {
		CellImages out;
		std::shared_ptr<const sim::SceneSource> scene =
			sim::SceneSource::open("builtin:default", &out.error);
		if (!scene)
			return out;
		out.grid.configure(decision_limits(), 15, 14);
		sim::FrameRenderer renderer(scene);
		renderer.set_format({sim::OutputFormat::Gray8, kW, kH});
		out.pixels.assign(static_cast<std::size_t>(out.grid.size()),
				  std::vector<std::uint8_t>(std::size_t(kW) * kH));
		for (int cell = 0; cell < out.grid.size(); cell++) {
			sim::FrameRequest req;
			req.index = 0;
			req.settings = out.grid.cell_settings(cell);
			renderer.render(req, out.pixels[cell].data(), kW);
			out.views.push_back(ae::ImageView::gray8(out.pixels[cell].data(), kW, kH, kW));
			out.meters.push_back(ae::meter(out.views.back(), ae::MeteringSpec()));
		}
		out.ok = true;
		return out;
	}();
	return c;
}

/* The decisions a controller has made: its own count, or one per frame. */
int decisions_of(const ae::Controller &c, std::uint64_t frames)
{
	const auto *g = dynamic_cast<const ae::GridSearchController *>(&c);
	return g ? g->decisions() : static_cast<int>(frames);
}

void BM_Decision(benchmark::State &state, ae::Algorithm algorithm)
{
	const CellImages &cells = cell_images();
	if (!cells.ok) {
		state.SkipWithError(cells.error.c_str());
		return;
	}
	std::string error;
	std::unique_ptr<ae::Controller> ctrl = ae::create_controller(algorithm, &error);
	if (!ctrl) {
		state.SkipWithError(error.c_str());
		return;
	}
	ae::ExposureSettings start;
	start.exposure_us = 2000.0;
	start.focus = 0.2;
	ctrl->configure(decision_limits(), start);
	const ae::MeteringSpec spec;
	std::deque<ae::ExposureSettings> in_flight(kControlDelay, start);
	std::uint64_t frame = 0;

	auto step = [&]() {
		const ae::ExposureSettings taken = in_flight.front();
		in_flight.pop_front();
		double e = 0.0, f = 0.0;
		cells.grid.levels_of(taken, &e, &f);
		const int cell = cells.grid.cell(static_cast<int>(std::lround(e)),
						 static_cast<int>(std::lround(f)));
		const ae::ImageView &view = cells.views[static_cast<std::size_t>(cell)];
		ae::FrameContext ctx;
		ctx.frame = frame++;
		ctx.image = &view;
		ctx.taken_with = taken;
		ctx.metering = &spec;
		ctx.meter = cells.meters[static_cast<std::size_t>(cell)];
		const ae::ControllerOutput out = ctrl->process(ctx);
		in_flight.push_back(out.has_request ? out.request : taken);
	};
	/* Past the initial full scan: the steady decisions are what is timed
	 * (the first, the scan, is the sweep's cost). */
	while (decisions_of(*ctrl, frame) < 1)
		step();

	std::uint64_t frames_timed = 0;
	for (auto _ : state) {
		const int d0 = decisions_of(*ctrl, frame);
		const std::uint64_t f0 = frame;
		while (decisions_of(*ctrl, frame) == d0)
			step();
		frames_timed += frame - f0;
	}
	state.counters["frames"] = benchmark::Counter(static_cast<double>(frames_timed),
						      benchmark::Counter::kAvgIterations);
}

/* The part of a grid method's per-frame measure that BM_DecisionFrame times. */
enum class FrameStep { WorkingImage, SobelEntropy, Both };

void BM_DecisionFrame(benchmark::State &state, FrameStep step)
{
	const CellImages &cells = cell_images();
	if (!cells.ok) {
		state.SkipWithError(cells.error.c_str());
		return;
	}
	constexpr int kWorkingWidth = 320; /* GridSearchController's default */
	/* The metric alone runs on one cell's working image, as hot in the cache
	 * as the one make_working_image() has just written; the other cases
	 * take the cells' frames in turn, as a decision's probes do. */
	const std::size_t middle = static_cast<std::size_t>(
		cells.grid.cell(cells.grid.exposure_levels() / 2, cells.grid.focus_levels() / 2));
	ae::WorkingImage working;
	ae::make_working_image(cells.views[middle], kWorkingWidth, &working);
	std::size_t i = 0;
	double entropy_sum = 0.0;
	for (auto _ : state) {
		if (step != FrameStep::SobelEntropy) {
			ae::make_working_image(cells.views[i], kWorkingWidth, &working);
			i = (i + 1) % cells.views.size();
		}
		if (step != FrameStep::WorkingImage)
			entropy_sum +=
				ae::histogram_entropy(ae::sobel_gradient_histogram(working.luma));
	}
	benchmark::DoNotOptimize(entropy_sum);
}

BENCHMARK_CAPTURE(BM_DecisionFrame, working_image_gray8_640x480, FrameStep::WorkingImage)
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DecisionFrame, sobel_entropy_320x240, FrameStep::SobelEntropy)
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DecisionFrame, both_gray8_640x480, FrameStep::Both)
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Decision, mean_gray8_640x480, ae::Algorithm::Mean)
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Decision, particle_filter_gray8_640x480, ae::Algorithm::ParticleFilter)
	->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Decision, sweep_gray8_640x480, ae::Algorithm::Sweep)
	->Unit(benchmark::kMicrosecond);

} /* namespace */
