/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/defocus_blur.h"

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
	if (sigma_px < kSharpSigmaPx) {
		src.copyTo(*dst);
		return;
	}
	if (sigma_px <= kMaxGaussianSigmaPx) {
		cv::GaussianBlur(src, *dst, cv::Size(), sigma_px, sigma_px, cv::BORDER_REFLECT);
		return;
	}

	/* Three box passes of width w have variance 3·(w² − 1)/12 = σ². */
	int w = static_cast<int>(std::lround(std::sqrt(4.0 * sigma_px * sigma_px + 1.0)));
	w |= 1;
	const cv::Size k(w, w);
	cv::boxFilter(src, *dst, -1, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
	cv::boxFilter(*dst, *dst, -1, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
	cv::boxFilter(*dst, *dst, -1, k, cv::Point(-1, -1), true, cv::BORDER_REFLECT);
}

} /* namespace autoexposure::sim */
