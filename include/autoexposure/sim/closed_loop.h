/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "autoexposure/controller.h"
#include "autoexposure/exposure_loop.h"
#include "autoexposure/sim/frame_renderer.h"

namespace autoexposure::sim {

/** CPU time of the calling thread, µs: on a shared machine, unlike wall
 * time, it leaves out the time the thread was preempted. */
double thread_cpu_us();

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

	/**
	 * Frame @p index taken with @p settings (focus included); valid until
	 * the next take(). The index is the scene instant: scripts, motion and
	 * noise follow it.
	 */
	const ImageView &take(std::uint64_t index, const ExposureSettings &settings);
	/** The index of the frame take() rendered last (what a ground truth is looked up by). */
	std::uint64_t shown_frame() const { return shown_frame_; }

	/** For scenarios that script illumination or motion. */
	FrameRenderer &renderer() { return renderer_; }

private:
	FrameRenderer renderer_;
	int width_;
	int height_;
	std::vector<std::uint8_t> pixels_;
	ImageView view_;
	std::uint64_t shown_frame_ = 0;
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
	/**
	 * Each setting's metric is the mean over this many frames from the
	 * sweep's frame on (as many sensor-noise draws of a still scene), so
	 * that the best is not a lucky draw (mean_metric()).
	 */
	int noise_frames = 1;
};

struct Oracle {
	ExposureSettings settings;
	double metric = 0.0;
};

/** The metric a fresh controller of @p algorithm reports for one frame,
 * metered by @p metering (nullptr: the full frame). */
double controller_metric(Algorithm algorithm, const ExposureLimits &limits,
			 const ImageView &image, const ExposureSettings &taken_with,
			 const MeteringSpec *metering = nullptr);

/**
 * The mean of controller_metric() over frames @p first_frame ..
 * @p first_frame + @p frames − 1, all taken with @p settings: on a still
 * scene, the metric a setting gets on average over the sensor's noise.
 */
double mean_metric(SimulatedCamera &camera, Algorithm algorithm, const ExposureLimits &limits,
		   const ExposureSettings &settings, std::uint64_t first_frame, int frames);

/**
 * The setting of frame @p frame (rendered with the same noise at every
 * setting) whose metric, as a fresh controller of @p algorithm reports it,
 * best meets the metric's goal. Settings carry focus 0.5. A scene of real
 * captures (an exposure stack in nearest mode) is searched over exactly the
 * settings it has images of, not by the sweep.
 * Each setting is scored by mean_metric() over OracleSweep::noise_frames
 * frames from @p frame on (one: frame @p frame alone).
 * With @p probes, every setting tried and its metric, in the order tried
 * (the metric-against-exposure curve of a report).
 */
Oracle find_oracle(SimulatedCamera &camera, Algorithm algorithm, const ExposureLimits &limits,
		   const OracleSweep &sweep, std::uint64_t frame = 0,
		   std::vector<Oracle> *probes = nullptr);

/** What moves a run's scene on to its next instant. */
enum class SceneClock {
	/** Every frame: a live camera, probe frames take scene time. */
	Frames,
	/**
	 * Every frame that is not a probe (ControllerOutput::probe): the scene
	 * holds still while a controller probes, as each of paper 000's test
	 * images was one instant at which a scan took all its frames. A run
	 * then has LoopOptions::frames frames that are not probes, however
	 * many probes they cost. It favours methods that probe much: their
	 * estimate is never stale.
	 */
	OutputFrames,
};

struct LoopOptions {
	unsigned control_delay = 3; /**< the camera's: frames until a request takes effect */
	/**
	 * The camera reports each frame's settings (hdrsimsrc's frame-settings
	 * meta); false: it does not (aravissrc, v4l2src), and the loop pairs
	 * frames by loop_delay or the delay it measures.
	 */
	bool report_settings = true;
	unsigned loop_delay = 0; /**< the loop's control-delay; 0: measure it */
	double delay_jitter = 0.0; /**< the camera's chance to take a setting one frame late */
	double write_drop = 0.0;   /**< the camera's chance to ignore a write */
	std::uint32_t latency_seed = 1; /**< for those draws */
	/** Frames in the run; with SceneClock::OutputFrames, frames that are not probes. */
	int frames = 60;
	SceneClock scene_clock = SceneClock::Frames;
	/** SceneClock::OutputFrames: the run stops after this many frames in all
	 * (a controller that never stops probing); 0: 1000 × frames. */
	int max_frames = 0;
	ExposureLimits limits;      /**< given to the controller */
	/** Detections handed to the controller with every frame (nullptr: none);
	 * an observer may update them, as a downstream detector would. */
	const TargetList *targets = nullptr;
};

/** One frame of a closed-loop run. */
struct LoopFrame {
	std::uint64_t scene_frame = 0; /**< the scene instant it shows (SceneClock) */
	ExposureSettings taken_with;     /**< what the camera really took it with */
	ExposureSettings paired_with;    /**< what the loop paired it with */
	ControllerOutput output;         /**< output.probe: the frame was a probe */
	bool judged = false;             /**< the controller saw it (ExposureLoop) */
	unsigned control_delay = 0;      /**< the loop's, in use */
	DelaySource delay_source = DelaySource::Meta;
	double mean = 0.0;       /**< full-frame metered mean, 0..1 */
	double process_us = 0.0;     /**< wall time of ExposureLoop::process() (metering, pairing, the controller) */
	double process_cpu_us = 0.0; /**< its CPU time on this thread (not preempted time) */
	std::string warning;         /**< the loop's, if any */
};

/** Sees every frame of a run while its image is valid (feature counts, traces);
 * FrameContext::frame counts frames, SimulatedCamera::shown_frame() is the scene instant. */
using FrameObserver = std::function<void(const FrameContext &, const ControllerOutput &)>;

/**
 * Runs @p controller on @p camera from @p start through the loop users run
 * (ExposureLoop): frame n is taken with the settings requested
 * control_delay frames earlier (or one later, or never: SettingLatency with
 * delay_jitter and write_drop), focus included, at the scene instant
 * options.scene_clock gives, and handed to the loop (with its settings when
 * options.report_settings), which meters it full frame, pairs it and runs
 * the controller. The loop configures the controller first.
 */
std::vector<LoopFrame> run_closed_loop(SimulatedCamera &camera, Controller &controller,
				       const ExposureSettings &start, const LoopOptions &options,
				       const FrameObserver &observe = {});

/**
 * One decision of a controller, a new estimate of its settings. A
 * controller that never probes decides on every frame. One that probes
 * (the sweep, the particle filter) decides once per probe round: a run of
 * consecutive probe frames and the frames after it that are not probes (at
 * the round's estimate), up to the next round; the frames before the first
 * round (waiting for its first probe) belong to it. For the sweep a decision is
 * the whole scan; for the particle filter its initial scan is the first,
 * then each round of its particles' distinct settings.
 */
struct Decision {
	int first_frame = 0;  /**< index into the run's frames */
	int frames = 0;       /**< frames it spans */
	int probe_frames = 0; /**< of which probes */
	double cpu_us = 0.0;  /**< process() CPU time summed over its frames */
};

/** The decisions of a run, in order (see Decision). */
std::vector<Decision> split_decisions(const std::vector<LoopFrame> &frames);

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
