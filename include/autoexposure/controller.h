/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "autoexposure/camera_response.h"
#include "autoexposure/exposure_settings.h"
#include "autoexposure/image_view.h"
#include "autoexposure/metering.h"
#include "autoexposure/parameters.h"
#include "autoexposure/target_quad.h"

namespace autoexposure {

enum class ControllerState { Searching, Converged, Locked, Probing };
const char *controller_state_name(ControllerState state);

/**
 * Frames a request is waited for at most: the element's longest control
 * delay. A request older than this that never came is given up.
 */
constexpr std::uint64_t kMaxInFlightFrames = 16;

/** Everything a controller may look at for one frame. */
struct FrameContext {
	std::uint64_t frame = 0;          /**< counts up from 0 since start */
	const ImageView *image = nullptr; /**< the frame's luma source */
	ExposureSettings taken_with;      /**< what this frame was really taken with */
	const MeteringSpec *metering = nullptr;
	MeteringResult meter;             /**< metering of @ref image under @ref metering */
	const TargetList *targets = nullptr; /**< detections still fresh; nullptr or empty: none */
};

struct ControllerOutput {
	bool has_request = false;   /**< false: leave the camera as it is */
	ExposureSettings request;   /**< within the limits given to configure() */
	double metric = 0.0;        /**< the value the algorithm optimises */
	ControllerState state = ControllerState::Searching;
	/**
	 * The frame just processed was taken at a probe setting (one a search
	 * tried, not the controller's current best estimate): consumers may
	 * skip it. Counted per decision by the benchmarks.
	 */
	bool probe = false;
	/** Share of probe frames over the probe budget's window (0 for methods that never probe). */
	double probe_share = 0.0;
};

/**
 * An exposure algorithm. It sees each frame paired with the settings the
 * frame was taken with and answers with the settings to ask for next. It
 * never sees GStreamer types; the element does the pairing and actuation.
 */
class Controller
{
public:
	virtual ~Controller() = default;

	virtual const char *name() const = 0;

	/** Called before the first frame and whenever limits change; resets the search. */
	virtual void configure(const ExposureLimits &limits, const ExposureSettings &start) = 0;

	virtual ControllerOutput process(const FrameContext &frame) = 0;

	/** Mean brightness wanted, fraction 0..1 of the output range (mean-based methods). */
	virtual void set_target(double target) { (void)target; }

	/** The camera's inverse response, for methods that differentiate through it. */
	virtual void set_response(const CameraResponse &response) { (void)response; }

	/**
	 * The largest share of frames, 0..1, a search may spend on probes over a
	 * sliding window (methods that probe: particle-filter, sweep); 1: no limit.
	 */
	virtual void set_probe_budget(double share) { (void)share; }

	ParameterTable &parameters() { return parameters_; }
	const ParameterTable &parameters() const { return parameters_; }

protected:
	ParameterTable parameters_;
};

/**
 * The part of @p frame's image the gradient-domain metrics look at: with
 * detected targets, the bounds of all of them scaled by @p enlarge about
 * their centre (at least @p min_pixels on each side); without, the whole
 * image. Their metric is then the target region's (issue 4).
 */
ImageView metric_region(const FrameContext &frame, double enlarge = 1.5, int min_pixels = 32);

/** The algorithm names, as the element's `algorithm` enum spells them. */
enum class Algorithm {
	Mean,
	DetectionFocus,
	GammaLinear,
	GammaNonlinear,
	GradientAscent,
	NoiseAware,
	ParticleFilter,
	Sweep,
	Off,
};

const char *algorithm_name(Algorithm algorithm);

/**
 * A new controller for @p algorithm, or nullptr with a reason in *error when
 * it is not implemented (or is `off`, which needs none).
 */
std::unique_ptr<Controller> create_controller(Algorithm algorithm, std::string *error);

} /* namespace autoexposure */
