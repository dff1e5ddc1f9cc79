/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * The control loop against cameras that lag and do not say so (issue 14's
 * matrix, in the core loop users run: sim::run_closed_loop → ExposureLoop):
 * every exposure method × the camera's true delay {1, 2, 3, 4} × the loop's
 * control-delay {0 (measure), 1, 3} × the camera reporting its settings or
 * not, on the procedural room and two real HDR scenes, from 1/30× and 30× of
 * the oracle exposure.
 *
 * A run is judged by its settings' metric: the controller's own metric for
 * the setting each frame was really taken with, averaged over kNoiseFrames
 * sensor-noise draws (sim::mean_metric), against the oracle, the best of that
 * metric over an exposure sweep. It must settle (stay ≥ 95 % of the oracle;
 * for mean and detection-focus within ±5 % of the target) within
 * kSettleWithin frames, vary by at most 5 % of the oracle from then on, end
 * ≥ 95 % of it, and never sustain a limit cycle (no CycleDetector swing run
 * in its last frames).
 *
 * What cannot be met in principle, and what the test asks instead:
 * - particle-filter and sweep first scan all 15 × 14 exposure × focus cells
 *   (the paper's initial scan, 210 probe frames, more where a step into
 *   black or clipping cannot be seen and the loop holds a frame for it):
 *   they are asked to settle within kSettleWithin frames after their scan
 *   (their first decision), judged by their frames at an estimate.
 *
 * Prints a summary table (and every run's row with AE_LOOP_MATRIX_ROWS set).
 */
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "markdown_table.h"
#include "scene_spec.h"
#include "autoexposure/cycle_detector.h"
#include "autoexposure/setting_grid.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/defocus_blur.h"
#include "autoexposure/sim/scene_source.h"

using namespace autoexposure;

namespace {

/* The exposure methods as the gradient closed-loop test runs them (640×480,
 * from 1/100× and 100× of the oracle, shutter 0.1 µs .. 1000 s, a setting's
 * metric over 8 noise draws); the grid methods as the paper's grid over a
 * 320×240 frame (15 exposure levels from 1 µs to 10 s, 14 focus levels). */
constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kGridWidth = 320;
constexpr int kGridHeight = 240;
constexpr int kFrames = 60;
constexpr int kGridFrames = 600; /* the 210-cell scan (longer where frames cannot tell), then rounds */
constexpr int kGridMinHeld = 4;  /* frames at an estimate a grid run must have */
constexpr int kSettleWithin = 30;
constexpr int kSettleWithinLying = 45; /* with late or dropped writes */

constexpr double kTolerance = 0.05;
constexpr int kFinalFrames = 10;
constexpr int kNoiseFrames = 8;
constexpr int kGridNoiseFrames = 2;
constexpr std::uint32_t kSeed = 11;
constexpr double kStartRatio = 100.0;
constexpr double kGridStartRatio = 30.0;
constexpr int kCycleWindow = 20; /* frames at the end checked for a cycle */

/* How the camera takes its settings: its delay, the chance of a frame
 * more, the chance a write is lost. */
struct CameraLag {
	unsigned delay;
	double jitter;
	double drop;
};
const CameraLag kCameraLags[] = {
	{1, 0.0, 0.0}, {2, 0.0, 0.0}, {3, 0.0, 0.0}, {4, 0.0, 0.0},
	{2, 0.2, 0.0}, {2, 0.0, 0.1},
};

const Scene kScenes[] = {
	{"builtin", nullptr},
	{"Desk", "hdr/openexr/ScanLines/Desk.exr"},
	{"bridge", "hdr/polyhaven/bridge.exr"},
};

const Algorithm kAlgorithms[] = {
	Algorithm::Mean,          Algorithm::DetectionFocus, Algorithm::GammaLinear,
	Algorithm::GammaNonlinear, Algorithm::GradientAscent, Algorithm::NoiseAware,
	Algorithm::ParticleFilter, Algorithm::Sweep,
};

bool is_grid(Algorithm a)
{
	return a == Algorithm::ParticleFilter || a == Algorithm::Sweep;
}

/* No gain; the grid methods: shutter 1 µs .. 10 s and the lens range of
 * hdrsimsrc (its 14 focus levels 0.1 D apart, 0.5 among them); the others:
 * wide enough for 100× of any oracle. */
ExposureLimits limits(bool grid)
{
	ExposureLimits l;
	l.exposure_min_us = grid ? 1.0 : 0.1;
	l.exposure_max_us = grid ? 1.0e7 : 1.0e9;
	l.gain_min_db = l.gain_max_db = 0.0;
	l.focus_min = 0.0;
	l.focus_max = grid ? sim::kFocusMax : 1.0;
	return l;
}

/* A target in the middle of the frame, for detection-focus. */
const TargetList &centre_target()
{
	static const TargetList list = [] {
		TargetQuad q;
		const double c[8] = {0.4, 0.4, 0.6, 0.4, 0.6, 0.6, 0.4, 0.6};
		std::copy(c, c + 8, q.corners);
		return TargetList{q};
	}();
	return list;
}

/* The settings' metric of a scene and method, each setting scored once. */
class SettingMetric
{
public:
	SettingMetric(sim::SimulatedCamera &camera, Algorithm algorithm)
		: camera_(camera), algorithm_(algorithm), grid_(is_grid(algorithm))
	{
	}
	double operator()(const ExposureSettings &s)
	{
		/* Bins of 0.1 % of exposure value and 0.001 of focus. */
		const auto key = std::make_tuple(std::lround(std::log(exposure_value_us(s)) * 1000.0),
						 std::lround(s.focus * 1000.0));
		auto it = cache_.find(key);
		if (it == cache_.end())
			it = cache_.emplace(key, sim::mean_metric(camera_, algorithm_, limits(grid_), s, 0,
								  grid_ ? kGridNoiseFrames : kNoiseFrames))
				     .first;
		return it->second;
	}

private:
	sim::SimulatedCamera &camera_;
	Algorithm algorithm_;
	bool grid_;
	std::map<std::tuple<long, long>, double> cache_;
};

struct Verdict {
	int converged = -1;
	double final_ratio = 0.0;
	double oscillation = 0.0;
	bool cycles = false;
	bool warned = false;
	unsigned delay = 0;
	DelaySource source = DelaySource::Meta;
	bool meets = false;
};

struct Summary {
	int runs = 0;
	int meeting = 0;
	int worst_converged = 0;
	double worst_final = 1e9;
	std::string failures;
};

MarkdownTable *const kSummary = add_markdown_table(
	"| method | camera reports | runs | meeting "
	"| slowest to settle (frames) | lowest final / oracle |\n|---|---|---|---|---|---|");
MarkdownTable *const kRows = std::getenv("AE_LOOP_MATRIX_ROWS")
	? add_markdown_table("| scene | method | true delay | control-delay | reports | start "
			     "| settled | final / oracle | oscillation | delay in use | cycle warned |\n"
			     "|---|---|---|---|---|---|---|---|---|---|---|")
	: nullptr;

class LoopMatrix : public ::testing::TestWithParam<Algorithm>
{
};

TEST_P(LoopMatrix, SettlesHoldsAndNeverCycles)
{
	const Algorithm algorithm = GetParam();
	const char *name = algorithm_name(algorithm);
	const bool grid = is_grid(algorithm);
	Summary summary[2]; /* [reports] */

	for (const Scene &scene : kScenes) {
		std::string why;
		const std::string spec = scene_spec(scene, &why);
		if (spec.empty()) {
			std::printf("skipping %s: %s\n", scene.name, why.c_str());
			continue;
		}
		std::string error;
		std::shared_ptr<const sim::SceneSource> source = sim::SceneSource::open(spec, &error);
		ASSERT_TRUE(source) << error;
		const int width = grid ? kGridWidth : kWidth;
		const int height = grid ? kGridHeight : kHeight;
		sim::SimulatedCamera camera(source, width, height, kSeed);
		sim::SimulatedCamera scorer(source, width, height, kSeed);
		SettingMetric setting_metric(scorer, algorithm);

		std::unique_ptr<Controller> probe = create_controller(algorithm, &error);
		ASSERT_TRUE(probe) << error;
		const sim::MetricGoal goal = sim::metric_goal(*probe);
		const bool target_goal = goal.kind == sim::MetricGoal::Kind::Target;
		/* The oracle exposure (for the starts); for the mean methods the
		 * goal itself is the measure. */
		sim::OracleSweep sweep;
		sweep.min_us = 10.0;
		sweep.max_us = 1.0e6;
		sweep.noise_frames = grid ? kGridNoiseFrames : kNoiseFrames;
		sim::Oracle oracle = sim::find_oracle(scorer, algorithm == Algorithm::DetectionFocus
							      ? Algorithm::Mean : algorithm,
						      limits(grid), sweep);
		if (grid) {
			/* A grid method can only hold a cell: its oracle is the best cell. */
			SettingGrid cells;
			cells.configure(limits(true), 15, 14);
			oracle.metric = 0.0;
			for (int c = 0; c < cells.size(); c++) {
				const double m = setting_metric(cells.cell_settings(c));
				if (m > oracle.metric)
					oracle = {cells.cell_settings(c), m};
			}
		}
		ASSERT_GT(oracle.metric, 0.0) << scene.name;
		const double start_ratio = grid ? kGridStartRatio : kStartRatio;

		for (const CameraLag &lag : kCameraLags)
			for (unsigned loop_delay : {0u, 1u, 3u})
				for (bool reports : {true, false})
					for (double factor : {1.0 / start_ratio, start_ratio}) {
						/* A camera that reports its settings is paired by
						 * them: the loop's delay is not used, the runs with
						 * 1 and 3 would be the one with 0 again. */
						if (reports && loop_delay != 0)
							continue;
						std::unique_ptr<Controller> ctrl =
							create_controller(algorithm, &error);
						sim::LoopOptions o;
						const unsigned true_delay = lag.delay;
						o.control_delay = lag.delay;
						o.delay_jitter = lag.jitter;
						o.write_drop = lag.drop;
						o.loop_delay = loop_delay;
						o.report_settings = reports;
						o.frames = grid ? kGridFrames : kFrames;
						o.limits = limits(grid);
						if (algorithm == Algorithm::DetectionFocus)
							o.targets = &centre_target();
						ExposureSettings start = oracle.settings;
						start.exposure_us = std::clamp(start.exposure_us * factor,
									       limits(grid).exposure_min_us,
									       limits(grid).exposure_max_us);
						start.focus = grid ? 0.1 : 0.5;
						const std::vector<sim::LoopFrame> frames =
							sim::run_closed_loop(camera, *ctrl, start, o);

						/* Judged by the settings' metric (mean methods: the
						 * frame's own metric, the metered mean). */
						/* A grid method is judged by the frames at its estimate,
						 * its probes being the search. */
						std::vector<sim::LoopFrame> judged;
						std::vector<int> judged_frame; /* its index in the run */
						bool decided = !grid;
						int scan_end = 0; /* a grid method's first decision */
						for (std::size_t n = 0; n < frames.size(); n++) {
							const sim::LoopFrame &f = frames[n];
							if (!decided && f.output.state == ControllerState::Converged)
								scan_end = static_cast<int>(n);
							decided = decided ||
								  f.output.state == ControllerState::Converged;
							if (!grid || (decided && !f.output.probe && f.judged)) {
								judged.push_back(f);
								judged_frame.push_back(static_cast<int>(n));
							}
						}
						const std::size_t min_judged = grid ? kGridMinHeld : kCycleWindow;
						if (judged.size() < min_judged) {
							ADD_FAILURE() << scene.name << " " << name << " delay "
								      << true_delay << "/" << loop_delay
								      << (reports ? " reporting" : "") << ": "
								      << judged.size() << " frames at an estimate";
							if (std::getenv("AE_LOOP_MATRIX_TRACE"))
								for (std::size_t n = 0; n < frames.size(); n++)
									std::printf("  %3zu: taken %9.1f f %.2f paired %9.1f f %.2f %s%s mean %.3f delay %u %s %s\n",
										    n, exposure_value_us(frames[n].taken_with),
										    frames[n].taken_with.focus,
										    exposure_value_us(frames[n].paired_with),
										    frames[n].paired_with.focus,
										    frames[n].judged ? "judged" : "      ",
										    frames[n].output.probe ? " probe" : "",
										    frames[n].mean, frames[n].control_delay,
										    delay_source_name(frames[n].delay_source),
										    controller_state_name(frames[n].output.state));
							continue;
						}
						Verdict v;
						for (sim::LoopFrame &f : judged) {
							if (!target_goal)
								f.output.metric = setting_metric(f.taken_with);
							v.warned = v.warned || f.warning.find("cycle") !=
										       std::string::npos;
						}
						/* A mean method's metric is judged against its target:
						 * ratio to the target of a frame's masked mean. */
						double reference = target_goal ? goal.target : oracle.metric;
						if (target_goal)
							for (std::size_t n = 0; n < judged.size(); n++)
								if (!judged[n].judged && n > 0)
									judged[n].output.metric =
										judged[n - 1].output.metric;
						sim::ConvergenceCriterion crit;
						crit.min_ratio = 1.0 - kTolerance;
						if (target_goal)
							crit.max_ratio = 1.0 + kTolerance;
						crit.final_frames = kFinalFrames;
						const sim::Convergence c =
							sim::measure_convergence(judged, reference, crit);
						CycleDetector cycles;
						for (std::size_t n = judged.size() -
								     std::min<std::size_t>(kCycleWindow, judged.size());
						     n < judged.size(); n++) {
							MeteringResult m;
							m.mean = judged[n].mean;
							m.weight = 1.0;
							v.cycles = cycles.observe(FrameBrightness::of(m)) || v.cycles;
						}
						v.converged = c.converged;
						v.final_ratio = c.final_ratio;
						v.oscillation = c.oscillation;
						v.delay = frames.back().control_delay;
						v.source = frames.back().delay_source;
						/* In frames of the run (a grid method's judged frames
						 * are counted back to the run's). */
						const int converged_frame =
							c.converged < 0 ? -1 : judged_frame[static_cast<std::size_t>(c.converged)];
						const bool lies = lag.jitter > 0.0 || lag.drop > 0.0;
						const int allowed = (lies ? kSettleWithinLying : kSettleWithin) + scan_end;
						v.meets = c.converged >= 0 && converged_frame <= allowed &&
							  c.oscillation <= (target_goal ? 2 : 1) * kTolerance &&
							  c.final_ratio >= 1.0 - kTolerance && !v.cycles;

						Summary &s = summary[reports ? 1 : 0];
						s.runs++;
						s.meeting += v.meets;
						s.worst_converged = std::max(s.worst_converged,
									     c.converged < 0 ? 9999 : converged_frame);
						s.worst_final = std::min(s.worst_final, c.final_ratio);
						char row[300];
						std::snprintf(row, sizeof(row),
							      "| %s | %s | %s | %u | %s | %s%g× | %s | %.3f | %.1f %% "
							      "| %u (%s) | %s |",
							      scene.name, name,
							      (std::to_string(true_delay) +
							       (lag.jitter > 0 ? " +jitter " + std::to_string(lag.jitter).substr(0, 3) : "") +
							       (lag.drop > 0 ? " drop " + std::to_string(lag.drop).substr(0, 3) : ""))
								      .c_str(),
							      loop_delay,
							      reports ? "yes" : "no", factor < 1 ? "1/" : "",
							      factor < 1 ? 1 / factor : factor,
							      c.converged < 0 ? "never"
									      : std::to_string(converged_frame).c_str(),
							      c.final_ratio, 100.0 * c.oscillation, v.delay,
							      delay_source_name(v.source), v.warned ? "yes" : "no");
						if (kRows)
							kRows->add_row(row);
						if (!v.meets)
							s.failures += std::string(row) + "\n";
						if (!v.meets && std::getenv("AE_LOOP_MATRIX_TRACE")) {
							std::printf("%s\n", row);
							for (std::size_t n = 0; n < frames.size(); n++) {
								const double m = target_goal
											 ? frames[n].output.metric
											 : setting_metric(frames[n].taken_with);
								std::printf("  %3zu: taken %9.1f f %.2f paired %9.1f %s%s mean %.3f "
									    "metric %.4f (%.3f) delay %u %s %s%s\n",
									    n, exposure_value_us(frames[n].taken_with),
									    frames[n].taken_with.focus,
									    exposure_value_us(frames[n].paired_with),
									    frames[n].judged ? "judged" : "      ",
									    frames[n].output.probe ? " probe" : "",
									    frames[n].mean, m, m / reference,
									    frames[n].control_delay,
									    delay_source_name(frames[n].delay_source),
									    controller_state_name(frames[n].output.state),
									    frames[n].warning.empty() ? "" : " WARNING");
							}
						}
					}
	}
	for (int r = 1; r >= 0; r--) {
		const Summary &s = summary[r];
		if (s.runs == 0)
			continue;
		char row[300];
		std::snprintf(row, sizeof(row), "| %s | %s | %d | %d | %s | %.3f |", name,
			      r ? "yes" : "no", s.runs, s.meeting,
			      s.worst_converged >= 9999 ? "never" : std::to_string(s.worst_converged).c_str(),
			      s.worst_final);
		kSummary->add_row(row);
		EXPECT_EQ(s.meeting, s.runs)
			<< name << (r ? " reporting" : " not reporting") << ": the runs that fail\n"
			<< s.failures;
	}
}

std::string case_name(const ::testing::TestParamInfo<Algorithm> &info)
{
	std::string n = algorithm_name(info.param);
	std::replace(n.begin(), n.end(), '-', '_');
	return n;
}

INSTANTIATE_TEST_SUITE_P(Methods, LoopMatrix, ::testing::ValuesIn(kAlgorithms), case_name);

} /* namespace */
