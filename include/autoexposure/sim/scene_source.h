/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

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

/** Where the radiance of a simulated view comes from. */
class SceneSource
{
public:
	virtual ~SceneSource() = default;

	/**
	 * Opens @p spec: "builtin:NAME", "" (builtin:default) or the path of a
	 * radiance file (.exr, .hdr, .pfm). nullptr and *error on failure.
	 */
	static std::unique_ptr<SceneSource> open(const std::string &spec,
						 std::string *error);

	/** What the scene is, for logs. */
	virtual std::string description() const = 0;

	/**
	 * The layers viewed at exactly @p width × @p height pixels. A view of a
	 * different aspect than the source is cropped about the centre, never
	 * stretched.
	 */
	virtual SceneLayers render(int width, int height) const = 0;
};

} /* namespace autoexposure::sim */
