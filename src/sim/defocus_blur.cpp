/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/defocus_blur.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace autoexposure::sim {

namespace {

/* Above this σ the Gaussian kernel gets expensive. */
constexpr double kMaxGaussianSigmaPx = 3.0;

} /* namespace */

double focused_dioptres(double focus)
{
	return focus * kNearFocusDioptres;
}

double focus_for_depth(double depth_m)
{
	return 1.0 / (depth_m * kNearFocusDioptres);
}

double defocus_sigma_px(double dioptres, double focus, int width_px)
{
	const double sigma = kBlurWidthPerDioptre * width_px *
			     std::fabs(dioptres - focused_dioptres(focus));
	return std::round(sigma * 8.0) / 8.0;
}

double defocus_sigma_px(double focus, int width_px)
{
	return defocus_sigma_px(1.0 / kDefaultDepthM, focus, width_px);
}

void defocus_blur(const cv::Mat &src, cv::Mat *dst, double sigma_px)
{
	/* Written so that NaN is no blur, not a box of lround(NaN). */
	if (!(sigma_px >= kSharpSigmaPx)) {
		src.copyTo(*dst);
		return;
	}
	if (sigma_px <= kMaxGaussianSigmaPx) {
		cv::GaussianBlur(src, *dst, cv::Size(), sigma_px, sigma_px, cv::BORDER_REFLECT);
		return;
	}

	/*
	 * Three box passes of width w have variance 3·(w² − 1)/12 = σ². A box
	 * 2n + 1 wide averages a whole period of the reflected image (2n) and
	 * leaves it flat; wider ones only cost more and flatten less. Capped
	 * there, per axis, before σ² can overflow (an infinite or 1e200 px σ
	 * was a box of lround(inf), 1 px wide: no blur at all).
	 */
	const double cap_x = 2.0 * src.cols + 1.0, cap_y = 2.0 * src.rows + 1.0;
	const double w = sigma_px < std::max(cap_x, cap_y) ?
				 std::sqrt(4.0 * sigma_px * sigma_px + 1.0) : std::max(cap_x, cap_y);
	const cv::Size k(static_cast<int>(std::lround(std::min(w, cap_x))) | 1,
			 static_cast<int>(std::lround(std::min(w, cap_y))) | 1);
	cv::boxFilter(src, *dst, -1, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
	cv::boxFilter(*dst, *dst, -1, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
	cv::boxFilter(*dst, *dst, -1, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
}

} /* namespace autoexposure::sim */
