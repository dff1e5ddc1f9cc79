/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "autoexposure/controller.h"
#include "autoexposure/cycle_detector.h"
#include "autoexposure/delay_estimator.h"
#include "autoexposure/delayed_settings.h"

namespace autoexposure {

/** Where the control delay in use comes from. */
enum class DelaySource {
	Meta,       /**< the frames carry their own settings: no delay needed */
	Configured, /**< the user's control-delay */
	Measured,   /**< measured from the frames' response to the loop's requests */
};
const char *delay_source_name(DelaySource source);

/**
 * The limits in force: @p user ∩ @p camera (when @p camera is given; the
 * camera's alone, with a reason in *warning, when they do not overlap),
 * the shutter no longer than @p frame_period_us (0: no bound).
 */
ExposureLimits limits_in_force(const ExposureLimits &user, const ExposureLimits *camera,
			       double frame_period_us, std::string *warning);

/** One frame as the loop gets it. */
struct LoopInput {
	const ImageView *image = nullptr; /**< nullptr or invalid: not metered, the controller does not run */
	const MeteringSpec *metering = nullptr;
	/** The frame's own record of its settings (a FROM_SOURCE meta), or nullptr. */
	const ExposureSettings *reported = nullptr;
	const TargetList *targets = nullptr;
};

/** What the loop made of one frame. */
struct LoopStep {
	std::uint64_t frame = 0;
	ExposureSettings taken_with; /**< what the frame was taken with, as far as the loop knows */
	MeteringResult meter;
	/**
	 * The controller's answer; output.has_request: output.request is within
	 * limits() and is to be written to the camera. Frames the controller
	 * did not see (ran false) carry its last state and metric, no request.
	 */
	ControllerOutput output;
	bool ran = false;
	/** The frames report their settings and none took the last request
	 * within its delay and a margin: output.request is that request, to be
	 * written again although it has not changed (a write the camera lost). */
	bool rewrite = false;
	unsigned control_delay = 0; /**< frames, as in use (0: not measured yet) */
	DelaySource delay_source = DelaySource::Measured;
	/** Set once when something the user should hear of happened (a limit
	 * cycle, a controller failure); empty otherwise. */
	std::string warning;
};

/**
 * The control loop every user of a controller runs (the element, the
 * simulator's closed loops, the benchmarks): pairs each frame with the
 * settings it was taken with, runs the controller only on frames whose
 * setting is known, keeps the requests, and finds the control delay when
 * the camera does not report its settings.
 *
 * Pairing, in order: a frame's own record wins. Otherwise, with a delay in
 * use, a request issued after frame n is in effect from n + delay
 * (DelayedSettings), and the frame must show the step that delay says lands
 * on it (else it is taken as late and not judged). Without a delay yet, the
 * loop waits for each request to show in the frames' brightness before the
 * controller sees another frame, and so measures the delay: one clear
 * measurement, two that agree, or one equal to the configured delay make it
 * the delay in use. It keeps checking: missed steps, a lag that fits
 * clearly better (DelayEstimator) or a limit cycle (CycleDetector, with a
 * warning) send it back to measuring. docs/elements.md (Frame pairing) has
 * the numbers.
 */
class ExposureLoop
{
public:
	/** The longest delay the loop measures; a configured one may be longer. */
	static constexpr unsigned kMaxMeasured = DelayEstimator::kMaxLag;
	static constexpr unsigned kMaxConfigured = 16;

	/** @p control_delay_frames 0: measure it. */
	explicit ExposureLoop(unsigned control_delay_frames = 0);

	/** The controller to run (not owned; nullptr: meter only). */
	void set_controller(Controller *controller) { controller_ = controller; }
	Controller *controller() const { return controller_; }

	/** 0: measure; 1..kMaxConfigured: use it. Keeps the request history. */
	void set_control_delay(unsigned frames);
	unsigned configured_delay() const { return configured_; }

	void set_limits(const ExposureLimits &limits) { limits_ = limits; }
	const ExposureLimits &limits() const { return limits_; }

	/**
	 * Starts the controller (configure()) from @p start clamped to limits(),
	 * from the next frame on; returns the start to write to the camera. With
	 * @p camera_is_there the camera already has it (read back from it), so
	 * no frame has to show the change.
	 */
	ExposureSettings start(const ExposureSettings &start, bool camera_is_there);
	/** Restarts the controller's search with the current limits from @p at. */
	void reconfigure(const ExposureSettings &at);
	/** Only meters from the next frame on, until start(). */
	void stop() { started_ = false; }
	bool started() const { return started_; }

	/** A setting written by someone else (the application), after the last frame. */
	void command(const ExposureSettings &settings);

	/** Meters, pairs and runs the controller on the next frame. */
	LoopStep process(const LoopInput &input);

	/** Frames processed so far (the next frame's number). */
	std::uint64_t frames() const { return frame_; }
	/** The delay in use: 0 until one is known. */
	unsigned control_delay() const;
	/** Meta while frames report their settings; Configured while the
	 * delay in use is the configured one (measured to be, or not yet
	 * contradicted); else Measured. */
	DelaySource delay_source() const;

private:
	void request(std::uint64_t after_frame, const ExposureSettings &settings,
		     const FrameBrightness &now);
	void remeasure();
	/** True when the last steps the delay in use says landed did not show. */
	bool misses_steps(std::uint64_t n, const FrameBrightness &b);
	ExposureSettings pair(std::uint64_t n, const FrameBrightness &b, bool *settled);
	/** Records a request for telling, from reported settings, how long it took to show. */
	void remember_sent(const ExposureSettings &settings, std::uint64_t after_frame);

	Controller *controller_ = nullptr;
	unsigned configured_ = 0;
	ExposureLimits limits_;
	bool started_ = false;
	std::uint64_t frame_ = 0;

	DelayedSettings history_;
	DelayEstimator estimator_;
	CycleDetector cycles_;
	bool warned_cycle_ = false;

	/* Waiting mode: the request not yet seen in a frame. */
	bool waiting_ = true;
	bool pending_ = false;
	ExposureSettings pending_settings_;
	std::uint64_t pending_after_ = 0;
	FrameBrightness pending_before_; /* the frame before it could show */
	bool landed_step_unknown_ = false; /* the camera's setting before it is not known */
	ExposureSettings landed_;        /* the newest setting seen in a frame */
	unsigned measured_ = 0;          /* the last measurement, 0: none */
	int agreeing_ = 0;               /* measurements in a row equal to measured_ */
	bool disagreed_ = false;         /* two measurements since remeasure() differed */
	unsigned late_frames_ = 0;       /* frames the step due has not shown */
	bool late_seen_ = false;         /* a step showed a frame after it was due */
	bool suspect_ = false;           /* steps were missed under a delay in use */
	bool varying_ = false;           /* then measured to vary: wait for every request */
	double noise_log_mean_ = 0.003;  /* frame-to-frame change of ln mean at rest */
	std::uint64_t quiet_until_ = 0;  /* after a change of delay: no frame is known before it */
	unsigned checks_ = 0;            /* last steps checked, newest in bit 0: 1 = not seen */
	FrameBrightness previous_;

	bool reported_ = false;         /* the last frame reported its settings */
	ExposureSettings last_request_; /* the newest request */

	/* With frames that report their settings: the recent requests, to tell
	 * how long each took to show (the delay reported). */
	struct Sent {
		ExposureSettings settings;
		std::uint64_t after = 0;
		bool seen = true;
		unsigned rewrites = 0;
	};
	/** The newest request, unseen past its delay: written again (up to kRewrites times). */
	bool rewrite_due(std::uint64_t n);
	std::array<Sent, kMaxMeasured + 2> sent_{};
	std::size_t next_sent_ = 0;
	unsigned meta_delay_ = 0;

	ControllerOutput last_output_;
};

} /* namespace autoexposure */
