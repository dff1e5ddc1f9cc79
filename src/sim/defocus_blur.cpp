/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/sim/defocus_blur.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace autoexposure::sim {

namespace {

/* σ at |focus − in-focus| = 0.5, as a fraction of the frame width. */
constexpr double kSigmaAtEndsOfRange = 0.02;
/* Below this σ the blur is invisible; above the Gaussian kernel gets expensive. */
constexpr double kSharpSigmaPx = 0.25;
constexpr double kMaxGaussianSigmaPx = 3.0;

} /* namespace */

double defocus_sigma_px(double focus, int width_px)
{
	double sigma = 2.0 * kSigmaAtEndsOfRange * width_px * std::fabs(focus - kInFocusPosition);
	return std::round(sigma * 8.0) / 8.0;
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
