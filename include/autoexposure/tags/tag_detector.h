/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "autoexposure/target_quad.h"

namespace autoexposure::tags {

/** One tag the detector found, corners in pixels of the image it saw. */
struct TagDetection {
	int id = -1;
	int hamming = 0;
	double decision_margin = 0.0;
	double corners[8] = {}; /**< x1 y1 … x4 y4, AprilTag's order (counter-clockwise) */

	/** Area of the quadrilateral, px² (the thesis' smallest-detected-tag measure). */
	double area_px2() const;
	/** As a controller's target: corners in fractions of a @p width × @p height frame,
	 * confidence m / (1 + m) of the decision margin m, as the apriltag element sends. */
	TargetQuad to_target(int width, int height) const;
};

struct TagDetectorOptions {
	std::string family = "tag36h11";
	double decimate = 1.0;    /**< quad_decimate: 1, 1.5 or a whole number (others give wrong corners) */
	double blur = 0.0;        /**< quad_sigma */
	int threads = 1;
	bool refine_edges = true;
	int max_hamming = 2;      /**< bits corrected; the family's limit applies */
	double min_margin = 0.0;  /**< detections with a lower decision margin are dropped */
};

/**
 * The AprilTag 3 detector on 8-bit grey images, for benchmarks and the
 * simulator's closed loops. Not thread-safe: one per thread.
 */
class TagDetector
{
public:
	/** nullptr and *error for an unknown family. */
	static std::unique_ptr<TagDetector> create(const TagDetectorOptions &options,
						   std::string *error);
	~TagDetector();

	/** Detects in @p gray (CV_8UC1, any stride). */
	std::vector<TagDetection> detect(const cv::Mat &gray);

private:
	TagDetector() = default;
	struct Impl;
	std::unique_ptr<Impl> impl_;
	TagDetectorOptions options_;
};

} /* namespace autoexposure::tags */
