/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <memory>
#include <string>

#include "autoexposure/sim/scene_source.h"

namespace autoexposure::sim {

/** Luminance the scene's median is scaled to on load: photographic mid grey. */
constexpr double kMidGreyRadiance = 0.18;

/**
 * A scene from a radiance photograph, as one daylight layer. Loading cleans
 * the data (negatives → 0, NaN → 0, +Inf → the largest finite value) and
 * scales it so the median luminance is kMidGreyRadiance (the log-mean when
 * the median is 0, as in a star field), because file radiance is relative.
 */
class RadianceFileScene : public SceneSource
{
public:
	/** nullptr and *error (naming the file) when it is missing or unreadable. */
	static std::unique_ptr<RadianceFileScene> load(const std::string &path,
						       std::string *error);

	/**
	 * Gives the scene a depth: @p spec is a distance in metres (> 0) for the
	 * whole scene, or the path of a depth image of the radiance file's size:
	 * floating point in metres (+Inf: far away), or 16-bit in millimetres.
	 * False and *error (saying what is wrong) otherwise; the depth is then
	 * unchanged.
	 */
	bool set_depth(const std::string &spec, std::string *error);

	std::string description() const override;
	SceneLayers render(int width, int height) const override;
	/** Empty until set_depth(). */
	cv::Mat depth(int width, int height) const override;

	/** The cleaned, normalised radiance at its own resolution (CV_32FC3). */
	const cv::Mat &radiance() const { return bgr_; }
	/** The factor loading multiplied the file's values by. */
	double normalisation() const { return normalisation_; }

private:
	RadianceFileScene(std::string path, cv::Mat bgr, double normalisation);

	std::string path_;
	cv::Mat bgr_;
	double normalisation_;
	double depth_m_ = 0.0; /**< > 0: one depth for the whole scene */
	cv::Mat dioptres_;     /**< or 1/depth per pixel of bgr_, CV_32FC1 */
};

/**
 * The centred crop of @p src with the aspect of @p width:@p height, resampled
 * to that size (area averaging when shrinking, bilinear when enlarging).
 */
cv::Mat resample_cover(const cv::Mat &src, int width, int height);

} /* namespace autoexposure::sim */
