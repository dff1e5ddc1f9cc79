/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * Closed loop on the core (no GStreamer): FrameRenderer → each gradient-domain
 * controller the factory provides (gamma-linear, gamma-nonlinear, and
 * gradient-ascent / noise-aware once implemented) with a 3-frame control
 * delay, on the procedural room and real HDR scenes, from 1/100× and 100× of
 * the oracle exposure. A setting's metric is the controller's own (what it
 * reports as `metric`: Shim's M at γ = 1 for the gamma methods), averaged
 * over kNoiseFrames sensor-noise draws of the still scene (sim::mean_metric):
 * the measure of the setting a controller chose, not of one frame's noise.
 * The oracle is the shutter (gain 0) with the best such metric over a log
 * sweep. Criterion: within 20 frames the metric of the settings taken
 * reaches ≥ 95 % of the oracle's and stays there, varying by at most 5 % of
 * it. The metric each frame itself gave is reported beside it: held at one
 * setting, Shin's score varies by 6–9 % of the oracle from frame to frame
 * (its noise term), which is not the controller's doing.
 *
 * Prints a markdown table (frames to converge, final metric / oracle,
 * oscillation) to stdout, and every run's frames with AE_CLOSED_LOOP_TRACE set;
 * AE_CLOSED_LOOP_PARAMETERS sets controller parameters (apply_parameters()),
 * AE_CLOSED_LOOP_START_RATIO=R starts at 1/R× and R× instead (start_ratio()). The loop, the oracle and the measures are the
 * simulator's (sim/closed_loop.h), shared with tools/ae-bench.
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "markdown_table.h"
#include "scene_spec.h"
#include "autoexposure/gamma_controller.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/scene_source.h"

#include "../core/shutter_only.h"

using namespace autoexposure;

namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr unsigned kControlDelay = 3;
constexpr int kFrames = 60;
constexpr int kConvergeWithin = 20;
constexpr double kMinRatio = 0.95;
constexpr double kMaxOscillation = 0.05;
/* The oracle's sweep: 48 shutters from 10 µs to 1 s, then a finer look around the best. */
constexpr int kSweepSteps = 48;
constexpr double kSweepMinUs = 10.0;
constexpr double kSweepMaxUs = 1.0e6;
constexpr int kRefineSteps = 16;
constexpr std::uint32_t kSeed = 11;
constexpr int kFinalFrames = 10;
/* Noise draws a setting's metric is averaged over (the oracle's and the runs'). */
constexpr int kNoiseFrames = 8;

const Scene kScenes[] = {
	{"builtin", nullptr},
	{"Desk", "hdr/openexr/ScanLines/Desk.exr"},
	{"StillLife", "hdr/openexr/ScanLines/StillLife.exr"},
	{"MtTamWest", "hdr/openexr/ScanLines/MtTamWest.exr"},
	{"StageEnvLatLong", "hdr/openexr/MultiResolution/StageEnvLatLong.exr"},
	{"bridge", "hdr/polyhaven/bridge.exr"},
	{"studio", "hdr/polyhaven/studio.exr"},
};

/* The algorithms this test runs, where the factory has them. */
const Algorithm kAlgorithms[] = {
	Algorithm::GammaLinear,
	Algorithm::GammaNonlinear,
	Algorithm::GradientAscent,
	Algorithm::NoiseAware,
};

/*
 * Cases known not to meet the criterion yet: reported as skipped with their
 * figures, and failing the day they pass so the entry gets removed.
 */
struct KnownGap {
	const char *scene;
	Algorithm algorithm;
	const char *reason;
};

/* None now: Shin on StillLife (the frame's own score varies by 6–9 % at a
 * held setting) and on MtTamWest (several peaks) meet it since the runs are
 * judged by their settings' metric and the start-up sweep scores its probes
 * in flight (docs/benchmarks.md). */
const std::vector<KnownGap> kKnownGaps;

const char *known_gap(const Scene &scene, Algorithm algorithm)
{
	for (const KnownGap &g : kKnownGaps)
		if (std::string(g.scene) == scene.name && g.algorithm == algorithm)
			return g.reason;
	return nullptr;
}

/*
 * AE_CLOSED_LOOP_PARAMETERS="name=value,…" (e.g. refine=1) sets parameters
 * on the controllers of the loop that have all of them (the oracle keeps the
 * defaults: only its metric is used), for the figures of a non-default option.
 */
void apply_parameters(Controller &controller)
{
	const char *spec = std::getenv("AE_CLOSED_LOOP_PARAMETERS");
	if (!spec || !*spec)
		return;
	ParameterList list;
	std::string item;
	const std::string text = std::string(spec) + ",";
	for (char ch : text) {
		if (ch != ',') {
			item += ch;
			continue;
		}
		const std::size_t eq = item.find('=');
		if (eq != std::string::npos)
			list.emplace_back(item.substr(0, eq), std::atof(item.c_str() + eq + 1));
		item.clear();
	}
	std::string error;
	controller.parameters().set(list, &error);
}

/*
 * AE_CLOSED_LOOP_START_RATIO=R (> 1): the runs start at 1/R× and R× of the
 * oracle instead of 1/100× and 100×, to see how far the figures depend on the
 * criterion's starts; the pass/fail judgement is for 100.
 */
double start_ratio()
{
	const char *text = std::getenv("AE_CLOSED_LOOP_START_RATIO");
	const double r = text ? std::atof(text) : 0.0;
	return r > 1.0 ? r : 100.0;
}

/* "1/100×" or "100×" for a start at @p factor of the oracle. */
std::string start_label(double factor)
{
	char text[32];
	const double r = factor < 1.0 ? 1.0 / factor : factor;
	std::snprintf(text, sizeof(text), "%s%g×", factor < 1.0 ? "1/" : "", r);
	return text;
}

std::unique_ptr<Controller> make_controller(Algorithm algorithm)
{
	std::string error;
	return create_controller(algorithm, &error);
}

/* Shutter only, wide enough for 100× of any oracle in the sweep. */
ExposureLimits loop_limits()
{
	return shutter_limits(0.1, 1.0e9);
}

/* The oracle's sweep (gain 0 only): 48 shutters from 10 µs to 1 s, then a finer look around the best. */
sim::OracleSweep oracle_sweep()
{
	sim::OracleSweep sweep;
	sweep.steps = kSweepSteps;
	sweep.min_us = kSweepMinUs;
	sweep.max_us = kSweepMaxUs;
	sweep.refine_steps = kRefineSteps;
	sweep.gains_db = {0.0};
	sweep.noise_frames = kNoiseFrames;
	return sweep;
}

struct LoopRun {
	std::vector<double> metric;      /* per frame, as the controller measured it */
	std::vector<double> setting_metric; /* of the setting it was taken with (mean_metric) */
	std::vector<double> exposure_us; /* taken with */
	std::vector<double> gamma_hat;   /* the controller's γ̂ after the frame */
	std::vector<ControllerState> state;
	sim::Convergence measures;       /* judged: of the settings taken */
	sim::Convergence frame_measures; /* of each frame's own metric */
};

LoopRun run_loop(sim::SimulatedCamera &camera, Algorithm algorithm, const ExposureSettings &start,
		 double oracle_metric)
{
	std::unique_ptr<Controller> owned = make_controller(algorithm);
	apply_parameters(*owned);
	const auto *gamma = dynamic_cast<const GammaController *>(owned.get());
	sim::LoopOptions options;
	options.control_delay = kControlDelay;
	options.frames = kFrames;
	options.limits = loop_limits();
	LoopRun r;
	const std::vector<sim::LoopFrame> frames = sim::run_closed_loop(
		camera, *owned, start, options, [&](const FrameContext &, const ControllerOutput &) {
			r.gamma_hat.push_back(gamma ? gamma->last_gamma() : std::nan(""));
		});
	/* A held setting recurs: score each distinct one once. */
	std::map<std::pair<double, double>, double> scored;
	std::vector<sim::LoopFrame> by_setting = frames;
	for (sim::LoopFrame &f : by_setting) {
		const std::pair<double, double> key{f.taken_with.exposure_us, f.taken_with.gain_db};
		auto it = scored.find(key);
		if (it == scored.end())
			it = scored.emplace(key, sim::mean_metric(camera, algorithm, loop_limits(),
								  f.taken_with, 0, kNoiseFrames))
				     .first;
		f.output.metric = it->second;
	}
	for (std::size_t n = 0; n < frames.size(); n++) {
		r.metric.push_back(frames[n].output.metric);
		r.setting_metric.push_back(by_setting[n].output.metric);
		r.exposure_us.push_back(exposure_value_us(frames[n].taken_with));
		r.state.push_back(frames[n].output.state);
	}
	sim::ConvergenceCriterion criterion;
	criterion.min_ratio = kMinRatio;
	criterion.final_frames = kFinalFrames;
	r.measures = sim::measure_convergence(by_setting, oracle_metric, criterion);
	r.frame_measures = sim::measure_convergence(frames, oracle_metric, criterion);
	return r;
}

MarkdownTable *const kTable = add_markdown_table(
	"| scene | algorithm | start | oracle µs | oracle M | frames to converge "
	"| final M / oracle | oscillation | exposure spread | final µs "
	"| frame's own M: converged, final / oracle, oscillation |\n"
	"|---|---|---|---|---|---|---|---|---|---|---|");

struct Case {
	int scene;
	Algorithm algorithm;
};

void PrintTo(const Case &c, std::ostream *os)
{
	*os << kScenes[c.scene].name << " " << algorithm_name(c.algorithm);
}

std::string case_name(const ::testing::TestParamInfo<Case> &info)
{
	std::string name = std::string(kScenes[info.param.scene].name) + "_" +
			   algorithm_name(info.param.algorithm);
	std::replace(name.begin(), name.end(), '-', '_');
	return name;
}

class GradientClosedLoop : public ::testing::TestWithParam<Case>
{
};

TEST_P(GradientClosedLoop, ReachesTheOracleMetricAndStays)
{
	const Case c = GetParam();
	const Scene &scene = kScenes[c.scene];
	std::string why;
	const std::string spec = scene_spec(scene, &why);
	if (spec.empty())
		GTEST_SKIP() << why;
	std::string error;
	std::shared_ptr<const sim::SceneSource> source = sim::SceneSource::open(spec, &error);
	ASSERT_TRUE(source) << error;
	sim::SimulatedCamera camera(source, kWidth, kHeight, kSeed);

	const sim::Oracle oracle = sim::find_oracle(camera, c.algorithm, loop_limits(), oracle_sweep());
	const double oracle_us = oracle.settings.exposure_us;
	ASSERT_GT(oracle.metric, 0.0);
	EXPECT_GT(oracle_us, kSweepMinUs * 1.01) << "oracle at the sweep's end";
	EXPECT_LT(oracle_us, kSweepMaxUs / 1.01) << "oracle at the sweep's end";

	const char *algorithm = algorithm_name(c.algorithm);
	const char *gap = known_gap(scene, c.algorithm);
	std::string gap_report;
	bool all_meet = true;
	const double ratio = start_ratio();
	for (double factor : {1.0 / ratio, ratio}) {
		const LoopRun run = run_loop(camera, c.algorithm, shutter(oracle_us * factor),
					     oracle.metric);
		const sim::Convergence &r = run.measures;
		std::string trace;
		for (int n = 0; n < kFrames; n++) {
			char line[128];
			std::snprintf(line, sizeof(line),
				      "%2d: %10.1f µs  M %.4f (%.3f)  setting's M %.4f (%.3f)  γ̂ %.3f %s\n",
				      n, run.exposure_us[n], run.metric[n], run.metric[n] / oracle.metric,
				      run.setting_metric[n], run.setting_metric[n] / oracle.metric,
				      run.gamma_hat[n], controller_state_name(run.state[n]));
			trace += line;
		}
		const sim::Convergence &own = run.frame_measures;
		char row[400];
		std::snprintf(row, sizeof(row),
			      "| %s | %s | %s | %.0f | %.4f | %s | %.3f | %.1f %% | %.2f× | %.0f "
			      "| %s, %.3f, %.1f %% |",
			      scene.name, algorithm, start_label(factor).c_str(),
			      oracle_us, oracle.metric,
			      r.converged < 0 ? "never" : std::to_string(r.converged).c_str(),
			      r.final_ratio, 100.0 * r.oscillation, r.exposure_spread,
			      run.exposure_us.back(),
			      own.converged < 0 ? "never" : std::to_string(own.converged).c_str(),
			      own.final_ratio, 100.0 * own.oscillation);
		kTable->add_row(row);

		const std::string what = std::string(scene.name) + " " + algorithm + " from " +
					 start_label(factor) + " of the oracle";
		if (std::getenv("AE_CLOSED_LOOP_TRACE"))
			std::printf("%s:\n%s", (std::string(scene.name) + " " + algorithm + " from " +
						 start_label(factor)).c_str(), trace.c_str());
		if (gap) {
			const bool meets = r.converged >= 0 && r.converged <= kConvergeWithin &&
					   r.oscillation <= kMaxOscillation;
			all_meet = all_meet && meets;
			gap_report += what + ": " + (r.converged < 0 ? "never converged"
					: "converged at " + std::to_string(r.converged)) +
				      ", final M/oracle " + std::to_string(r.final_ratio) +
				      ", oscillation " + std::to_string(r.oscillation) + "; ";
			continue;
		}
		SCOPED_TRACE(what);
		EXPECT_GE(r.converged, 0) << "never stays ≥ 95 % of the oracle\n" << trace;
		EXPECT_LE(r.converged, kConvergeWithin) << trace;
		EXPECT_LE(r.oscillation, kMaxOscillation) << trace;
	}
	if (gap && all_meet)
		ADD_FAILURE() << "every start now meets the criterion: remove the known gap. "
			      << gap_report;
	else if (gap)
		GTEST_SKIP() << "known gap: " << gap << ". Measured: " << gap_report;
}

std::vector<Case> all_cases()
{
	std::vector<Case> v;
	for (int s = 0; s < static_cast<int>(sizeof(kScenes) / sizeof(kScenes[0])); s++)
		for (Algorithm a : kAlgorithms)
			if (make_controller(a))
				v.push_back({s, a});
	return v;
}

INSTANTIATE_TEST_SUITE_P(Scenes, GradientClosedLoop, ::testing::ValuesIn(all_cases()), case_name);

} /* namespace */
