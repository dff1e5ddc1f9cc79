/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>

namespace autoexposure {

/** |g_x|, |g_y| ≤ 4 for the 3×3 Sobel kernels on a [0,1] image: 4√2 bounds the magnitude. */
constexpr double kSobelMagnitudeBound = 5.656854249492380;

/**
 * The normalised histogram of the Sobel gradient magnitude
 * √(g_x² + g_y²) of @p luma01 (CV_32F in [0,1], any source bit depth:
 * make_working_image() scales by the real maximum, so 8- and 16-bit frames
 * land on the same scale). Bin k of @p bins holds magnitudes in
 * [k, k+1) · @p full_scale / bins; @p full_scale and above go to the last
 * bin. The default full scale is the magnitude's bound, so nothing is
 * clipped. Borders reflect without repeating the edge pixel
 * (OpenCV's default), so an edge-free border adds no gradient. Sums to 1; empty when @p luma01 is empty, not CV_32FC1,
 * @p bins < 1 or @p full_scale ≤ 0.
 */
std::vector<double> sobel_gradient_histogram(const cv::Mat &luma01, int bins = 256,
					     double full_scale = kSobelMagnitudeBound);
/** The same into @p histogram, whose memory is kept (no allocation once it has grown). */
void sobel_gradient_histogram(const cv::Mat &luma01, int bins, double full_scale,
			      std::vector<double> *histogram);

/**
 * Shannon entropy in bits, h = Σ p_k log2(1/p_k) over @p histogram
 * (Nguyen & Jeon eq. 2–3); empty bins add nothing.
 */
double histogram_entropy(const std::vector<double> &histogram);

/**
 * The entropy of the Sobel gradient (Nguyen & Jeon §II, eq. 1–3): the
 * entropy of sobel_gradient_histogram(@p luma01, @p bins, @p full_scale).
 * 0 for a flat image; log2(bins) at most. Higher means more distinct edge
 * strengths: sharper focus and better contrast. Resolution-independent
 * (a histogram of shares); run it on the working image.
 */
double sobel_gradient_entropy(const cv::Mat &luma01, int bins = 256,
			      double full_scale = kSobelMagnitudeBound);

/**
 * Bhattacharyya coefficient γ[p, q] = Σ_u √(p_u q_u) of two normalised
 * histograms (Nguyen & Jeon eq. 7): 1 for identical ones, 0 for disjoint
 * ones. 0 when the sizes differ or either is empty.
 */
double bhattacharyya_coefficient(const std::vector<double> &p, const std::vector<double> &q);

} /* namespace autoexposure */
