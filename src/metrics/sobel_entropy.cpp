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
	/* Kept between calls: fresh 300 kB buffers per frame cost more in page
	 * faults than the whole measure (seen under load at 320×240). */
	thread_local cv::Mat gx, gy, mag;
	cv::Sobel(luma01, gx, CV_32F, 1, 0, 3);
	cv::Sobel(luma01, gy, CV_32F, 0, 1, 3);
	cv::magnitude(gx, gy, mag);

	/* Four interleaved histograms: consecutive pixels of a smooth region hit
	 * the same bin, and one counter would serialise on its increments. */
	const std::size_t nb = static_cast<std::size_t>(bins);
	std::vector<std::uint32_t> counts(4 * nb, 0);
	const float scale = static_cast<float>(bins / full_scale);
	const float last = static_cast<float>(bins - 1);
	auto bin = [&](float m) {
		const float v = m * scale;
		/* NaN (and negatives, none from a magnitude) go to bin 0. */
		return static_cast<std::size_t>(v > 0.0f ? std::min(v, last) : 0.0f);
	};
	for (int y = 0; y < mag.rows; y++) {
		const float *m = mag.ptr<float>(y);
		int x = 0;
		for (; x + 4 <= mag.cols; x += 4) {
			counts[bin(m[x])]++;
			counts[nb + bin(m[x + 1])]++;
			counts[2 * nb + bin(m[x + 2])]++;
			counts[3 * nb + bin(m[x + 3])]++;
		}
		for (; x < mag.cols; x++)
			counts[bin(m[x])]++;
	}
	const double n = static_cast<double>(luma01.total());
	std::vector<double> hist(nb);
	for (std::size_t k = 0; k < nb; k++)
		hist[k] = (counts[k] + counts[nb + k] + counts[2 * nb + k] + counts[3 * nb + k]) / n;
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
