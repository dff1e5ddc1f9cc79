/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>

namespace autoexposure {

/**
 * Shannon entropy −Σ P(k) log2 P(k) of @p luma01 (CV_32F in [0,1]) over
 * @p bins equal bins (Shin 2019 uses 256; bin k holds [k, k+1) / bins, 1.0
 * and above the last, below 0 the first): 0 for a flat image, log2(bins) at
 * most. Pixels where @p mask (CV_8U of the same size, optional) is 0 are
 * left out. 0 when no pixel counts or the mask does not fit.
 */
double image_entropy(const cv::Mat &luma01, int bins = 256, const cv::Mat &mask = cv::Mat());

} /* namespace autoexposure */
