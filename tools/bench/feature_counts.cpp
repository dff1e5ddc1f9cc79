/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "feature_counts.h"

#include <vector>

#include <opencv2/imgproc.hpp>

namespace autoexposure::bench {

FeatureCounter::FeatureCounter()
	: fast_(cv::FastFeatureDetector::create(kFastThreshold, true,
						cv::FastFeatureDetector::TYPE_9_16)),
	  sift_(cv::SIFT::create())
{
}

FeatureCounts FeatureCounter::count(const ImageView &image) const
{
	FeatureCounts c;
	if (image.format != PixelFormat::Gray8 || !image.valid())
		return c;
	/* A header over the frame's memory: detectors only read it. */
	const cv::Mat gray(image.height, image.width, CV_8UC1, const_cast<std::uint8_t *>(image.data),
			   static_cast<std::size_t>(image.stride_bytes));

	std::vector<cv::KeyPoint> keypoints;
	fast_->detect(gray, keypoints);
	c.fast = static_cast<double>(keypoints.size());

	std::vector<cv::Point2f> corners;
	cv::goodFeaturesToTrack(gray, corners, 0, kShiTomasiQuality, kShiTomasiMinDistancePx,
				cv::noArray(), kShiTomasiBlockSize, false);
	c.shi_tomasi = static_cast<double>(corners.size());

	keypoints.clear();
	sift_->detect(gray, keypoints);
	c.sift = static_cast<double>(keypoints.size());
	return c;
}

} /* namespace autoexposure::bench */
