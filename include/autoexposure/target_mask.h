/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "autoexposure/metering.h"
#include "autoexposure/target_quad.h"

namespace autoexposure {

/** How a target mask D is drawn (thesis §3.3: enlarged, then Gaussian blurred). */
struct TargetMaskShape {
	double enlarge = 1.2; /**< each quad scaled about its centre by this factor */
	double blur = 0.1;    /**< Gaussian σ as a fraction of the enlarged quad's mean side */
};

/**
 * D(i) on a @p width × @p height grid (CV_32FC1, 0..1): the enlarged quads
 * filled with 1, blurred, the maximum taken where they overlap. Quads
 * partly outside the grid are clipped; returns false (mask all zero) when
 * none covers any of it. @p support, when given, receives a rectangle
 * outside which the mask is zero.
 */
bool draw_target_mask(const TargetList &targets, const TargetMaskShape &shape, int width,
		      int height, cv::Mat *mask, cv::Rect *support = nullptr);

/**
 * E = Σ D(i)·I(i) / Σ D(i) (thesis eqs. 3.30–3.32) over a @p luma image
 * (CV_32FC1, 0..1) and a mask of the same size; weight = Σ D, and the
 * D-weighted shares of clipped (≥ 0.98) and dark (≤ 0.02) samples.
 */
MeteringResult meter_with_mask(const cv::Mat &luma, const cv::Mat &mask);
/** The same, summing only inside @p support (where the mask is non-zero). */
MeteringResult meter_with_mask(const cv::Mat &luma, const cv::Mat &mask, const cv::Rect &support);

} /* namespace autoexposure */
