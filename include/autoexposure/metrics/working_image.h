/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <opencv2/core/mat.hpp>

#include "autoexposure/image_view.h"

namespace autoexposure {

/**
 * The luma of a frame at the working resolution the gradient metrics run
 * on, as floats in [0, 1] (scaled by the frame's real bit depth, never
 * clipped to 8 bits), plus the clipped and dark shares counted at full
 * resolution: area averaging hides clipping (ALGORITHMS.md, Zhang traps).
 */
struct WorkingImage {
	cv::Mat luma;                    /**< CV_32FC1, values 0..1 */
	double saturated_fraction = 0.0; /**< full-resolution share ≥ 98 % of range */
	double dark_fraction = 0.0;      /**< full-resolution share ≤ 2 % of range */
	int source_width = 0;            /**< luma size before downsampling */
	int source_height = 0;
};

/**
 * Fills @p out from @p image: the luma area-averaged over f × f blocks,
 * f the smallest factor that makes the width ⌊luma width / f⌋ ≤ @p target_width,
 * capped by the luma height, never upsampled (0 or less = full resolution). Rows and columns past the last whole block are
 * left out of the image but not out of the shares, which use meter()'s
 * thresholds (≥ ⌈0.98 max⌉, ≤ ⌊0.02 max⌋). One pass over the frame with
 * integer sums; out->luma is overwritten in place when its size matches
 * (clone it to keep a frame). Returns false (and leaves @p out empty) on an
 * invalid view.
 */
bool make_working_image(const ImageView &image, int target_width, WorkingImage *out);

} /* namespace autoexposure */
