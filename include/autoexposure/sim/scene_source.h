/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/exposure_settings.h"
#include "autoexposure/sim/scene_lines.h"

namespace autoexposure::sim {

/**
 * Light from one source of the scene (daylight, a lamp). The camera sees the
 * sum of all layers, each scaled by its IlluminationScript factor.
 */
struct SceneLayer {
	std::string name; /**< kLayerDaylight, kLayerLamp, … */
	cv::Mat bgr;      /**< CV_32FC3 radiance, relative units (mid grey ≈ 0.18) */
};

using SceneLayers = std::vector<SceneLayer>;

struct StackImage;

/** How an exposure stack (scene "stack:DIR") becomes frames. */
enum class StackMode {
	Nearest, /**< the real image closest to the requested setting, no camera model */
	Merge,   /**< a radiance map merged from the stack, through the camera model */
};

const char *stack_mode_name(StackMode mode);

/** What SceneSource::open needs beyond the spec. */
struct SceneOptions {
	StackMode stack_mode = StackMode::Nearest;
	/** Merge mode's inverse response: "" recovers it from each stack, else as CameraResponse::open. */
	std::string stack_response;
	/**
	 * Radiance files only: "" (no depth: the scene is at kDefaultDepthM),
	 * a distance in metres for the whole scene, or the path of a depth
	 * image of the file's size (float values in metres, 16-bit in mm).
	 */
	std::string depth;
};

/** Where the radiance of a simulated view comes from. */
class SceneSource
{
public:
	virtual ~SceneSource() = default;

	/**
	 * Opens @p spec: "builtin:NAME", "" (builtin:default), "stack:DIR",
	 * "stack-seq:DIR" (exposure stacks, see StackScene) or the path of a
	 * radiance file (.exr, .hdr, .pfm). nullptr and *error on failure.
	 */
	static std::unique_ptr<SceneSource> open(const std::string &spec, std::string *error,
						 const SceneOptions &options = SceneOptions());

	/** What the scene is, for logs. */
	virtual std::string description() const = 0;

	/**
	 * The layers viewed at exactly @p width × @p height pixels. A view of a
	 * different aspect than the source is cropped about the centre, never
	 * stretched.
	 */
	virtual SceneLayers render(int width, int height) const = 0;

	/**
	 * Distance from the camera in metres (CV_32FC1, +Inf allowed) of each
	 * pixel of render(@p width, @p height), or an empty Mat: no depth
	 * information, the whole view is at kDefaultDepthM (defocus_blur.h).
	 */
	virtual cv::Mat depth(int /* width */, int /* height */) const { return cv::Mat(); }

	/**
	 * The straight edges of render(@p width, @p height) in its pixels
	 * (scene_lines.h), for line-detection ground truth; none by default.
	 */
	virtual LineSegments lines(int /* width */, int /* height */) const { return {}; }

	/* Scenes that change over time or replay real captures (exposure stacks). */

	/** The instant frame @p frame shows; still scenes have only instant 0. */
	virtual std::size_t instant(std::uint64_t /* frame */) const { return 0; }
	/** render() of @p instant. */
	virtual SceneLayers render_instant(std::size_t /* instant */, int width, int height) const
	{
		return render(width, height);
	}
	/**
	 * A real image to return for frame @p frame taken with @p settings
	 * instead of rendering through the camera model, or nullptr (the
	 * default: every rendered scene).
	 */
	virtual const StackImage *capture(std::uint64_t /* frame */,
					  const ExposureSettings & /* settings */) const
	{
		return nullptr;
	}
	/** The settings capture() has real images of at @p frame (none: rendered). */
	virtual std::vector<ExposureSettings> captured_settings(std::uint64_t /* frame */) const
	{
		return {};
	}
};

} /* namespace autoexposure::sim */
