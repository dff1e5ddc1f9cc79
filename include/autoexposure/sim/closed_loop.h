/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/sim/frame_renderer.h"

namespace autoexposure::sim {

/**
 * A GRAY8 simulated camera for closed loops without GStreamer: a
 * FrameRenderer with a fixed noise seed rendering into its own buffer, frame
 * n opening its shutter at n / 30 s.
 */
class SimulatedCamera
{
public:
	SimulatedCamera(std::shared_ptr<const SceneSource> scene, int width, int height,
			std::uint32_t seed);

	/** Frame @p index taken with @p settings; valid until the next take(). */
	const ImageView &take(std::uint64_t index, const ExposureSettings &settings);

	/** For scenarios that script illumination or motion. */
	FrameRenderer &renderer() { return renderer_; }

private:
	FrameRenderer renderer_;
	int width_;
	int height_;
	std::vector<std::uint8_t> pixels_;
	ImageView view_;
};

/**
 * What the oracle looks for in a controller's metric: the largest value
 * (the gradient-domain methods) or the value closest to a target (the mean
 * brightness of `mean`).
 */
struct MetricGoal {
	enum class Kind { Maximum, Target };
	Kind kind = Kind::Maximum;
	double target = 0.0;

	/** Larger is better. */
	double score(double metric) const;
};

/** The goal of @p controller's reported metric. */
MetricGoal metric_goal(const Controller &controller);

/**
 * The oracle's search: a log sweep of the shutter at each gain, then a finer
 * look around the best shutter at the best gain (±one coarse step).
 */
struct OracleSweep {
	int steps = 48;
	double min_us = 10.0;
	double max_us = 1.0e6;
	int refine_steps = 16;
	std::vector<double> gains_db{0.0};
};

struct Oracle {
	ExposureSettings settings;
	double metric = 0.0;
};

/** The metric a fresh controller of @p algorithm reports for one frame. */
double controller_metric(Algorithm algorithm, const ExposureLimits &limits,
			 const ImageView &image, const ExposureSettings &taken_with);

/**
 * The setting of frame @p frame (rendered with the same noise at every
 * setting) whose metric, as a fresh controller of @p algorithm reports it,
 * best meets the metric's goal. Settings carry focus 0.5. A scene of real
 * captures (an exposure stack in nearest mode) is searched over exactly the
 * settings it has images of, not by the sweep.
 * With @p probes, every setting tried and its metric, in the order tried
 * (the metric-against-exposure curve of a report).
 */
Oracle find_oracle(SimulatedCamera &camera, Algorithm algorithm, const ExposureLimits &limits,
		   const OracleSweep &sweep, std::uint64_t frame = 0,
		   std::vector<Oracle> *probes = nullptr);

struct LoopOptions {
	unsigned control_delay = 3; /**< frames until a request takes effect */
	int frames = 60;
	ExposureLimits limits;      /**< given to the controller */
	/** Detections handed to the controller with every frame (nullptr: none);
	 * an observer may update them, as a downstream detector would. */
	const TargetList *targets = nullptr;
};

/** One frame of a closed-loop run. */
struct LoopFrame {
	ExposureSettings taken_with;
	ControllerOutput output;
	double mean = 0.0;       /**< full-frame metered mean, 0..1 */
	double process_us = 0.0;     /**< wall time of Controller::process() */
	double process_cpu_us = 0.0; /**< its CPU time on this thread (not preempted time) */
};

/** Sees every frame of a run while its image is valid (feature counts, traces). */
using FrameObserver = std::function<void(const FrameContext &, const ControllerOutput &)>;

/**
 * Runs @p controller on @p camera from @p start: frame n is taken with the
 * settings requested control_delay frames earlier (DelayedSettings), metered
 * full frame and processed. Configures the controller first.
 */
std::vector<LoopFrame> run_closed_loop(SimulatedCamera &camera, Controller &controller,
				       const ExposureSettings &start, const LoopOptions &options,
				       const FrameObserver &observe = {});

/** When a run counts as converged: metric / oracle within [min_ratio, max_ratio]. */
struct ConvergenceCriterion {
	double min_ratio = 0.95;
	double max_ratio = std::numeric_limits<double>::infinity();
	int final_frames = 10; /**< the window of final_ratio and the settled exposure */

	/** Two-sided (±tolerance) for a Target goal, at least 1 − tolerance for a Maximum. */
	static ConvergenceCriterion for_goal(const MetricGoal &goal, double tolerance = 0.05);
};

struct Convergence {
	int converged = -1;          /**< first frame from which the ratio stays in the band; −1 never */
	double final_ratio = 0.0;    /**< mean metric / oracle over the final frames */
	double oscillation = 0.0;    /**< (max − min) metric from converged on, / oracle */
	double exposure_spread = 0.0; /**< max / min exposure value from converged on */
	/** Stops the exposure value went past its settled value (geometric mean of the
	 * final frames) in the direction it moved from the start; 0 when it never did. */
	double overshoot_ev = 0.0;
};

Convergence measure_convergence(const std::vector<LoopFrame> &frames, double oracle_metric,
				const ConvergenceCriterion &criterion);

} /* namespace autoexposure::sim */
