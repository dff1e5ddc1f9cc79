/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>

namespace autoexposure::sim {

/** Rec. 709 luminance (0.2126 R + 0.7152 G + 0.0722 B) of a CV_32FC3 BGR image; CV_32F. */
cv::Mat luminance_rec709(const cv::Mat &bgr);

/** The @p percent (0..100) percentile of a CV_32F image's values. */
double percentile(const cv::Mat &values, double percent);

/**
 * log2(p_high / p_low) of the luminance percentiles: the scene's dynamic
 * range in stops, ignoring the extreme 1 % tails by default.
 */
double dynamic_range_stops(const cv::Mat &luminance, double low_percent = 1.0,
			   double high_percent = 99.0);

} /* namespace autoexposure::sim */
