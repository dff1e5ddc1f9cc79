/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>

namespace autoexposure::sim {

/** The focus position at which the simulated lens is sharp. */
constexpr double kInFocusPosition = 0.5;

/**
 * Blur σ in pixels for @p focus on a frame @p width_px wide: proportional
 * to |focus − kInFocusPosition|, 2 % of the width at focus 0 or 1.
 * Quantised to ⅛ px so that jitter does not defeat caching.
 */
double defocus_sigma_px(double focus, int width_px);

/**
 * Gaussian blur of σ = @p sigma_px (reflecting borders). Large σ use three
 * box passes, whose cost does not grow with σ.
 */
void defocus_blur(const cv::Mat &src, cv::Mat *dst, double sigma_px);

} /* namespace autoexposure::sim */
