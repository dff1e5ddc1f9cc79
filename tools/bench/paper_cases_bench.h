/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/sim/paper_cases.h"
#include "result_table.h"

namespace autoexposure::bench {

/** The methods of paper 000's Table I, as the simulator runs them. */
enum class PaperMethod {
	Fixed,          /**< "no ExpCom, no focus change": the start settings throughout */
	Mean,           /**< "auto-exposing of camera": mean brightness, focus fixed */
	MeanContrastAf, /**< "auto-focusing of camera": mean with contrast autofocus */
	Sweep,          /**< "scanning of all possible parameters" */
	ParticleFilter, /**< "applying a particle filter" */
};

/** Every method, in Table I's order. */
const std::vector<PaperMethod> &paper_methods();
/** fixed, mean, mean+contrast-af, sweep, particle-filter. */
const char *paper_method_name(PaperMethod method);
bool parse_paper_method(const std::string &name, PaperMethod *out);

/** A new controller for @p method; nullptr and *error when the library lacks it. */
std::unique_ptr<Controller> make_paper_controller(PaperMethod method, std::string *error);

/** How every case is run (ae-bench --paper-cases). */
struct PaperRunOptions {
	int width = 640;
	int height = 480;
	/** Frames per case that are not probes (the paper's 100 test images). */
	int frames = 100;
	unsigned control_delay = 3;
	std::uint32_t seed = 11;
	/**
	 * What the controllers may use, which the sweep's and the particle
	 * filter's grid spans (15 exposure levels half a stop apart, 14 focus
	 * levels from infinity to 1 m): shutter 1 ms to 128 ms, no gain.
	 */
	ExposureLimits limits = default_limits();
	/** Where every method starts, and what `fixed` keeps: the middle
	 * exposure level (11.3 ms) and focus 0.5 (2 m). */
	ExposureSettings start = default_start();
	/** Controller::set_probe_budget(); 1: the paper's runs (Table I). */
	double probe_budget = 1.0;
	/** The scene frame at which the light falls by kLightFallFactor on top
	 * of the case's own script (--light-fall); −1: it does not. */
	long light_fall_frame = -1;
	static constexpr double kLightFallFactor = 1.0 / 16.0;

	static ExposureLimits default_limits();
	static ExposureSettings default_start();
};

/** One method on one case: Table I's cells and what they cost. */
struct PaperRunResult {
	std::string case_name;
	PaperMethod method = PaperMethod::Fixed;
	int frames = 0;        /**< camera frames, probes included */
	int output_frames = 0; /**< frames that are not probes: those measured */
	int decisions = 0;     /**< sim::split_decisions() */
	double lines_detected_mean = 0.0; /**< N̄_det over the output frames */
	double lines_correct_mean = 0.0;  /**< N̄_cor */
	double frames_per_decision = 0.0;        /**< frames / decisions */
	double probe_frames_per_decision = 0.0;  /**< mean over the decisions */
	double probe_frames_per_decision_median = 0.0;
	double cpu_ms_per_decision = 0.0;        /**< mean process() CPU time of a decision */
	double cpu_ms_per_decision_median = 0.0;
	double line_measure_ms_median = 0.0;     /**< Canny + Hough + matching on one frame */
	ExposureSettings final_settings;         /**< of the last output frame */
	double probe_budget = 1.0;
	double probe_share = 0.0;            /**< probe frames / frames */
	double probe_share_after_scan = 0.0; /**< the same after the first decision */
	/**
	 * With a light fall: camera frames from the first frame that shows it to
	 * the first frame that is not a probe taken at an exposure value √(1 /
	 * kLightFallFactor) times (4×) the last one before it, or at the limits'
	 * largest; NaN without a fall, −1 when the run ended first.
	 */
	double reconverge_frames = std::nan("");
};

/**
 * Runs @p method on @p c: the case's scene and scripts on the simulator's
 * camera, the scene advancing on frames that are not probes
 * (sim::SceneClock::OutputFrames), the line measure on each of those.
 * False and *error when the case or the controller cannot be set up.
 */
bool run_paper_case(const sim::PaperCase &c, PaperMethod method, const PaperRunOptions &options,
		    PaperRunResult *result, std::string *error);

/** The columns of a result row (CSV and markdown). */
std::vector<Column> paper_result_columns();
/** @p r as a new row of @p table (columns from paper_result_columns()). */
void add_paper_result_row(ResultTable *table, const PaperRunResult &r);

/**
 * Table I in the paper's layout — a row per case, N̄_det and N̄_cor per
 * method — then the cost: frames, probe frames and CPU ms per decision per
 * case and method; both markdown.
 */
void write_table_i(std::FILE *out, const std::vector<PaperRunResult> &results);

} /* namespace autoexposure::bench */
