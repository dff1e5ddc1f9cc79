/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/sobel_entropy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace autoexposure {

std::vector<double> sobel_gradient_histogram(const cv::Mat &luma01, int bins, double full_scale)
{
	if (luma01.empty() || luma01.type() != CV_32FC1 || bins < 1 || !(full_scale > 0.0))
		return {};
	cv::Mat gx, gy;
	cv::Sobel(luma01, gx, CV_32F, 1, 0, 3);
	cv::Sobel(luma01, gy, CV_32F, 0, 1, 3);

	std::vector<std::uint32_t> counts(static_cast<std::size_t>(bins), 0);
	const float scale = static_cast<float>(bins / full_scale);
	const int last = bins - 1;
	for (int y = 0; y < luma01.rows; y++) {
		const float *px = gx.ptr<float>(y);
		const float *py = gy.ptr<float>(y);
		for (int x = 0; x < luma01.cols; x++) {
			const float m = std::sqrt(px[x] * px[x] + py[x] * py[x]) * scale;
			/* NaN and negatives (none from a magnitude) go to bin 0. */
			const int b = m > 0.0f ? static_cast<int>(std::min(m, static_cast<float>(last))) : 0;
			counts[static_cast<std::size_t>(b)]++;
		}
	}
	const double n = static_cast<double>(luma01.total());
	std::vector<double> hist(counts.size());
	for (std::size_t k = 0; k < counts.size(); k++)
		hist[k] = counts[k] / n;
	return hist;
}

double histogram_entropy(const std::vector<double> &histogram)
{
	double h = 0.0;
	for (double p : histogram)
		if (p > 0.0)
			h -= p * std::log2(p);
	return h;
}

double sobel_gradient_entropy(const cv::Mat &luma01, int bins, double full_scale)
{
	return histogram_entropy(sobel_gradient_histogram(luma01, bins, full_scale));
}

double bhattacharyya_coefficient(const std::vector<double> &p, const std::vector<double> &q)
{
	if (p.empty() || p.size() != q.size())
		return 0.0;
	double bc = 0.0;
	for (std::size_t u = 0; u < p.size(); u++)
		if (p[u] > 0.0 && q[u] > 0.0)
			bc += std::sqrt(p[u] * q[u]);
	return bc;
}

} /* namespace autoexposure */
