/* SPDX-License-Identifier: LGPL-2.1-or-later */
/*
 * ae-bench: the closed-loop benchmark (issue 3). Every controller runs on the
 * simulator's camera model without GStreamer, a request taking effect
 * control-delay frames later, from R× the oracle exposure. The oracle is the
 * setting (shutter log sweep × gain steps) of the same frame whose metric,
 * as the controller reports it, is best. Per run: frames to converge,
 * overshoot, oscillation, converged metric / oracle, mean brightness,
 * FAST / Shi-Tomasi / SIFT counts (final frames and oracle frame) and the
 * median time of Controller::process(), and under pan motion the KLT
 * tracks that pass a RANSAC homography check: a CSV row and a markdown row
 * per run, then the feature counts as scene × algorithm tables; --report
 * adds figures. Deterministic by seed except the times (docs/benchmarks.md).
 *
 *   ae-bench --scene builtin:default --algorithms mean,gamma-linear --csv out.csv
 *
 * --paper-cases runs paper 000's Table I instead (bench/paper_cases_bench.h),
 * --rig two cameras of one rig on the halves of each scene (bench/rig_bench.h).
 *
 * Exit codes: 0 done, 1 failure (printed), 2 bad usage.
 */
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/sim/closed_loop.h"
#include "autoexposure/sim/exposure_stack.h"
#include "autoexposure/sim/illumination_script.h"
#include "autoexposure/sim/motion_path.h"
#include "autoexposure/sim/paper_cases.h"
#include "autoexposure/sim/scene_source.h"
#include "autoexposure/sim/target_script.h"
#include "autoexposure/tags/apriltag_pattern.h"
#include "bench/detection_measure.h"
#include "bench/feature_tracking.h"
#include "bench/paper_cases_bench.h"
#include "bench/report.h"
#include "bench/result_table.h"
#include "bench/rig_bench.h"
#include "bench/run_measure.h"
#include "bench/task_measures.h"
#include "command_line.h"

using namespace autoexposure;
using autoexposure::bench::Column;
using autoexposure::bench::ResultTable;
using autoexposure::bench::RunMeasure;

namespace {

using cli::kExitFailure;
using cli::kExitOk;
using cli::kExitUsage;
using cli::parse_double;
using cli::parse_double_list;
using cli::parse_int;
using cli::split_list;

/* Issue 3's criterion, reported per run: within 20 frames, oscillation ≤ 5 %. */
constexpr double kTolerance = 0.05;
constexpr int kConvergeWithin = 20;

/* Every name of the algorithm enum; the factory decides which exist. */
const Algorithm kAllAlgorithms[] = {
	Algorithm::Mean,           Algorithm::DetectionFocus, Algorithm::GammaLinear,
	Algorithm::GammaNonlinear, Algorithm::GradientAscent, Algorithm::NoiseAware,
	Algorithm::ParticleFilter, Algorithm::Sweep,
};

/* A --scene with the --target and --illumination in force for it. */
struct SceneArg {
	std::string spec;
	std::string target;       /**< TargetScript spec: an AprilTag in the scene */
	std::string illumination; /**< IlluminationScript spec */
	std::string stack_mode;   /**< "", nearest or merge */
};

struct Options {
	std::vector<SceneArg> scenes;
	std::vector<Algorithm> algorithms;
	std::vector<double> start_ratios{0.01, 100.0};
	std::string crf_file; /* merge mode's inverse response */
	int frames = 60;
	unsigned control_delay = 3;
	std::uint32_t seed = 11;
	int width = 640;
	int height = 480;
	sim::OracleSweep sweep;
	int feature_frames = 3;
	std::string csv;
	std::string md;
	std::string trace;
	std::vector<std::string> motions; /**< each scene runs under each; empty: none */
	std::string report;
	/* Paper 000's Table I (--paper-cases / --case). */
	std::vector<std::string> paper_cases;
	std::vector<bench::PaperMethod> paper_methods;
	std::vector<double> probe_budgets{1.0}; /* the paper's runs */
	long light_fall_frame = -1;
	bool frames_given = false;
	bool rig = false; /* --rig: two cameras, one decision (issue 20) */
	bool gains_given = false;
	bool task_measures = false; /* --task-measures */
};

void usage(FILE *out)
{
	std::fprintf(out,
		"usage: ae-bench [--scene PATH|builtin:NAME]... [options]\n"
		"Runs each controller in closed loop on the simulator's camera model and\n"
		"compares it with the oracle (the best setting of the same frame).\n"
		"\n"
		"  --scene SPEC             radiance file (.exr, .hdr, .pfm) or builtin:NAME;\n"
		"                           repeat for several scenes (default builtin:default);\n"
		"                           stack:DIR, stack-seq:DIR: an exposure stack, started\n"
		"                           from its darkest and its brightest image, run still\n"
		"                           (a stack-seq's own motion is tracked by KLT)\n"
		"  --stack-mode M           nearest (default: the real images, the oracle over\n"
		"                           them) or merge (their radiance map, camera model)\n"
		"                           for the stack scenes after it (as --target)\n"
		"  --crf-file SPEC          merge mode: the stack's inverse response (file or\n"
		"                           builtin:NAME; default: recovered from the stack)\n"
		"  --algorithms a,b,...     controllers (default: all the factory provides)\n"
		"  --start-exposure-ratio R[,R...]\n"
		"                           start at R x the oracle's exposure value, as shutter\n"
		"                           at 0 dB (default 0.01,100)\n"
		"  --frames N               frames per run (default 60)\n"
		"  --control-delay D        frames until a request takes effect (default 3)\n"
		"  --seed S                 noise seed (default 11)\n"
		"  --width W, --height H    frame size, GRAY8 (default 640x480)\n"
		"  --gain-steps DB[,DB...]  gains of the oracle's sweep; the controllers may use\n"
		"                           0 dB up to the largest (default 0,6,12,18,24)\n"
		"  --sweep-steps N          shutters of the oracle's log sweep, 10 us..1 s\n"
		"                           (default 48; a finer look around the best follows)\n"
		"  --feature-frames K       final frames whose features are counted (default 3)\n"
		"  --target SPEC            an AprilTag in front of the scene (hdrsimsrc's\n"
		"                           target syntax, e.g. tag,from=0.04,size=0.2,frames=200);\n"
		"                           adds the detection ratio and the smallest detected\n"
		"                           tag, the detections fed back to the controller;\n"
		"                           'none': no tag\n"
		"  --illumination SPEC      light over time (hdrsimsrc's illumination syntax);\n"
		"                           'none': constant\n"
		"                           --target and --illumination apply to the --scene\n"
		"                           options after them; given after the last --scene,\n"
		"                           to every scene that has none\n"
		"  --csv FILE               one row per run, every column\n"
		"  --md FILE                markdown table (default: standard output)\n"
		"  --trace FILE             one CSV row per frame of every run (settings,\n"
		"                           metric, state, mean, process() time)\n"
		"  --motion SPEC            camera motion, none or pan[,speed=PX][,width=W];\n"
		"                           repeat to run every scene under each (default none)\n"
		"  --report DIR             DIR/report.md with figures (PNG, gnuplot from CSV;\n"
		"                           AE_BENCH_GNUPLOT=none: CSV and scripts only)\n"
		"  --task-measures          instead: FAST, Shi-Tomasi, KLT inliers (under pan)\n"
		"                           and tag detections of each method's final frames\n"
		"                           against the best of each measure's own sweep, the\n"
		"                           distributions per method, all and per half of the\n"
		"                           scenes (docs/benchmarks.md)\n"
		"  --quick                  small and short, for tests: 320x240, 40 frames,\n"
		"                           24 sweep steps, gains 0,12, 1 feature frame\n"
		"                           (options after it override)\n"
		"\n"
		"Paper 000's Table I instead of the runs above:\n"
		"  --paper-cases            its six cases on the builtin room, each method:\n"
		"                           N_det and N_cor of Canny + Hough against the\n"
		"                           scene's lines on every frame that is not a probe,\n"
		"                           probe frames and CPU time per decision\n"
		"  --case NAME              one case (repeat for several): %s\n"
		"  --probe-budgets a,b,...  --paper-cases: sweep and particle-filter at each\n"
		"                           probe budget 0..1 (default 1, the paper's runs)\n"
		"  --light-fall FRAME       the light falls 16x at scene frame FRAME on top of\n"
		"                           each case's script; adds the camera frames until\n"
		"                           the held exposure value has risen 4x\n"
		"  --methods a,b,...        fixed, mean, mean+contrast-af, sweep,\n"
		"                           particle-filter (default: all)\n"
		"  --frames N               here: frames per case that are not probes (100)\n"
		"  --width, --height, --control-delay, --seed, --csv, --md, --report as above\n"
		"\n"
		"A camera rig instead (issue 20):\n"
		"  --rig                    two cameras on the left and the right half of each\n"
		"                           --scene, one Rig deciding for both (15 fps, from\n"
		"                           300 us): frames the two took with different\n"
		"                           settings, frames until the joint metric stays\n"
		"                           >= 95 %% of its oracle, and each camera's metric at\n"
		"                           the rig's setting against its own oracle; with\n"
		"                           --algorithms, --frames, --width, --height (each\n"
		"                           camera's), --control-delay, --seed, --sweep-steps,\n"
		"                           --gain-steps (the largest; default 24 dB), --csv,\n"
		"                           --md; exit 1 when the cameras' settings ever differ\n"
		"  --help\n"
		"Exit codes: 0 done, 1 failure, 2 bad usage.\n",
		sim::paper_case_names().c_str());
}

bool parse_algorithm(const std::string &name, Algorithm *out)
{
	for (Algorithm a : kAllAlgorithms)
		if (name == algorithm_name(a)) {
			*out = a;
			return true;
		}
	return false;
}

void apply_quick(Options *o)
{
	o->width = 320;
	o->height = 240;
	o->frames = 40;
	o->sweep.steps = 24;
	o->sweep.refine_steps = 8;
	o->sweep.gains_db = {0.0, 12.0};
	o->feature_frames = 1;
}

/* The label of a scene in the tables: the builtin's name or the file's stem. */
std::string scene_label(const std::string &spec)
{
	if (spec.rfind("builtin:", 0) == 0)
		return spec.substr(8) == "default" ? "builtin" : spec;
	const std::size_t slash = spec.find_last_of('/');
	std::string name = slash == std::string::npos ? spec : spec.substr(slash + 1);
	const std::size_t dot = name.find_last_of('.');
	return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

std::string ratio_label(double r)
{
	char buf[32];
	if (r < 1.0)
		std::snprintf(buf, sizeof(buf), "1/%g×", 1.0 / r);
	else
		std::snprintf(buf, sizeof(buf), "%g×", r);
	return buf;
}

double median(std::vector<double> v)
{
	if (v.empty())
		return std::nan("");
	std::sort(v.begin(), v.end());
	const std::size_t mid = v.size() / 2;
	return v.size() % 2 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
}

double percentile(std::vector<double> v, double p)
{
	if (v.empty())
		return std::nan("");
	const auto k = static_cast<std::size_t>(std::ceil(p * v.size())) - 1;
	std::nth_element(v.begin(), v.begin() + k, v.end());
	return v[k];
}

/*
 * What the camera looks at during a run: a scene, still or panned across,
 * with its tag and its light; applied in make_camera().
 */
struct Scenario {
	std::string label; /**< the scene column */
	std::string spec;  /**< as given to --scene */
	std::shared_ptr<const sim::SceneSource> source;
	sim::MotionPath motion;
	sim::TargetScript target;
	sim::TargetPattern pattern;
	sim::IlluminationScript illumination;
	/** With a tag: the detector, whose boxes go back to the controller. */
	std::shared_ptr<bench::DetectionMeasure> detection;

	/** The view changes during a run: a pan, or a stack-seq's next instant. */
	bool camera_moves(int frames) const
	{
		return motion != sim::MotionPath() ||
		       (frames > 0 && source->instant(static_cast<std::uint64_t>(frames - 1)) != 0);
	}
};

/* Where a run starts: R× the oracle, or an exposure stack's darkest and brightest image. */
struct Start {
	std::string label;
	double ratio; /**< exposure value / the oracle's */
	ExposureSettings settings;
};

std::vector<Start> start_settings(const Scenario &scenario, const sim::Oracle &oracle,
				  const Options &o)
{
	const double oracle_ev = exposure_value_us(oracle.settings);
	std::vector<Start> starts;
	if (const auto *stack = dynamic_cast<const sim::StackScene *>(scenario.source.get())) {
		const std::vector<sim::StackImage> &images = stack->stacks().front().images;
		for (const sim::StackImage *image : {&images.front(), &images.back()})
			starts.push_back({image == &images.front() ? "darkest" : "brightest",
					  image->exposure_value_us() / oracle_ev, image->settings()});
		return starts;
	}
	for (double ratio : o.start_ratios) {
		ExposureSettings start = oracle.settings;
		start.exposure_us = ratio * oracle_ev;
		start.gain_db = 0.0;
		starts.push_back({ratio_label(ratio), ratio, start});
	}
	return starts;
}

/* The columns of every run: what it was, the oracle, convergence, time. */
std::vector<Column> run_columns()
{
	using bench::printf_format;
	auto frame_or_never = [](double v) {
		return v < 0 ? std::string("never") : printf_format("%.0f")(v);
	};
	auto percent = printf_format("%.1f %%");
	return {
		{"scene", "scene", {}},
		{"algorithm", "algorithm", {}},
		{"start_label", "start", {}},
		{"start_ratio", "", {}},
		{"frames", "", {}},
		{"control_delay", "", {}},
		{"seed", "", {}},
		{"width", "", {}},
		{"height", "", {}},
		{"oracle_exposure_us", "oracle µs", printf_format("%.0f")},
		{"oracle_gain_db", "oracle dB", printf_format("%.0f")},
		{"oracle_metric", "", {}},
		{"converged_frame", "frames to converge", frame_or_never},
		{"final_ratio", "final metric / oracle", printf_format("%.3f")},
		{"overshoot_ev", "overshoot EV", printf_format("%.2f")},
		{"oscillation_percent", "oscillation", percent},
		{"exposure_spread", "", {}},
		{"meets_criterion", "", {}},
		{"final_exposure_us", "final µs", printf_format("%.0f")},
		{"final_gain_db", "final dB", printf_format("%.1f")},
		{"mean_brightness", "mean", printf_format("%.2f")},
	};
}

std::vector<Column> time_columns()
{
	/* Whole µs where that is three digits or more, three digits below. */
	auto us = [](double v) {
		return bench::printf_format(v >= 100.0 ? "%.0f" : "%.3g")(v);
	};
	return {
		{"process_median_us", "process µs (median)", us},
		{"process_p90_us", "", {}},
		{"process_cpu_median_us", "CPU µs (median)", us},
		{"process_cpu_p90_us", "CPU µs (p90)", us},
	};
}

struct Bench {
	const Options &o;
	ExposureLimits limits;
	std::vector<std::unique_ptr<RunMeasure>> measures; /* of every run */
	bool detection = false; /* some scenario has a tag */
	ResultTable table;
	std::FILE *trace = nullptr; /* per-frame rows, when asked for */
	bench::Report *report = nullptr; /* figures, when asked for */

	Bench(const Options &options, const std::vector<Scenario> &scenarios) : o(options)
	{
		/* A shutter wide enough for 100× of any oracle; gain up to the sweep's. */
		limits.exposure_min_us = 0.1;
		limits.exposure_max_us = 1.0e9;
		limits.gain_min_db = 0.0;
		limits.gain_max_db = *std::max_element(o.sweep.gains_db.begin(), o.sweep.gains_db.end());
		measures.push_back(std::make_unique<bench::FeatureMeasure>(o.feature_frames));
		measures.push_back(std::make_unique<bench::TrackingMeasure>());
		table.add_columns(run_columns());
		for (const auto &m : measures)
			table.add_columns(m->columns());
		for (const Scenario &s : scenarios)
			if (s.detection && !detection) {
				detection = true;
				table.add_columns(s.detection->columns());
			}
		table.add_columns(time_columns());
	}

	sim::SimulatedCamera make_camera(const Scenario &scenario) const;
	void write_markdown(std::FILE *out) const;
	void run_scenario(const Scenario &scenario);
	void write_trace(const std::string &label, Algorithm algorithm, double ratio,
			 double oracle_metric, const std::vector<sim::LoopFrame> &frames);
};

void Bench::write_trace(const std::string &label, Algorithm algorithm, double ratio,
			double oracle_metric, const std::vector<sim::LoopFrame> &frames)
{
	if (!trace)
		return;
	for (std::size_t n = 0; n < frames.size(); n++) {
		const sim::LoopFrame &f = frames[n];
		std::fprintf(trace, "%s,%s,%g,%zu,%.6g,%.6g,%.6g,%.6g,%s,%.6g,%.6g,%.6g\n",
			     label.c_str(), algorithm_name(algorithm), ratio, n,
			     f.taken_with.exposure_us, f.taken_with.gain_db, f.output.metric,
			     f.output.metric / oracle_metric, controller_state_name(f.output.state),
			     f.mean, f.process_us, f.process_cpu_us);
	}
}

/* The run table, then the feature counts per scene and method (thesis Table 4.2). */
void Bench::write_markdown(std::FILE *out) const
{
	table.write_markdown(out);
	for (const auto &[key, name] : {std::pair<const char *, const char *>{"fast", "FAST"},
					{"shi_tomasi", "Shi-Tomasi"},
					{"sift", "SIFT"}}) {
		std::fprintf(out, "\n%s features of the final frames, mean over the start ratios:\n\n",
			     name);
		table.write_pivot(out, "scene", "algorithm", key);
	}
	if (detection) {
		std::fprintf(out, "\nDetection ratio (frames with the tag found / frames with it in "
			     "view), mean over the start ratios:\n\n");
		table.write_pivot(out, "scene", "algorithm", "detection_ratio");
	}
	bool tracked = false; /* only runs with motion track */
	for (std::size_t r = 0; r < table.rows(); r++)
		tracked = tracked || !std::isnan(table.number(r, "klt_inliers_mean"));
	if (!tracked)
		return;
	std::fprintf(out, "\nKLT-tracked features passing the RANSAC homography check, per frame "
		     "pair of the converged part, mean over the start ratios:\n\n");
	table.write_pivot(out, "scene", "algorithm", "klt_inliers_mean");
}

sim::SimulatedCamera Bench::make_camera(const Scenario &scenario) const
{
	sim::SimulatedCamera camera(scenario.source, o.width, o.height, o.seed);
	camera.renderer().set_target(scenario.target, scenario.pattern);
	camera.renderer().set_illumination(scenario.illumination);
	camera.renderer().set_motion(scenario.motion);
	return camera;
}

void Bench::run_scenario(const Scenario &scenario)
{
	const std::string &label = scenario.label;
	sim::SimulatedCamera camera = make_camera(scenario);
	std::vector<RunMeasure *> run_measures; /* this scenario's */
	for (const auto &m : measures)
		run_measures.push_back(m.get());
	if (scenario.detection)
		run_measures.push_back(scenario.detection.get());
	const bool moves = scenario.camera_moves(o.frames);
	for (Algorithm algorithm : o.algorithms) {
		/* Without a tag detection-focus is its fallback, mean metering:
		 * its runs would repeat mean's. */
		if (algorithm == Algorithm::DetectionFocus && !scenario.detection) {
			std::fprintf(stderr, "ae-bench: %s: no tag, detection-focus not run\n",
				     label.c_str());
			continue;
		}
		std::vector<sim::Oracle> probes;
		const sim::Oracle oracle = sim::find_oracle(camera, algorithm, limits, o.sweep, 0,
							    report ? &probes : nullptr);
		const ImageView &oracle_frame = camera.take(0, oracle.settings);
		for (RunMeasure *m : run_measures)
			m->oracle_frame(oracle_frame);
		if (report)
			report->add_oracle(label, algorithm_name(algorithm), oracle, probes,
					   oracle_frame);

		for (const Start &from : start_settings(scenario, oracle, o)) {
			const double ratio = from.ratio;
			const ExposureSettings &start = from.settings;
			std::unique_ptr<Controller> ctrl = create_controller(algorithm, nullptr);
			const sim::MetricGoal goal = sim::metric_goal(*ctrl);

			sim::LoopOptions loop;
			loop.control_delay = o.control_delay;
			loop.frames = o.frames;
			loop.limits = limits;
			loop.targets = scenario.detection ? scenario.detection->targets() : nullptr;
			for (RunMeasure *m : run_measures)
				m->begin_run({o.frames, moves});
			const std::vector<sim::LoopFrame> frames = sim::run_closed_loop(
				camera, *ctrl, start, loop,
				[&](const FrameContext &f, const ControllerOutput &out) {
					for (RunMeasure *m : run_measures)
						m->observe(f, out);
				});

			sim::ConvergenceCriterion criterion =
				sim::ConvergenceCriterion::for_goal(goal, kTolerance);
			const sim::Convergence c =
				sim::measure_convergence(frames, oracle.metric, criterion);
			write_trace(label, algorithm, ratio, oracle.metric, frames);
			const int window = std::min<int>(criterion.final_frames, frames.size());
			double mean = 0.0;
			for (std::size_t n = frames.size() - window; n < frames.size(); n++)
				mean += frames[n].mean / window;
			std::vector<double> times, cpu_times;
			for (const sim::LoopFrame &f : frames) {
				times.push_back(f.process_us);
				cpu_times.push_back(f.process_cpu_us);
			}
			const bool meets = c.converged >= 0 && c.converged <= kConvergeWithin &&
					   c.oscillation <= kTolerance;
			for (RunMeasure *m : run_measures)
				m->end_run({o.frames, c.converged, criterion.final_frames});

			table.begin_row();
			table.set("scene", label);
			table.set("algorithm", algorithm_name(algorithm));
			table.set("start_label", from.label);
			table.set("start_ratio", ratio);
			table.set("frames", o.frames);
			table.set("control_delay", o.control_delay);
			table.set("seed", o.seed);
			table.set("width", o.width);
			table.set("height", o.height);
			table.set("oracle_exposure_us", oracle.settings.exposure_us);
			table.set("oracle_gain_db", oracle.settings.gain_db);
			table.set("oracle_metric", oracle.metric);
			table.set("converged_frame", c.converged);
			table.set("final_ratio", c.final_ratio);
			table.set("overshoot_ev", c.overshoot_ev);
			table.set("oscillation_percent", 100.0 * c.oscillation);
			table.set("exposure_spread", c.exposure_spread);
			table.set("meets_criterion", meets ? "yes" : "no");
			table.set("final_exposure_us", frames.back().taken_with.exposure_us);
			table.set("final_gain_db", frames.back().taken_with.gain_db);
			table.set("mean_brightness", mean);
			for (RunMeasure *m : run_measures)
				m->fill(&table);
			table.set("process_median_us", median(times));
			table.set("process_p90_us", percentile(times, 0.9));
			table.set("process_cpu_median_us", median(cpu_times));
			table.set("process_cpu_p90_us", percentile(cpu_times, 0.9));
			if (report) /* the last frame again: rendering is deterministic */
				report->add_run(label, algorithm_name(algorithm), table.rows() - 1,
						frames, criterion.final_frames,
						camera.take(frames.size() - 1, frames.back().taken_with));

			std::fprintf(stderr, "ae-bench: %s %s from %s: %s, final %.3f of the oracle\n",
				     label.c_str(), algorithm_name(algorithm), from.label.c_str(),
				     c.converged < 0 ? "never converged"
						     : ("converged at " + std::to_string(c.converged)).c_str(),
				     c.final_ratio);
		}
	}
}

/* --csv (every row of @p table) and --md (or standard output: @p tables); false when one
 * cannot be written (printed). */
bool write_tables(const Options &o, const ResultTable &table,
		  const std::function<void(std::FILE *)> &tables)
{
	std::string error;
	if (!o.csv.empty() && !table.write_csv(o.csv, &error)) {
		std::fprintf(stderr, "ae-bench: %s\n", error.c_str());
		return false;
	}
	std::FILE *md = o.md.empty() ? stdout : std::fopen(o.md.c_str(), "w");
	if (!md) {
		std::fprintf(stderr, "ae-bench: cannot write %s\n", o.md.c_str());
		return false;
	}
	tables(md);
	if (md != stdout && std::fclose(md) != 0) {
		std::fprintf(stderr, "ae-bench: cannot write %s\n", o.md.c_str());
		return false;
	}
	return true;
}

/*
 * --paper-cases: paper 000's Table I, every method on every case asked
 * for, as markdown (--md or standard output), CSV and a report.
 */
int run_table_i(const Options &o, int argc, char **argv)
{
	bench::PaperRunOptions run;
	run.width = o.width;
	run.height = o.height;
	run.frames = o.frames_given ? o.frames : 100;
	run.control_delay = o.control_delay;
	run.seed = o.seed;
	run.light_fall_frame = o.light_fall_frame;
	std::vector<bench::PaperMethod> methods = o.paper_methods;
	if (methods.empty())
		methods = bench::paper_methods();
	/* Every controller is made before any run, so a missing one costs no time. */
	for (bench::PaperMethod m : methods) {
		std::string error;
		if (!bench::make_paper_controller(m, &error)) {
			std::fprintf(stderr, "ae-bench: %s: %s\n", bench::paper_method_name(m),
				     error.c_str());
			return kExitFailure;
		}
	}

	const auto t0 = std::chrono::steady_clock::now();
	std::vector<bench::PaperRunResult> results;
	ResultTable table;
	table.add_columns(bench::paper_result_columns());
	for (const std::string &name : o.paper_cases) {
		const sim::PaperCase &c = *sim::find_paper_case(name);
		for (bench::PaperMethod m : methods)
		for (double budget : o.probe_budgets) {
			const bool probes = m == bench::PaperMethod::Sweep ||
					    m == bench::PaperMethod::ParticleFilter;
			if (!probes && budget != o.probe_budgets.front())
				continue; /* a method that never probes runs once */
			run.probe_budget = budget;
			bench::PaperRunResult r;
			std::string error;
			if (!bench::run_paper_case(c, m, run, &r, &error)) {
				std::fprintf(stderr, "ae-bench: %s %s: %s\n", name.c_str(),
					     bench::paper_method_name(m), error.c_str());
				return kExitFailure;
			}
			std::fprintf(stderr,
				     "ae-bench: %s %s (probe budget %.2f): N_det %.1f, N_cor %.1f, %d frames, "
				     "%d decisions, %.1f probes and %.2f CPU ms per decision, probe share "
				     "%.3f (%.3f after the first decision), re-converged in %.0f frames\n",
				     name.c_str(), bench::paper_method_name(m), budget, r.lines_detected_mean,
				     r.lines_correct_mean, r.frames, r.decisions,
				     r.probe_frames_per_decision, r.cpu_ms_per_decision, r.probe_share,
				     r.probe_share_after_scan, r.reconverge_frames);
			bench::add_paper_result_row(&table, r);
			results.push_back(r);
		}
	}
	const double seconds =
		std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	std::fprintf(stderr, "ae-bench: %zu runs in %.1f s\n", results.size(), seconds);

	auto tables = [&](std::FILE *f) {
		std::fprintf(f, "Table I (paper 000), %dx%d, %d frames per case that are not "
			     "probes:\n\n", run.width, run.height, run.frames);
		bench::write_table_i(f, results);
		std::fprintf(f, "\nEvery run:\n\n");
		table.write_markdown(f);
	};
	if (!write_tables(o, table, tables))
		return kExitFailure;
	std::string error;
	if (!o.report.empty()) {
		bench::Report report;
		bench::BarChart chart =
			bench::BarChart::from_table(table, "case", "method", "lines_correct_mean");
		chart.name = "table-i-correct-lines";
		chart.title = "Paper 000's Table I on the simulator: correct lines per frame";
		chart.y_label = "N_cor, mean over the frames that are not probes (lines)";
		report.add_chart(chart, "Correct lines per case and method (Table I)",
				 "N̄_cor: Hough lines within (1 px, 1.15°) of a ground-truth edge of "
				 "the scene, per frame that is not a probe.");
		const bench::ReportContext context{bench::Report::command_line(argc, argv, o.report), seconds,
						   tables};
		if (!report.write(o.report, table, context, bench::Plotter::find(), &error)) {
			std::fprintf(stderr, "ae-bench: report: %s\n", error.c_str());
			return kExitFailure;
		}
	}
	return kExitOk;
}

/*
 * --rig: two cameras on the halves of every scene, each algorithm, as
 * markdown (--md or standard output) and CSV.
 */
int run_rig_table(const Options &o)
{
	bench::RigRunOptions run;
	run.width = o.width;
	run.height = o.height;
	run.frames = o.frames;
	run.control_delay = o.control_delay;
	run.seed = o.seed;
	run.sweep_steps = o.sweep.steps;
	if (o.gains_given)
		run.gain_max_db = *std::max_element(o.sweep.gains_db.begin(), o.sweep.gains_db.end());
	ResultTable table;
	table.add_columns(bench::rig_result_columns());
	bool apart = false;
	for (const SceneArg &arg : o.scenes) {
		std::string error;
		std::shared_ptr<const sim::SceneSource> scene = sim::SceneSource::open(arg.spec, &error);
		if (!scene) {
			std::fprintf(stderr, "ae-bench: cannot open scene '%s': %s\n", arg.spec.c_str(),
				     error.c_str());
			return kExitFailure;
		}
		for (Algorithm a : o.algorithms) {
			bench::RigRunResult r;
			if (!bench::run_rig(scene, scene_label(arg.spec), a, run, &r, &error)) {
				std::fprintf(stderr, "ae-bench: %s\n", error.c_str());
				return kExitFailure;
			}
			std::fprintf(stderr, "ae-bench: rig %s %s: %d frames apart, converged at %d%s%s\n",
				     r.scene.c_str(), algorithm_name(a), r.frames_apart, r.converged_frame,
				     r.warnings.empty() ? "" : "; ", r.warnings.c_str());
			apart = apart || r.frames_apart > 0;
			bench::add_rig_result_rows(&table, r);
		}
	}
	if (!write_tables(o, table, [&](std::FILE *f) { table.write_markdown(f); }))
		return kExitFailure;
	return apart ? kExitFailure : kExitOk;
}

} /* namespace */

/* A usage error: the message, the usage, the exit code. */
int bad(const std::string &what)
{
	std::fprintf(stderr, "ae-bench: %s\n", what.c_str());
	usage(stderr);
	return kExitUsage;
}

/* Run on (parse_command_line() found nothing to exit for). */
constexpr int kRun = -1;

/* The command line into *o: kRun, or the code to exit with (--help, a bad option). */
int parse_command_line(int argc, char **argv, Options *o)
{
	/* The --target and --illumination for the next --scene, and how many
	 * scenes there were when they were given (trailing ones: every scene). */
	std::string target_now, illumination_now, stack_mode_now;
	std::size_t target_at = 0, illumination_at = 0, stack_mode_at = 0;
	/* --quick first, so that options given with it override its values. */
	for (int i = 1; i < argc; i++)
		if (std::string(argv[i]) == "--quick")
			apply_quick(o);
	for (int i = 1; i < argc; i++) {
		const std::string arg = argv[i];
		if (arg == "--help" || arg == "-h") {
			usage(stdout);
			return kExitOk;
		}
		if (arg == "--quick")
			continue;
		if (arg == "--task-measures") {
			o->task_measures = true;
			continue;
		}
		if (arg == "--paper-cases") {
			for (const sim::PaperCase &c : sim::paper_cases())
				if (std::find(o->paper_cases.begin(), o->paper_cases.end(), c.name) ==
				    o->paper_cases.end())
					o->paper_cases.push_back(c.name);
			continue;
		}
		if (arg == "--rig") {
			o->rig = true;
			continue;
		}
		if (arg.rfind("--", 0) != 0)
			return bad("unexpected argument '" + arg + "'");
		if (i + 1 >= argc)
			return bad(arg + " needs a value");
		const std::string v = argv[++i];
		int n = 0;
		auto need_int = [&](int min, int max, int *out) {
			if (!parse_int(v, &n) || n < min || n > max)
				return false;
			*out = n;
			return true;
		};
		bool ok = true;
		if (arg == "--scene") {
			o->scenes.push_back({v, target_now, illumination_now, stack_mode_now});
		} else if (arg == "--algorithms") {
			o->algorithms.clear();
			for (const std::string &name : split_list(v)) {
				Algorithm a;
				if (!parse_algorithm(name, &a))
					return bad("unknown algorithm '" + name + "'");
				std::string error;
				if (!create_controller(a, &error))
					return bad(error);
				o->algorithms.push_back(a);
			}
		} else if (arg == "--stack-mode") {
			ok = v == "nearest" || v == "merge";
			stack_mode_now = v;
			stack_mode_at = o->scenes.size();
		} else if (arg == "--crf-file") {
			o->crf_file = v;
		} else if (arg == "--start-exposure-ratio") {
			ok = parse_double_list(v, 1e-6, 1e6, &o->start_ratios);
		} else if (arg == "--frames") {
			ok = need_int(2, 100000, &o->frames);
			o->frames_given = true;
		} else if (arg == "--case") {
			if (!sim::find_paper_case(v))
				return bad("unknown case '" + v + "' (the cases: " + sim::paper_case_names() +
					   ")");
			if (std::find(o->paper_cases.begin(), o->paper_cases.end(), v) == o->paper_cases.end())
				o->paper_cases.push_back(v);
		} else if (arg == "--methods") {
			o->paper_methods.clear();
			for (const std::string &name : split_list(v)) {
				bench::PaperMethod m;
				if (!bench::parse_paper_method(name, &m))
					return bad("unknown method '" + name +
						   "' (fixed, mean, mean+contrast-af, sweep, particle-filter)");
				o->paper_methods.push_back(m);
			}
		} else if (arg == "--light-fall") {
			ok = need_int(0, 1000000, &n);
			o->light_fall_frame = n;
		} else if (arg == "--probe-budgets") {
			ok = parse_double_list(v, 0.0, 1.0, &o->probe_budgets);
		} else if (arg == "--control-delay") {
			ok = need_int(0, 100, &n);
			o->control_delay = static_cast<unsigned>(n);
		} else if (arg == "--seed") {
			ok = need_int(0, 2147483647, &n);
			o->seed = static_cast<std::uint32_t>(n);
		} else if (arg == "--width") {
			ok = need_int(16, 16384, &o->width);
		} else if (arg == "--height") {
			ok = need_int(16, 16384, &o->height);
		} else if (arg == "--gain-steps") {
			ok = parse_double_list(v, 0.0, 60.0, &o->sweep.gains_db);
			o->gains_given = true;
		} else if (arg == "--sweep-steps") {
			ok = need_int(2, 10000, &o->sweep.steps);
		} else if (arg == "--feature-frames") {
			ok = need_int(0, 100000, &o->feature_frames);
		} else if (arg == "--csv") {
			o->csv = v;
		} else if (arg == "--md") {
			o->md = v;
		} else if (arg == "--trace") {
			o->trace = v;
		} else if (arg == "--target") {
			sim::TargetScript target;
			sim::TargetPattern pattern;
			std::string error;
			target_now = v == "none" ? "" : v;
			target_at = o->scenes.size();
			if (!target_now.empty() &&
			    (!sim::TargetScript::parse(target_now, &target, &error) ||
			     (target.active() &&
			      !tags::apriltag_pattern(target.family(), target.id(), &pattern, &error))))
				return bad("bad --target: " + error);
		} else if (arg == "--illumination") {
			sim::IlluminationScript light;
			std::string error;
			illumination_now = v == "none" ? "" : v;
			illumination_at = o->scenes.size();
			if (!illumination_now.empty() &&
			    !sim::IlluminationScript::parse(illumination_now, &light, &error))
				return bad("bad --illumination: " + error);
		} else if (arg == "--motion") {
			sim::MotionPath motion;
			std::string error;
			if (!sim::MotionPath::parse(v, &motion, &error))
				return bad("bad value '" + v + "' for --motion: " + error);
			o->motions.push_back(v);
		} else if (arg == "--report") {
			o->report = v;
		} else {
			return bad("unknown option '" + arg + "'");
		}
		if (!ok)
			return bad("bad value '" + v + "' for " + arg);
	}
	const std::size_t scenes_given = o->scenes.size();
	if (o->scenes.empty())
		o->scenes.push_back({"builtin:default", "", "", ""});
	for (SceneArg &scene : o->scenes) {
		if (scene.target.empty() && target_at == scenes_given)
			scene.target = target_now;
		if (scene.illumination.empty() && illumination_at == scenes_given)
			scene.illumination = illumination_now;
		if (scene.stack_mode.empty() && stack_mode_at == scenes_given)
			scene.stack_mode = stack_mode_now;
	}
	return kRun;
}

/* What the command line left unsaid: every algorithm the library has, no motion. */
void fill_defaults(Options *o)
{
	if (o->motions.empty())
		o->motions.push_back("none");
	if (o->algorithms.empty())
		for (Algorithm a : kAllAlgorithms)
			if (create_controller(a, nullptr))
				o->algorithms.push_back(a);
	o->feature_frames = std::min(o->feature_frames, o->frames);
}

/* Every scene × motion to run, each scene opened first so that a typo costs
 * no benchmark time: kRun, or the code to exit with. */
int make_scenarios(const Options &o, std::vector<Scenario> *scenarios)
{
	for (const SceneArg &arg : o.scenes) {
		std::string error;
		sim::SceneOptions scene_options;
		scene_options.stack_mode =
			arg.stack_mode == "merge" ? sim::StackMode::Merge : sim::StackMode::Nearest;
		scene_options.stack_response = o.crf_file;
		std::shared_ptr<const sim::SceneSource> s =
			sim::SceneSource::open(arg.spec, &error, scene_options);
		if (!s) {
			std::fprintf(stderr, "ae-bench: cannot open scene '%s': %s\n", arg.spec.c_str(),
				     error.c_str());
			return kExitFailure;
		}
		Scenario base{scene_label(arg.spec), arg.spec, s, {}, {}, {}, {}, nullptr};
		const bool stack = arg.spec.rfind("stack", 0) == 0 &&
				   dynamic_cast<const sim::StackScene *>(s.get());
		if (stack) /* one run can have both modes of one stack */
			base.label += arg.stack_mode == "merge" ? " merge" : " nearest";
		/* Parsed with the options already. */
		if (!arg.target.empty()) {
			sim::TargetScript::parse(arg.target, &base.target, &error);
			if (base.target.active()) {
				tags::apriltag_pattern(base.target.family(), base.target.id(),
						       &base.pattern, &error);
				base.detection = bench::DetectionMeasure::create(base.target,
										 base.pattern, &error);
				if (!base.detection)
					return bad("bad --target: " + error);
				base.label += " tag";
			}
		}
		if (!arg.illumination.empty()) {
			sim::IlluminationScript::parse(arg.illumination, &base.illumination, &error);
			base.label += " " + arg.illumination.substr(0, arg.illumination.find(','));
		}
		/* Real images do not pan, and a stack-seq moves by itself. */
		const bool real_images = !s->captured_settings(0).empty();
		const bool still_only = arg.spec.rfind("stack-seq:", 0) == 0 || real_images;
		if (real_images && base.detection)
			return bad("--target on " + arg.spec + ": its images are real (nearest "
				   "mode), no tag is drawn in them");
		for (const std::string &m : o.motions) {
			sim::MotionPath motion;
			sim::MotionPath::parse(m, &motion, &error); /* checked with the options */
			if (still_only && motion != sim::MotionPath()) {
				std::fprintf(stderr, "ae-bench: %s: real images, run still only (not %s)\n",
					     arg.spec.c_str(), m.c_str());
				continue;
			}
			/* "Desk pan speed=3": the label says which motion, without commas. */
			Scenario scenario = base;
			if (motion != sim::MotionPath())
				scenario.label += " " + m;
			std::replace(scenario.label.begin(), scenario.label.end(), ',', ' ');
			scenario.motion = motion;
			scenarios->push_back(scenario);
		}
	}

	return kRun;
}

/* --task-measures: the scenes' labels and targets as the runs', the tables as --csv, --md. */
static int run_task_measures(const Options &o)
{
	bench::TaskOptions t;
	t.algorithms = o.algorithms;
	t.start_ratios = o.start_ratios;
	t.width = o.width;
	t.height = o.height;
	t.frames = o.frames;
	t.control_delay = o.control_delay;
	t.seed = o.seed;
	t.sweep = o.sweep;
	t.final_frames = o.feature_frames;
	if (o.motions.front() != "none")
		t.pan = o.motions.front();
	std::vector<bench::TaskScene> scenes;
	for (const SceneArg &s : o.scenes)
		scenes.push_back({scene_label(s.spec), s.spec, s.target});
	ResultTable table;
	std::string error;
	if (!bench::run_task_measures(t, scenes, &table, &error)) {
		std::fprintf(stderr, "ae-bench: %s\n", error.c_str());
		return kExitFailure;
	}
	return write_tables(o, table, [&](std::FILE *f) { bench::write_task_markdown(f, table, t); })
		       ? kExitOk
		       : kExitFailure;
}

/* Runs @p scenarios and writes the tables, the trace and the report. */
int run_scenarios(const Options &o, const std::vector<Scenario> &scenarios, int argc, char **argv)
{
	const auto t0 = std::chrono::steady_clock::now();
	Bench bench(o, scenarios);
	bench::Report report;
	if (!o.report.empty())
		bench.report = &report;
	if (!o.trace.empty()) {
		bench.trace = std::fopen(o.trace.c_str(), "w");
		if (!bench.trace) {
			std::fprintf(stderr, "ae-bench: cannot write %s\n", o.trace.c_str());
			return kExitFailure;
		}
		std::fprintf(bench.trace, "scene,algorithm,start_ratio,frame,exposure_us,gain_db,"
					  "metric,metric_ratio,state,mean_brightness,process_us,"
					  "process_cpu_us\n");
	}
	for (const Scenario &scenario : scenarios)
		bench.run_scenario(scenario);
	const double seconds =
		std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	std::fprintf(stderr, "ae-bench: %zu runs in %.1f s\n", bench.table.rows(), seconds);

	if (bench.trace && std::fclose(bench.trace) != 0) {
		std::fprintf(stderr, "ae-bench: cannot write %s\n", o.trace.c_str());
		return kExitFailure;
	}
	if (!write_tables(o, bench.table, [&](std::FILE *f) { bench.write_markdown(f); }))
		return kExitFailure;
	std::string error;
	if (!o.report.empty()) {
		const bench::ReportContext context{bench::Report::command_line(argc, argv, o.report), seconds,
						   [&](std::FILE *f) { bench.write_markdown(f); }};
		if (!report.write(o.report, bench.table, context, bench::Plotter::find(), &error)) {
			std::fprintf(stderr, "ae-bench: report: %s\n", error.c_str());
			return kExitFailure;
		}
	}
	return kExitOk;
}

int main(int argc, char **argv)
{
	Options o;
	int code = parse_command_line(argc, argv, &o);
	if (code != kRun)
		return code;
	if (!o.paper_cases.empty())
		return run_table_i(o, argc, argv);
	fill_defaults(&o);
	if (o.rig)
		return run_rig_table(o);
	if (o.task_measures)
		return run_task_measures(o);
	std::vector<Scenario> scenarios;
	code = make_scenarios(o, &scenarios);
	if (code != kRun)
		return code;
	return run_scenarios(o, scenarios, argc, argv);
}
