/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/features2d.hpp>

#include "autoexposure/image_view.h"

namespace autoexposure::bench {

/** Features found in one frame (or the mean over several). */
struct FeatureCounts {
	double fast = 0.0;
	double shi_tomasi = 0.0;
	double sift = 0.0;
};

/**
 * The three detectors of the thesis' Table 4.2 on a GRAY8 frame, with
 * OpenCV's defaults where it has them:
 *  - FAST: cv::FastFeatureDetector, threshold 10, non-maximum suppression,
 *    9-of-16 segment test;
 *  - Shi-Tomasi: cv::goodFeaturesToTrack, no corner limit, quality level
 *    0.01 (of the frame's strongest corner), minimum distance 5 px, 3×3
 *    block, min-eigenvalue score;
 *  - SIFT: cv::SIFT, no feature limit, 3 layers per octave, contrast
 *    threshold 0.04, edge threshold 10, σ 1.6.
 */
class FeatureCounter
{
public:
	static constexpr int kFastThreshold = 10;
	static constexpr double kShiTomasiQuality = 0.01;
	static constexpr double kShiTomasiMinDistancePx = 5.0;
	static constexpr int kShiTomasiBlockSize = 3;

	FeatureCounter();

	/** Counts on @p image, which must be GRAY8. */
	FeatureCounts count(const ImageView &image) const;

private:
	cv::Ptr<cv::FastFeatureDetector> fast_;
	cv::Ptr<cv::SIFT> sift_;
};

} /* namespace autoexposure::bench */
