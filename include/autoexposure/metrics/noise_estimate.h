/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>

namespace autoexposure {

struct NoiseEstimateParams {
	/** p: homogeneous pixels have a gradient ≤ this percentile of the unsaturated ones */
	double homogeneous_percentile = 0.1;
	double low = 15.0 / 255.0;           /**< τ_l: darker pixels are left out */
	double high = 240.0 / 255.0;         /**< τ_h: brighter pixels are left out */
};

/**
 * Immerkær's noise σ (1996) over homogeneous, unsaturated pixels (Shin 2019,
 * thesis eq. 3.24): σ = √(π/2) · Σ_{H∘U} |I ∗ M| / (6 N_S), with
 * M = [[1,−2,1],[−2,4,−2],[1,−2,1]] and N_S the number of pixels summed (the
 * 6 makes σ come out in units of @p luma01, CV_32F in [0,1]).
 * Sums run over the interior pixels (where the 3×3 kernels fit); U is τ_l ≤
 * I ≤ τ_h at the pixel, H is a Sobel magnitude at or below the p-th
 * percentile among the unsaturated pixels (the thesis takes it over the whole
 * image, which on a frame more than p clipped puts the threshold at 0 and
 * leaves no noisy pixel to measure). The core works on luma, so there is no
 * average over colour channels. Returns 0 when no pixel qualifies (fully
 * clipped, smaller than 3×3). Recovers the σ of additive Gaussian noise on a
 * flat or smoothly shaded image within a few percent (the Sobel and M
 * responses of white noise are uncorrelated, so picking low-gradient pixels
 * does not bias |I ∗ M|).
 */
double noise_estimate(const cv::Mat &luma01, const NoiseEstimateParams &params);

} /* namespace autoexposure */
